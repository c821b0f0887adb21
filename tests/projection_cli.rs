//! `wavrad flatland project-pair` and `wavrad study on-growth` through the
//! real binary: their files, determinism, and bad input (exit code 2, one
//! line naming the option, nothing written).

mod common;

use std::path::{Path, PathBuf};

use common::bin;

fn scratch(name: &str) -> PathBuf {
    common::scratch("proj", name)
}

/// Runs project-pair with the small settings, `extra` replacing any of
/// them (and the scene) it names.
fn project_pair(out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args: Vec<String> = vec!["flatland".into(), "project-pair".into()];
    let mut base = vec!["--scene", "flatland_scenes/room.json"];
    base.extend_from_slice(&SMALL);
    for kv in base.chunks(2) {
        if !extra.contains(&kv[0]) {
            args.extend(kv.iter().map(|s| s.to_string()));
        }
    }
    args.extend(extra.iter().map(|s| s.to_string()));
    args.push("--out".into());
    args.push(out.display().to_string());
    bin().args(&args).output().unwrap()
}

const SMALL: [&str; 8] = [
    "--n",
    "32",
    "--panel-n",
    "32",
    "--eps",
    "1e-3,1e-4",
    "--bases",
    "haar,m2,f2",
];

#[test]
fn project_pair_writes_its_files_deterministically() {
    let dir = scratch("run");
    let (a, b) = (dir.join("a"), dir.join("b"));
    for d in [&a, &b] {
        let o = project_pair(d, &[]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    for f in [
        "flatland_projection_panels.png",
        "flatland_projection_panels.csv",
        "flatland_projection_error.png",
        "flatland_projection_error.csv",
        "flatland_projection_matched.csv",
    ] {
        let x = std::fs::read(a.join(f)).unwrap();
        assert!(!x.is_empty(), "{f}");
        if f.ends_with(".csv") {
            assert_eq!(
                x,
                std::fs::read(b.join(f)).unwrap(),
                "{f} differs between runs"
            );
        }
    }
    let matched = std::fs::read_to_string(a.join("flatland_projection_matched.csv")).unwrap();
    let mut rows = 0;
    for line in matched.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let (td, bu): (f64, f64) = (f[4].parse().unwrap(), f[5].parse().unwrap());
        if f[0] != "f2" {
            assert!(bu <= td * (1.0 + 1e-9), "{line}");
        }
        rows += 1;
    }
    assert_eq!(rows, 6, "{matched}");
}

#[test]
fn project_pair_rejects_bad_input() {
    let dir = scratch("bad");
    let no_light = dir.join("dark.json");
    std::fs::write(
        &no_light,
        r#"{"segments": [
            {"name": "a", "from": [0, 0], "to": [1, 0], "emission": 0, "reflectance": 0.5},
            {"name": "b", "from": [1, 1], "to": [0, 1], "emission": 0, "reflectance": 0.5}]}"#,
    )
    .unwrap();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec!["--n".into(), "3".into()], "--n"),
        (vec!["--panel-n".into(), "1".into()], "--panel-n"),
        (vec!["--pair".into(), "0,0".into()], "--pair"),
        (vec!["--pair".into(), "0,9".into()], "--pair"),
        (vec!["--eps".into(), "-1".into()], "--eps"),
        (vec!["--bases".into(), "m9".into()], "--bases"),
        (
            vec![
                "--scene".into(),
                "flatland_scenes/parallel.json".into(),
                "--pair".into(),
                "1,0".into(),
            ],
            "reflectance 0",
        ),
        (
            vec!["--scene".into(), no_light.display().to_string()],
            "no segment emits",
        ),
    ];
    for (k, (extra, needle)) in cases.iter().enumerate() {
        let out = dir.join(format!("out{k}"));
        let args: Vec<&str> = extra.iter().map(String::as_str).collect();
        let o = project_pair(&out, &args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {err}");
        assert!(err.contains(needle), "{extra:?}: `{needle}` not in {err}");
        assert_eq!(err.trim().lines().count(), 1, "{extra:?}: {err}");
        assert!(!out.exists(), "{extra:?}: output written");
    }
}

#[test]
fn on_growth_has_help_and_runs_quick() {
    let o = bin()
        .args(["study", "on-growth", "--help"])
        .output()
        .unwrap();
    let help = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success() && help.contains("Example:"), "{help}");
    let o = bin()
        .args(["study", "on-growth", "--frobnicate", "--out", "x"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let dir = scratch("growth");
    let o = bin()
        .args(["study", "on-growth", "--quick", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let fits = std::fs::read_to_string(dir.join("flatland_on_growth_fits.csv")).unwrap();
    let mut n = 0;
    for line in fits.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let a: f64 = f[7].parse().unwrap();
        assert!(a <= 1.0, "exponent above 1: {line}");
        n += 1;
    }
    // 2 pairs × 5 bases × 3 eps bottom-up; (room: 3, parallel: 2) quantities × 5 × 3 top-down.
    assert_eq!(n, 30 + 75, "{fits}");
    for f in ["flatland_on_growth.png", "flatland_on_growth_top_down.png"] {
        assert!(std::fs::metadata(dir.join(f)).unwrap().len() > 0);
    }
}
