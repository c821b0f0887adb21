//! Bad input through the real binary: a one-line error naming the file,
//! line or option, exit code 2, and no output written.

mod common;

use std::path::Path;

use common::bin;

fn scratch(name: &str) -> std::path::PathBuf {
    common::scratch("cli", name)
}

const GOOD: &str = r#"{
  "segments": [
    {"name": "a", "from": [0, 0], "to": [1, 0], "emission": 0, "reflectance": 0.5},
    {"name": "b", "from": [1, 1], "to": [0, 1], "emission": 1, "reflectance": 0}
  ]
}"#;

/// Runs `wavrad flatland matrix` on `scene` text with extra args; asserts
/// exit code 2, a one-line message containing every `needles`, and no output.
fn expect_matrix_error(name: &str, scene: &str, extra: &[&str], needles: &[&str]) {
    let dir = scratch(name);
    let file = dir.join(format!("{name}.json"));
    std::fs::write(&file, scene).unwrap();
    let out = dir.join("out");
    let mut args: Vec<String> = vec![
        "flatland".into(),
        "matrix".into(),
        "--scene".into(),
        file.display().to_string(),
        "--out".into(),
        out.display().to_string(),
    ];
    let has = |k: &str| extra.contains(&k);
    if !has("--n") {
        args.extend(["--n".into(), "8".into()]);
    }
    if !has("--basis") {
        args.extend(["--basis".into(), "haar".into()]);
    }
    args.extend(extra.iter().map(|s| s.to_string()));
    let o = bin().args(&args).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{name}: stderr = {err}");
    for n in needles {
        assert!(err.contains(n), "{name}: `{n}` not in: {err}");
    }
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{name}: expected one line, got: {err}");
    assert!(
        !out.exists() || is_empty(&out),
        "{name}: output was written"
    );
}

fn is_empty(d: &Path) -> bool {
    std::fs::read_dir(d)
        .map(|mut r| r.next().is_none())
        .unwrap_or(true)
}

#[test]
fn malformed_json() {
    let bad = GOOD.replace("\"to\": [1, 0],", "\"to\": [1, 0]");
    expect_matrix_error("malformed", &bad, &[], &["malformed.json:3:"]);
}

#[test]
fn unknown_field() {
    let bad = GOOD.replace(
        "\"reflectance\": 0.5",
        "\"reflectance\": 0.5, \"colour\": 3",
    );
    expect_matrix_error("unknown", &bad, &[], &["unknown.json:3:", "colour"]);
}

#[test]
fn missing_field() {
    let bad = GOOD.replace(", \"emission\": 1", "");
    expect_matrix_error("missing", &bad, &[], &["missing.json:4:", "emission"]);
}

#[test]
fn zero_length_segment() {
    let bad = GOOD.replace("\"to\": [1, 0]", "\"to\": [0, 0]");
    expect_matrix_error("zerolen", &bad, &[], &["zerolen.json:3:", "\"a\""]);
}

#[test]
fn reflectance_out_of_range() {
    let bad = GOOD.replace("\"reflectance\": 0.5", "\"reflectance\": 1.5");
    expect_matrix_error("rho", &bad, &[], &["rho.json:3:", "reflectance"]);
}

#[test]
fn negative_emission() {
    let bad = GOOD.replace("\"emission\": 1", "\"emission\": -1");
    expect_matrix_error("emit", &bad, &[], &["emit.json:4:", "emission"]);
}

#[test]
fn nan_number() {
    let bad = GOOD.replace("\"reflectance\": 0.5", "\"reflectance\": NaN");
    expect_matrix_error("nan", &bad, &[], &["nan.json:3:"]);
}

#[test]
fn pair_out_of_range() {
    expect_matrix_error(
        "pair",
        GOOD,
        &["--pair", "0,2"],
        &["--pair", "out of range"],
    );
}

#[test]
fn n_zero_or_not_power_of_two() {
    expect_matrix_error("nzero", GOOD, &["--n", "0"], &["--n"]);
    expect_matrix_error("nthree", GOOD, &["--n", "3"], &["--n", "power of two"]);
}

