//! The hostile-input suite: a table of bad inputs across every subcommand,
//! each run through the real binary. For every case: exit code 2, one line
//! on stderr that names the culprit (file:line, option or path), no panic,
//! and the `--out` directory exactly as it was. Then: two processes on one
//! `--out` leave it whole from one of them, and a non-converging solve fails
//! with exit code 1 and its residual.

#[path = "../common/mod.rs"]
mod common;
mod files;
mod flatland_options;
mod other_options;
mod table;

use std::path::{Path, PathBuf};

use common::bin;
use table::{flat_room, run, snapshot, Table, FLAT_GOOD};

fn scratch(name: &str) -> PathBuf {
    common::scratch("hostile", name)
}

#[test]
fn every_bad_input_is_one_line_exit_2_and_leaves_out_unchanged() {
    let dir = scratch("table");
    let d = |f: &str| dir.join(f).display().to_string();
    let write = |f: &str, text: &str| {
        std::fs::write(dir.join(f), text).unwrap();
        d(f)
    };
    // A real output directory of wavrad's, which no failing case may touch.
    let out = d("out");
    let o = run(&[
        "--quiet".into(),
        "solve".into(),
        "--scene".into(),
        "parallel".into(),
        "--basis".into(),
        "haar".into(),
        "--max-level".into(),
        "1".into(),
        "--samples".into(),
        "2".into(),
        "--out".into(),
        out.clone(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let before = snapshot(Path::new(&out));
    assert!(before.contains_key("stats.json") && before.contains_key(".wavrad-manifest"));

    let table = Table {
        flat_ok: write("ok.json", FLAT_GOOD),
        a_file: write("a-file", "not a directory"),
        dir: dir.clone(),
        out: out.clone(),
    };
    let mut cases = files::cases(&table);
    cases.extend(flatland_options::cases(&table));
    cases.extend(other_options::cases(&table));
    assert!(cases.len() >= 100, "only {} cases", cases.len());

    let mut failures = Vec::new();
    // WAVRAD_HOSTILE_REPORT=FILE lists every case with what it printed.
    let mut report = String::new();
    for c in &cases {
        let o = run(&c.args);
        let err = String::from_utf8_lossy(&o.stderr);
        report.push_str(&format!(
            "| {} | {:?} | {} |\n",
            c.name,
            o.status.code(),
            err.trim()
                .replace(dir.to_str().unwrap(), "DIR")
                .replace('|', "\\|")
        ));
        let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
        let mut why = Vec::new();
        if o.status.code() != Some(2) {
            why.push(format!("exit {:?}", o.status.code()));
        }
        if err.contains("panicked") || err.contains("RUST_BACKTRACE") {
            why.push("panic".into());
        }
        if lines.len() != 1 {
            why.push(format!("{} lines", lines.len()));
        }
        for n in &c.needles {
            if !err.contains(n.as_str()) {
                why.push(format!("no `{n}`"));
            }
        }
        if snapshot(Path::new(&out)) != before {
            why.push("--out changed".into());
        }
        if !why.is_empty() {
            failures.push(format!(
                "{}: {} — stderr: {}",
                c.name,
                why.join(", "),
                err.trim()
            ));
        }
    }
    if let Ok(path) = std::env::var("WAVRAD_HOSTILE_REPORT") {
        std::fs::write(path, report).unwrap();
    }
    // Nothing left beside the outputs: no staging directory or lock.
    let leftovers: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".wavrad-"))
        .collect();
    assert!(leftovers.is_empty(), "left behind: {leftovers:?}");
    assert!(!dir.join("k.json").exists());
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn two_solves_on_one_out_leave_it_whole_from_one_of_them() {
    let dir = scratch("two");
    let out = dir.join("out").display().to_string();
    for _ in 0..3 {
        let spawn = |scene: &str, basis: &str| {
            bin()
                .args([
                    "--quiet",
                    "solve",
                    "--scene",
                    scene,
                    "--basis",
                    basis,
                    "--max-level",
                    "3",
                    "--samples",
                    "4",
                    "--out",
                    &out,
                ])
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap()
        };
        let (a, b) = (spawn("cube", "haar"), spawn("parallel", "m2"));
        let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
        let ok = [&a, &b].iter().filter(|o| o.status.success()).count();
        assert!(ok >= 1, "neither finished");
        for o in [&a, &b] {
            if !o.status.success() {
                let err = String::from_utf8_lossy(&o.stderr);
                assert_eq!(o.status.code(), Some(2), "{err}");
                assert!(err.contains("another wavrad"), "{err}");
            }
        }
        let stats = common::read_stats(&dir.join("out"));
        let samples = std::fs::read_to_string(dir.join("out/samples.csv")).unwrap();
        let scene = stats["scene"].as_str().unwrap();
        // The sample rows name the surfaces of the scene that wrote stats.json.
        let first = samples.lines().nth(1).unwrap().split(',').next().unwrap();
        match scene {
            "cube" => assert_eq!(first, "floor", "stats from cube, samples from elsewhere"),
            "parallel" => assert_eq!(
                first, "receiver",
                "stats from parallel, samples from elsewhere"
            ),
            s => panic!("scene {s}"),
        }
        let rows = samples.lines().count() - 1;
        assert_eq!(rows, if scene == "cube" { 6 * 16 } else { 2 * 16 });
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_solve_that_does_not_converge_fails_with_exit_1_and_its_residual() {
    let dir = scratch("noconv");
    // An open flatland room (three walls of a square, ρ = 1): converges.
    // Its closed form with ρ = 1 is refused up front (the table above); a
    // closed room with ρ = 0.999999 is valid but converges far slower than
    // --tol 1e-12 allows in the iterations given, so the run must fail.
    let f = dir.join("slow.json");
    std::fs::write(&f, flat_room(0.999999, 1.0)).unwrap();
    let out = dir.join("out");
    let o = bin()
        .args(["flatland", "solve", "--scene"])
        .arg(&f)
        .args([
            "--basis",
            "haar",
            "--max-level",
            "2",
            "--tol",
            "1e-15",
            "--sweep",
            "jacobi",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("did not converge") && err.contains("--tol"),
        "{err}"
    );
    assert!(!out.exists(), "nothing written");
    let _ = std::fs::remove_dir_all(&dir);
}
