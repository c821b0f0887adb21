//! `wavrad render` through the real binary: the PNG, stats.json and PLY it
//! writes, identical for any thread count, and bad input refused in one
//! line with exit code 2 and nothing written.

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

use common::{bin, ply_header};

/// A path for `--out`, with nothing at it yet.
fn scratch(name: &str) -> PathBuf {
    common::fresh("render", name)
}

fn render_cli(args: &[&str], out: &Path, threads: &str) -> Output {
    bin()
        .arg("render")
        .args(args)
        .arg("--out")
        .arg(out)
        .env("RAYON_NUM_THREADS", threads)
        .output()
        .expect("run wavrad")
}

const SMALL: [&str; 12] = [
    "--scene",
    "cube",
    "--basis",
    "haar",
    "--max-level",
    "1",
    "--width",
    "32",
    "--height",
    "24",
    "--spp",
    "2",
];

#[test]
fn cli_writes_png_stats_and_ply_identically_for_any_thread_count() {
    let out = scratch("cube");
    let ply_path = out.join("mesh").join("cube.ply");
    let mut args: Vec<&str> = SMALL.to_vec();
    let ply_arg = ply_path.to_str().unwrap().to_string();
    args.extend(["--export-ply", &ply_arg]);
    let o = render_cli(&args, &out, "1");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let last = err.lines().last().unwrap_or_default();
    assert!(
        last.starts_with("render: ") && last.contains("links"),
        "{last}"
    );
    assert!(last.contains(&ply_arg), "{last}");
    assert!(last.contains("render.png"), "{last}");
    let png = std::fs::read(out.join("render.png")).unwrap();
    let img = image::load_from_memory(&png).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (32, 24));
    // A grey scene gives grey pixels; inside the cube every pixel is lit.
    for p in img.pixels() {
        assert!(p[0] == p[1] && p[1] == p[2] && p[0] > 0, "{p:?}");
    }
    let stats = common::read_stats(&out);
    common::assert_stats_keys(&stats, &["render_seconds", "exposure", "camera"]);
    assert_eq!(stats["basis"], "haar");
    assert_eq!(stats["width"], 32);
    let ply_bytes = std::fs::read(&ply_path).unwrap();
    let (nv, nf, start, _) = ply_header(&ply_bytes);
    assert_eq!(ply_bytes.len() - start, nv * 15 + nf * 17);
    assert_eq!(stats["ply"]["vertices"], nv);
    assert!(nf >= 6);

    let out2 = scratch("cube2");
    let ply2 = out2.join("cube.ply");
    let ply2_arg = ply2.to_str().unwrap().to_string();
    let mut args2: Vec<&str> = SMALL.to_vec();
    args2.extend(["--export-ply", &ply2_arg]);
    let o2 = render_cli(&args2, &out2, "2");
    assert!(o2.status.success());
    assert_eq!(png, std::fs::read(out2.join("render.png")).unwrap());
    assert_eq!(ply_bytes, std::fs::read(&ply2).unwrap());
}

#[test]
fn cli_bad_input_is_one_line_exit_2_nothing_written() {
    let cases: [(&[&str], &str); 9] = [
        (&["--camera", "1,2,3"], "--camera"),
        (&["--camera", "0,0,0,0,0,0,0,0,1,60"], "--camera"),
        (&["--camera", "0.5,0.5,0.5,1,1,1,0,0,1,180"], "--camera"),
        (&["--width", "0"], "--width"),
        (&["--height", "100000"], "--height"),
        (&["--spp", "0"], "--spp"),
        (&["--exposure", "-1"], "--exposure"),
        (&["--exposure", "bright"], "--exposure"),
        (&["--max-links", "0"], "--max-links"),
    ];
    for (i, (extra, needle)) in cases.iter().enumerate() {
        let out = scratch(&format!("bad{i}"));
        let mut args: Vec<&str> = SMALL.to_vec();
        args.extend_from_slice(extra);
        let o = render_cli(&args, &out, "1");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{extra:?}: {err}");
        assert!(err.contains(needle), "{extra:?}: {err}");
        assert!(!out.exists(), "{extra:?}: nothing may be written");
    }
}
