//! `wavrad scene export office` writes the built-in office exactly: every
//! coordinate reads back to the same double (serde_json with
//! `float_roundtrip`, no snapping of the layout's sums), so a solve of the
//! exported file gives the samples of `--scene office`, to the byte.

use std::path::{Path, PathBuf};
use std::process::Command;

use wavrad::quad::Scene;

fn wavrad(args: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_wavrad"))
        .arg("--quiet")
        .args(args)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn scratch() -> PathBuf {
    let d = std::env::temp_dir().join(format!("wavrad-office-rt-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The stats without what depends on the run (times, memory, the scene's name).
fn counters(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("stats.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let m = v.as_object_mut().unwrap();
    m.retain(|k, _| !(k.contains("seconds") || k.contains("peak") || k == "scene"));
    v
}

#[test]
fn exported_office_solves_as_the_builtin() {
    let dir = scratch();
    let file = dir.join("office.json");
    let file_arg = file.to_str().unwrap();
    wavrad(&["scene", "export", "office", "--out", file_arg]);

    // The scene itself: every coordinate to the bit.
    let back = Scene::load(&file).unwrap();
    let office = Scene::builtin("office").unwrap();
    assert_eq!(back.quads.len(), office.quads.len());
    for (a, b) in back.quads.iter().zip(&office.quads) {
        let bits = |q: &wavrad::quad::Quad| q.geom.corners.map(|c| c.map(f64::to_bits));
        assert_eq!(bits(a), bits(b), "{}", b.name);
        assert_eq!(a, b);
    }
    // Exporting what was read back writes the same text.
    assert_eq!(
        back.to_json() + "\n",
        std::fs::read_to_string(&file).unwrap()
    );

    // The solve: the cheapest that runs the whole pipeline (root links only).
    let solve = |scene: &str, out: &Path| {
        let out = out.to_str().unwrap();
        let args = [
            "solve",
            "--scene",
            scene,
            "--basis",
            "haar",
            "--max-level",
            "0",
        ];
        let rest = ["--eps", "1", "--samples", "2", "--out", out];
        wavrad(&[&args[..], &rest[..]].concat());
    };
    let (a, b) = (dir.join("builtin"), dir.join("exported"));
    solve("office", &a);
    solve(file_arg, &b);
    let samples = |d: &Path| std::fs::read(d.join("samples.csv")).unwrap();
    assert!(samples(&a) == samples(&b), "samples.csv differ");
    assert_eq!(counters(&a), counters(&b));
    std::fs::remove_dir_all(&dir).unwrap();
}