#[test]
fn unknown_basis() {
    expect_matrix_error(
        "basis",
        GOOD,
        &["--basis", "m9"],
        &["--basis", "unknown basis"],
    );
}

#[test]
fn matrix_too_large_for_memory() {
    expect_matrix_error(
        "huge",
        GOOD,
        &["--n", "4194304", "--basis", "m4"],
        &["--n 4194304", "need"],
    );
}

#[test]
fn good_scene_writes_every_file() {
    let dir = scratch("good");
    let file = dir.join("good.json");
    std::fs::write(&file, GOOD).unwrap();
    let out = dir.join("out");
    let o = bin()
        .args(["flatland", "matrix", "--scene"])
        .arg(&file)
        .args(["--n", "8", "--basis", "f2", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "kernel.csv",
        "wavelet.csv",
        "sparsity.csv",
        "dots_kernel.png",
        "dots_wavelet.png",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let kernel = std::fs::read_to_string(out.join("kernel.csv")).unwrap();
    assert_eq!(kernel.lines().count(), 16, "8 elements × 2 boxes");
    let sp = std::fs::read_to_string(out.join("sparsity.csv")).unwrap();
    assert!(sp.starts_with("eps,significant,total\n"));
    assert_eq!(sp.lines().count(), 7);
}

#[test]
fn flatland_solve_is_reproducible_and_validates_options() {
    let dir = scratch("solve");
    let run = |out: &Path, extra: &[&str]| {
        bin()
            .args([
                "flatland",
                "solve",
                "--scene",
                "flatland_scenes/occluded.json",
                "--basis",
                "f2",
            ])
            .args(["--seed", "7", "--out"])
            .arg(out)
            .args(if extra.contains(&"--eps") {
                &[][..]
            } else {
                &["--eps", "1e-4"][..]
            })
            .args(if extra.contains(&"--max-level") {
                &[][..]
            } else {
                &["--max-level", "6"][..]
            })
            .args(extra)
            .output()
            .unwrap()
    };
    let (a, b) = (dir.join("a"), dir.join("b"));
    assert!(run(&a, &[]).status.success());
    assert!(run(&b, &[]).status.success());
    let ca = std::fs::read(a.join("solution.csv")).unwrap();
    assert_eq!(
        ca,
        std::fs::read(b.join("solution.csv")).unwrap(),
        "same seed, same bytes"
    );
    assert!(String::from_utf8_lossy(&ca).starts_with("segment,s,x,y,radiosity\n"));
    let stats = common::read_stats(&a);
    common::assert_stats_keys(&stats, &[]);
    assert!(
        stats["visibility_rays"].as_u64().unwrap() > 0,
        "the occluder casts rays"
    );
    for (extra, needle) in [
        (&["--eps", "-1"][..], "--eps"),
        (&["--eps", "NaN"][..], "--eps"),
        (&["--tol", "0"][..], "--tol"),
        (&["--max-level", "41"][..], "--max-level"),
        (
            &["--projection", "dense", "--max-level", "20"][..],
            "--max-level 20",
        ),
    ] {
        let out = dir.join("bad");
        let o = run(&out, extra);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {err}");
        assert!(err.contains(needle), "{extra:?}: {err}");
        assert!(!out.exists(), "{extra:?} wrote output");
    }
}

#[test]
fn a_scene_without_emitters_warns_and_gives_zero() {
    let dir = scratch("dark");
    let file = dir.join("dark.json");
    std::fs::write(&file, GOOD.replace("\"emission\": 1", "\"emission\": 0")).unwrap();
    let out = dir.join("out");
    let o = bin()
        .args(["flatland", "solve", "--scene"])
        .arg(&file)
        .args(["--basis", "m2", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("warning"));
    let csv = std::fs::read_to_string(out.join("solution.csv")).unwrap();
    for line in csv.lines().skip(1) {
        let b: f64 = line.rsplit(',').next().unwrap().parse().unwrap();
        assert_eq!(b, 0.0);
    }
}
