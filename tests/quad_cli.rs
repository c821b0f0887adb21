//! The real `wavrad` binary: `solve` outputs, determinism, bad input.

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

use common::bin;

/// A path for `--out`, with nothing at it yet.
fn scratch(name: &str) -> PathBuf {
    common::fresh("quad-cli", name)
}

fn solve(args: &[&str], out: &Path) -> Output {
    bin()
        .arg("solve")
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .expect("run wavrad")
}

fn header(path: &Path) -> String {
    std::fs::read_to_string(path)
        .expect("read")
        .lines()
        .next()
        .unwrap_or_default()
        .to_string()
}

#[test]
fn solve_parallel_writes_three_files() {
    let out = scratch("parallel");
    let o = solve(
        &[
            "--scene",
            "parallel",
            "--basis",
            "haar",
            "--max-level",
            "3",
            "--samples",
            "8",
            "--error",
            "composite",
        ],
        &out,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        header(&out.join("samples.csv")),
        "surface,u,v,x,y,z,radiosity"
    );
    let rows = std::fs::read_to_string(out.join("samples.csv")).unwrap();
    assert_eq!(rows.lines().count(), 1 + 2 * 8 * 8);
    assert!(rows.lines().nth(1).unwrap().starts_with("receiver,"));
    let stats = common::read_stats(&out);
    common::assert_stats_keys(
        &stats,
        &[
            "relative_l1_error",
            "floor_l1_error",
            "grid_l1_error",
            "grid_l2_error",
        ],
    );
    let err = stats["relative_l1_error"].as_f64().unwrap();
    let floor = stats["floor_l1_error"].as_f64().unwrap();
    assert!(err >= 0.99 * floor && err < 1.5 * floor, "{err} vs {floor}");
    // The 251² grid and the composite rule measure the same integral.
    let grid = stats["grid_l1_error"].as_f64().unwrap();
    assert!(
        (grid / err - 1.0).abs() < 0.05,
        "grid {grid} vs composite {err}"
    );
    let png = std::fs::read(out.join("render.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn same_seed_gives_identical_samples() {
    let (a, b) = (scratch("seed_a"), scratch("seed_b"));
    let args = [
        "--scene",
        "cube",
        "--basis",
        "haar",
        "--max-level",
        "2",
        "--eps",
        "1e-3",
        "--samples",
        "6",
        "--seed",
        "7",
    ];
    for d in [&a, &b] {
        let o = solve(&args, d);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    assert_eq!(
        std::fs::read(a.join("samples.csv")).unwrap(),
        std::fs::read(b.join("samples.csv")).unwrap()
    );
    let _ = std::fs::remove_dir_all(&a);
    let _ = std::fs::remove_dir_all(&b);
}

fn bad(name: &str, args: &[&str], expect: &str) {
    let out = scratch(name);
    let o = solve(args, &out);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{name}: {err}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{name}: not one line: {err}"
    );
    assert!(err.contains(expect), "{name}: `{err}` lacks `{expect}`");
    assert!(!out.exists(), "{name}: wrote {}", out.display());
}

fn scene_file(name: &str, text: &str) -> PathBuf {
    let p = common::fresh("quad-cli", &format!("{name}.json"));
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn bad_input_exits_2_and_writes_nothing() {
    let base = ["--basis", "haar"];
    let with = |scene: &str, extra: &[&str]| -> Vec<String> {
        ["--scene", scene]
            .iter()
            .chain(base.iter())
            .chain(extra.iter())
            .map(|s| s.to_string())
            .collect()
    };
    let run = |name: &str, v: Vec<String>, expect: &str| {
        let r: Vec<&str> = v.iter().map(|s| s.as_str()).collect();
        bad(name, &r, expect);
    };
    run("unknown", with("office_tower", &[]), "unknown scene");
    run("eps_neg", with("parallel", &["--eps", "-1"]), "--eps");
    run("eps_nan", with("parallel", &["--eps", "NaN"]), "--eps");
    run("tol_zero", with("parallel", &["--tol", "0"]), "--tol");
    run(
        "level_mem",
        with("cube", &["--max-level", "9", "--eps", "0"]),
        "--max-level 9",
    );
    let nonplanar = scene_file(
        "nonplanar",
        r#"{"quads": [
  {"name": "a", "corners": [[0,0,0],[1,0,0],[1,1,0.3],[0,1,0]],
   "emission": 1, "reflectance": 0.5}
]}"#,
    );
    let f = nonplanar.display().to_string();
    run("nonplanar", with(&f, &[]), &format!("{f}:2:"));
    let rho = scene_file(
        "rho",
        r#"{"quads": [
  {"name": "a", "corners": [[0,0,0],[1,0,0],[1,1,0],[0,1,0]],
   "emission": 1,
   "reflectance": 1.5}
]}"#,
    );
    let f = rho.display().to_string();
    run("rho", with(&f, &[]), "reflectance");
    let corners = scene_file(
        "corners",
        r#"{"quads": [{"name": "a", "corners": [[0,0,0],[1,0,0],[1,1,0]], "emission": 1, "reflectance": 0.5}]}"#,
    );
    let f = corners.display().to_string();
    run("corners", with(&f, &[]), "corners");
    run(
        "missing",
        with("/nonexistent/scene.json", &[]),
        "/nonexistent/scene.json",
    );
    for p in [nonplanar, rho, corners] {
        let _ = std::fs::remove_file(p);
    }
}

/// `wavrad figures --quick`'s share of Figs 9–13 (run with `--ignored`).
#[test]
#[ignore]
fn quick_quad_figures() {
    let out = scratch("figures");
    std::fs::create_dir_all(&out).unwrap();
    let t0 = std::time::Instant::now();
    let (entries, claims) = wavrad::study::quad_figures::figures(&out, true).unwrap();
    eprintln!("quick figures: {:.1} s", t0.elapsed().as_secs_f64());
    for e in &entries {
        assert!(out.join(&e.image).exists(), "{}", e.image);
        eprintln!("{}: {}", e.title, e.measured);
    }
    for c in &claims {
        eprintln!("{c:?}");
    }
    assert_eq!(entries.len(), 5);
}
