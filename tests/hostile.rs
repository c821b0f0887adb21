//! The hostile-input suite: a table of bad inputs across every subcommand,
//! each run through the real binary. For every case: exit code 2, one line
//! on stderr that names the culprit (file:line, option or path), no panic,
//! and the `--out` directory exactly as it was. Then: two processes on one
//! `--out` leave it whole from one of them, and a non-converging solve fails
//! with exit code 1 and its residual.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_wavrad"))
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("wavrad-hostile-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Every file below `dir` with its bytes (hidden ones too).
fn snapshot(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        if let Ok(rd) = std::fs::read_dir(&d) {
            for e in rd.flatten() {
                let p = e.path();
                if p.is_dir() {
                    stack.push(p);
                } else {
                    let rel = p.strip_prefix(dir).unwrap().display().to_string();
                    out.insert(rel, std::fs::read(&p).unwrap());
                }
            }
        }
    }
    out
}

fn run(args: &[String]) -> Output {
    bin().args(args).output().unwrap()
}

const FLAT_GOOD: &str = r#"{
  "segments": [
    {"name": "a", "from": [0, 0], "to": [1, 0], "emission": 0, "reflectance": 0.5},
    {"name": "b", "from": [1, 1], "to": [0, 1], "emission": 1, "reflectance": 0}
  ]
}"#;

/// The closed 1×1 flatland room, counter-clockwise, reflectance `rho`.
fn flat_room(rho: f64, light: f64) -> String {
    let p = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    let segs: Vec<String> = (0..4)
        .map(|i| {
            format!(
                r#"{{"name": "s{i}", "from": {:?}, "to": {:?}, "emission": {}, "reflectance": {rho}}}"#,
                p[i],
                p[(i + 1) % 4],
                if i == 2 { light } else { 0.0 }
            )
        })
        .collect();
    format!("{{\"segments\": [\n{}\n]}}", segs.join(",\n"))
}

/// The built-in cube as JSON (from `wavrad scene export`), scaled by `s`,
/// with every reflectance set to `rho` when given.
fn cube_json(dir: &Path, s: f64, rho: Option<f64>) -> String {
    let f = dir.join("cube-export.json");
    let o = run(&[
        "--quiet".into(),
        "scene".into(),
        "export".into(),
        "cube".into(),
        "--out".into(),
        f.display().to_string(),
    ]);
    assert!(o.status.success());
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&f).unwrap()).unwrap();
    for q in v["quads"].as_array_mut().unwrap() {
        let corners = q["corners"].as_array_mut().unwrap();
        for c in corners {
            for x in c.as_array_mut().unwrap() {
                *x = serde_json::json!(x.as_f64().unwrap() * s);
            }
        }
        if let Some(r) = rho {
            q["reflectance"] = serde_json::json!(r);
        }
    }
    serde_json::to_string_pretty(&v).unwrap()
}

struct Case {
    name: String,
    args: Vec<String>,
    /// Each must appear in the one line of stderr.
    needles: Vec<String>,
}

fn case(name: &str, args: &[&str], needles: &[&str]) -> Case {
    Case {
        name: name.into(),
        args: args.iter().map(|s| s.to_string()).collect(),
        needles: needles.iter().map(|s| s.to_string()).collect(),
    }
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

    // Bad files.
    let flat_ok = write("ok.json", FLAT_GOOD);
    let flat = |f: &str, text: &str| write(f, text);
    let files: Vec<(&str, String, &str)> = vec![
        (
            "flat-truncated",
            flat("trunc.json", &FLAT_GOOD[..60]),
            "trunc.json:",
        ),
        (
            "flat-unknown-field",
            flat(
                "unk.json",
                &FLAT_GOOD.replace("\"emission\": 0,", "\"emision\": 0,"),
            ),
            "unk.json:3",
        ),
        (
            "flat-nan",
            flat("nan.json", &FLAT_GOOD.replace("[1, 0]", "[NaN, 0]")),
            "nan.json:3",
        ),
        (
            "flat-1e400",
            flat("big.json", &FLAT_GOOD.replace("[1, 0]", "[1e400, 0]")),
            "big.json:3",
        ),
        (
            "flat-zero-length",
            flat("zero.json", &FLAT_GOOD.replace("[1, 0]", "[0, 0]")),
            "zero.json:3",
        ),
        (
            "flat-reflectance",
            flat(
                "rho.json",
                &FLAT_GOOD.replace("\"reflectance\": 0.5", "\"reflectance\": 1.5"),
            ),
            "rho.json:3",
        ),
        (
            "flat-negative-emission",
            flat(
                "neg.json",
                &FLAT_GOOD.replace("\"emission\": 1", "\"emission\": -1"),
            ),
            "neg.json:4",
        ),
        (
            "flat-missing-field",
            flat(
                "miss.json",
                &FLAT_GOOD.replace(", \"reflectance\": 0}", "}"),
            ),
            "miss.json:4",
        ),
        (
            "flat-empty",
            flat("empty.json", r#"{"segments": []}"#),
            "empty.json",
        ),
        (
            "flat-wrong-type",
            flat("type.json", &FLAT_GOOD.replace("[1, 0]", "\"x\"")),
            "type.json:3",
        ),
        ("flat-not-json", flat("text.json", "hello"), "text.json:1"),
        ("flat-empty-file", flat("nothing.json", ""), "nothing.json"),
        (
            "flat-huge-coordinate",
            flat(
                "e308.json",
                &FLAT_GOOD.replace("[0, 0], \"to\": [1, 0]", "[-1e308, 0], \"to\": [1e308, 0]"),
            ),
            "scale",
        ),
        (
            "flat-tiny-scale",
            flat(
                "e-150.json",
                &FLAT_GOOD
                    .replace("[1, 0]", "[1e-150, 0]")
                    .replace("[1, 1]", "[1e-150, 1e-150]")
                    .replace("[0, 1]", "[0, 1e-150]"),
            ),
            "scale",
        ),
        (
            "flat-lossless-room",
            flat("lossless.json", &flat_room(1.0, 1.0)),
            "reflectance 1",
        ),
        (
            "flat-upper-case-ext",
            flat("UPPER.JSON", &FLAT_GOOD.replace("[1, 0]", "[0, 0]")),
            "UPPER.JSON:3",
        ),
    ];
    let mut cases: Vec<Case> = Vec::new();
    for (name, file, needle) in &files {
        cases.push(case(
            &format!("{name} (flatland solve)"),
            &[
                "flatland", "solve", "--scene", file, "--basis", "haar", "--out", &out,
            ],
            &[needle],
        ));
    }
    // A few of the same files through the other flatland commands.
    for (name, file, needle) in files.iter().take(6) {
        cases.push(case(
            &format!("{name} (flatland matrix)"),
            &[
                "flatland", "matrix", "--scene", file, "--n", "8", "--basis", "haar", "--out", &out,
            ],
            &[needle],
        ));
        cases.push(case(
            &format!("{name} (flatland compare)"),
            &[
                "flatland",
                "compare",
                "--scene",
                file,
                "--basis",
                "haar",
                "--max-level",
                "3",
                "--out",
                &out,
            ],
            &[needle],
        ));
    }
    // 3D scene files.
    let cube = cube_json(&dir, 1.0, None);
    let quad = |f: &str, text: &str| write(f, text);
    let quad_files: Vec<(&str, String, &str)> = vec![
        (
            "quad-truncated",
            quad("qtrunc.json", &cube[..200]),
            "qtrunc.json:",
        ),
        ("quad-not-json", quad("qtext.json", "[1, 2"), "qtext.json:1"),
        (
            "quad-unknown-field",
            quad(
                "qunk.json",
                &cube.replacen("\"reflectance\"", "\"reflectence\"", 1),
            ),
            "qunk.json:",
        ),
        (
            "quad-nan",
            quad("qnan.json", &cube.replacen("1.0", "NaN", 1)),
            "qnan.json:",
        ),
        (
            "quad-reflectance",
            quad(
                "qrho.json",
                &cube.replacen("\"reflectance\": 0.5", "\"reflectance\": 2.0", 1),
            ),
            "qrho.json:",
        ),
        (
            "quad-negative-emission",
            quad(
                "qneg.json",
                &cube.replacen("\"emission\": 1.0", "\"emission\": -1.0", 1),
            ),
            "qneg.json:",
        ),
        (
            "quad-scale-up",
            quad("q1e150.json", &cube_json(&dir, 1e150, None)),
            "scale",
        ),
        (
            "quad-scale-down",
            quad("q1e-150.json", &cube_json(&dir, 1e-150, None)),
            "scale",
        ),
        (
            "quad-lossless-cube",
            quad("qlossless.json", &cube_json(&dir, 1.0, Some(1.0))),
            "reflectance 1",
        ),
        (
            "quad-degenerate",
            quad(
                "qdeg.json",
                r#"{"quads": [{"name": "q", "corners": [[0,0,0],[1,0,0],[2,0,0],[3,0,0]], "emission": 1, "reflectance": 0.5}]}"#,
            ),
            "qdeg.json:1",
        ),
        (
            "quad-non-planar",
            quad(
                "qnp.json",
                r#"{"quads": [{"name": "q", "corners": [[0,0,0],[1,0,0],[1,1,0.5],[0,1,0]], "emission": 1, "reflectance": 0.5}]}"#,
            ),
            "non-planar",
        ),
        (
            "quad-empty",
            quad("qempty.json", r#"{"quads": []}"#),
            "qempty.json",
        ),
        (
            "quad-missing-file",
            d("does-not-exist.json"),
            "does-not-exist.json",
        ),
    ];
    // OBJ files (with their MTL).
    write(
        "m.mtl",
        "newmtl wall\nKd 0.5 0.5 0.5\n\nnewmtl light\nKd 0.5 0.5 0.5\nKe 1 1 1\n",
    );
    write("nokd.mtl", "newmtl wall\nKe 1 1 1\n");
    let obj_head = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 0.5 1\n";
    let obj_files: Vec<(&str, String, &str)> = vec![
        (
            "obj-bad-index",
            write("idx.obj", &format!("{obj_head}usemtl wall\nf 1 2 9\n")),
            "idx.obj:",
        ),
        (
            "obj-non-planar",
            write("np.obj", &format!("{obj_head}usemtl wall\nf 1 2 5 4\n")),
            "np.obj:8",
        ),
        (
            "obj-five-vertices",
            write("five.obj", &format!("{obj_head}usemtl wall\nf 1 2 3 5 4\n")),
            "five.obj:8",
        ),
        (
            "obj-no-material",
            write("nomat.obj", &format!("{obj_head}f 1 2 3 4\n")),
            "nomat.obj:7",
        ),
        (
            "obj-unknown-material",
            write(
                "unkmat.obj",
                &format!("{obj_head}usemtl steel\nf 1 2 3 4\n"),
            ),
            "unkmat.obj:8",
        ),
        (
            "obj-usemtl-no-name",
            write("noname.obj", &format!("{obj_head}usemtl\nf 1 2 3 4\n")),
            "noname.obj:7",
        ),
        (
            "obj-missing-mtl",
            write(
                "nomtl.obj",
                "mtllib gone.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nusemtl wall\nf 1 2 3\n",
            ),
            "gone.mtl",
        ),
        (
            "obj-no-kd",
            write(
                "nokd.obj",
                "mtllib nokd.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nusemtl wall\nf 1 2 3\n",
            ),
            "nokd.obj:6",
        ),
        (
            "obj-nan-vertex",
            write(
                "nanv.obj",
                "mtllib m.mtl\nv 0 0 0\nv NaN 0 0\nv 1 1 0\nusemtl wall\nf 1 2 3\n",
            ),
            "nanv.obj",
        ),
        (
            "obj-degenerate-triangle",
            write(
                "degtri.obj",
                "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 2 0 0\nusemtl wall\nf 1 2 3\n",
            ),
            "degtri.obj:6",
        ),
    ];
    for (name, file, needle) in quad_files.iter().chain(&obj_files) {
        cases.push(case(
            &format!("{name} (solve)"),
            &[
                "solve",
                "--scene",
                file,
                "--basis",
                "haar",
                "--max-level",
                "1",
                "--out",
                &out,
            ],
            &[needle],
        ));
    }
    for (name, file, needle) in quad_files.iter().take(5).chain(obj_files.iter().take(3)) {
        cases.push(case(
            &format!("{name} (render)"),
            &[
                "render",
                "--scene",
                file,
                "--basis",
                "haar",
                "--max-level",
                "1",
                "--out",
                &out,
            ],
            &[needle],
        ));
    }
    // Options, across every subcommand.
    let a_file = write("a-file", "not a directory");
    let opts: Vec<Case> = vec![
        case(
            "basis unknown",
            &["basis", "--basis", "m9", "--out", &out],
            &["--basis"],
        ),
        case(
            "basis out is a file",
            &["basis", "--basis", "m2", "--out", &a_file],
            &["a-file", "not a directory"],
        ),
        case(
            "basis out foreign",
            &["basis", "--basis", "m2", "--out", &d("")],
            &["--out", "did not write"],
        ),
        case(
            "basis out unwritable",
            &["basis", "--basis", "m2", "--out", "/proc/wavrad-out"],
            &["/proc/wavrad-out"],
        ),
        case(
            "matrix n negative",
            &[
                "flatland", "matrix", "--scene", &flat_ok, "--n", "-4", "--basis", "haar", "--out",
                &out,
            ],
            &["--n"],
        ),
        case(
            "matrix n not pow2",
            &[
                "flatland", "matrix", "--scene", &flat_ok, "--n", "6", "--basis", "haar", "--out",
                &out,
            ],
            &["--n"],
        ),
        case(
            "matrix n zero",
            &[
                "flatland", "matrix", "--scene", &flat_ok, "--n", "0", "--basis", "haar", "--out",
                &out,
            ],
            &["--n"],
        ),
        case(
            "matrix n huge",
            &[
                "flatland", "matrix", "--scene", &flat_ok, "--n", "1048576", "--basis", "m2",
                "--out", &out,
            ],
            &["--n"],
        ),
        case(
            "matrix pair range",
            &[
                "flatland", "matrix", "--scene", &flat_ok, "--n", "8", "--basis", "haar", "--pair",
                "0,9", "--out", &out,
            ],
            &["--pair"],
        ),
        case(
            "matrix pair text",
            &[
                "flatland", "matrix", "--scene", &flat_ok, "--n", "8", "--basis", "haar", "--pair",
                "a", "--out", &out,
            ],
            &["--pair"],
        ),
        case(
            "matrix pair same",
            &[
                "flatland", "matrix", "--scene", &flat_ok, "--n", "8", "--basis", "haar", "--pair",
                "0,0", "--out", &out,
            ],
            &["--pair"],
        ),
        case(
            "matrix basis",
            &[
                "flatland", "matrix", "--scene", &flat_ok, "--n", "8", "--basis", "f9", "--out",
                &out,
            ],
            &["--basis"],
        ),
        case(
            "matrix out file",
            &[
                "flatland", "matrix", "--scene", &flat_ok, "--n", "8", "--basis", "haar", "--out",
                &a_file,
            ],
            &["a-file"],
        ),
        case(
            "flat solve eps negative",
            &[
                "flatland", "solve", "--scene", &flat_ok, "--basis", "haar", "--eps", "-1",
                "--out", &out,
            ],
            &["--eps"],
        ),
        case(
            "flat solve eps nan",
            &[
                "flatland", "solve", "--scene", &flat_ok, "--basis", "haar", "--eps", "nan",
                "--out", &out,
            ],
            &["--eps"],
        ),
        case(
            "flat solve tol negative",
            &[
                "flatland", "solve", "--scene", &flat_ok, "--basis", "haar", "--tol", "-1e-6",
                "--out", &out,
            ],
            &["--tol"],
        ),
        case(
            "flat solve tol zero",
            &[
                "flatland", "solve", "--scene", &flat_ok, "--basis", "haar", "--tol", "0", "--out",
                &out,
            ],
            &["--tol"],
        ),
        case(
            "flat solve seed negative",
            &[
                "flatland", "solve", "--scene", &flat_ok, "--basis", "haar", "--seed", "-1",
                "--out", &out,
            ],
            &["--seed"],
        ),
        case(
            "flat solve level 64",
            &[
                "flatland",
                "solve",
                "--scene",
                &flat_ok,
                "--basis",
                "haar",
                "--max-level",
                "64",
                "--out",
                &out,
            ],
            &["--max-level"],
        ),
        case(
            "flat solve level 300",
            &[
                "flatland",
                "solve",
                "--scene",
                &flat_ok,
                "--basis",
                "haar",
                "--max-level",
                "300",
                "--out",
                &out,
            ],
            &["--max-level"],
        ),
        case(
            "flat solve bottom-up 12",
            &[
                "flatland",
                "solve",
                "--scene",
                "flatland_scenes/room.json",
                "--basis",
                "haar",
                "--projection",
                "bottom-up",
                "--max-level",
                "12",
                "--out",
                &out,
            ],
            &["--max-level 12", "bottom-up"],
        ),
        case(
            "flat solve dense 14",
            &[
                "flatland",
                "solve",
                "--scene",
                "flatland_scenes/room.json",
                "--basis",
                "m2",
                "--projection",
                "dense",
                "--max-level",
                "14",
                "--out",
                &out,
            ],
            &["--max-level 14"],
        ),
        case(
            "flat solve eps 0 deep",
            &[
                "flatland",
                "solve",
                "--scene",
                "flatland_scenes/room.json",
                "--basis",
                "haar",
                "--eps",
                "0",
                "--max-level",
                "20",
                "--out",
                &out,
            ],
            &["--max-level 20"],
        ),
        case(
            "flat solve max-links 0",
            &[
                "flatland",
                "solve",
                "--scene",
                &flat_ok,
                "--basis",
                "haar",
                "--max-links",
                "0",
                "--out",
                &out,
            ],
            &["--max-links"],
        ),
        case(
            "flat solve max-links bottom-up",
            &[
                "flatland",
                "solve",
                "--scene",
                &flat_ok,
                "--basis",
                "haar",
                "--projection",
                "bottom-up",
                "--max-links",
                "5",
                "--out",
                &out,
            ],
            &["--max-links"],
        ),
        case(
            "flat solve projection",
            &[
                "flatland",
                "solve",
                "--scene",
                &flat_ok,
                "--basis",
                "haar",
                "--projection",
                "sideways",
                "--out",
                &out,
            ],
            &["--projection"],
        ),
        case(
            "flat solve rays",
            &[
                "flatland", "solve", "--scene", &flat_ok, "--basis", "haar", "--rays", "-3",
                "--out", &out,
            ],
            &["--rays"],
        ),
        case(
            "flat solve out foreign",
            &[
                "flatland",
                "solve",
                "--scene",
                &flat_ok,
                "--basis",
                "haar",
                "--out",
                &d(""),
            ],
            &["did not write"],
        ),
        case(
            "compare level 16",
            &[
                "flatland",
                "compare",
                "--scene",
                "flatland_scenes/room.json",
                "--basis",
                "m2",
                "--max-level",
                "16",
                "--out",
                &out,
            ],
            &["--max-level 16"],
        ),
        case(
            "compare level 30",
            &[
                "flatland",
                "compare",
                "--scene",
                "flatland_scenes/room.json",
                "--basis",
                "m2",
                "--max-level",
                "30",
                "--out",
                &out,
            ],
            &["--max-level 30"],
        ),
        case(
            "compare level 64",
            &[
                "flatland",
                "compare",
                "--scene",
                "flatland_scenes/room.json",
                "--basis",
                "m2",
                "--max-level",
                "64",
                "--out",
                &out,
            ],
            &["--max-level 64"],
        ),
        case(
            "compare reference 14",
            &[
                "flatland",
                "compare",
                "--scene",
                "flatland_scenes/room.json",
                "--basis",
                "m2",
                "--reference-level",
                "14",
                "--out",
                &out,
            ],
            &["--reference-level 14"],
        ),
        case(
            "compare eps list",
            &[
                "flatland",
                "compare",
                "--scene",
                "flatland_scenes/room.json",
                "--basis",
                "m2",
                "--eps",
                "1e-2,-1",
                "--out",
                &out,
            ],
            &["--eps"],
        ),
        case(
            "solve basis",
            &["solve", "--scene", "cube", "--basis", "m7", "--out", &out],
            &["--basis"],
        ),
        case(
            "solve scene name",
            &[
                "solve", "--scene", "kitchen", "--basis", "haar", "--out", &out,
            ],
            &["kitchen"],
        ),
        case(
            "solve eps",
            &[
                "solve", "--scene", "cube", "--basis", "haar", "--eps", "-1e-3", "--out", &out,
            ],
            &["--eps"],
        ),
        case(
            "solve tol",
            &[
                "solve", "--scene", "cube", "--basis", "haar", "--tol", "-1", "--out", &out,
            ],
            &["--tol"],
        ),
        case(
            "solve level",
            &[
                "solve",
                "--scene",
                "cube",
                "--basis",
                "haar",
                "--max-level",
                "13",
                "--out",
                &out,
            ],
            &["--max-level"],
        ),
        case(
            "solve memory eps 0",
            &[
                "solve",
                "--scene",
                "cube",
                "--basis",
                "m4",
                "--eps",
                "0",
                "--max-level",
                "8",
                "--out",
                &out,
            ],
            &["--max-level 8"],
        ),
        case(
            "solve samples 0",
            &[
                "solve",
                "--scene",
                "cube",
                "--basis",
                "haar",
                "--samples",
                "0",
                "--out",
                &out,
            ],
            &["--samples"],
        ),
        case(
            "solve samples 4096",
            &[
                "solve",
                "--scene",
                "cube",
                "--basis",
                "haar",
                "--samples",
                "4096",
                "--out",
                &out,
            ],
            &["--samples 4096"],
        ),
        case(
            "solve samples negative",
            &[
                "solve",
                "--scene",
                "cube",
                "--basis",
                "haar",
                "--samples",
                "-8",
                "--out",
                &out,
            ],
            &["--samples"],
        ),
        case(
            "solve max-links 0",
            &[
                "solve",
                "--scene",
                "cube",
                "--basis",
                "haar",
                "--max-links",
                "0",
                "--out",
                &out,
            ],
            &["--max-links"],
        ),
        case(
            "solve seed",
            &[
                "solve", "--scene", "cube", "--basis", "haar", "--seed", "-1", "--out", &out,
            ],
            &["--seed"],
        ),
        case(
            "solve out file",
            &[
                "solve", "--scene", "cube", "--basis", "haar", "--out", &a_file,
            ],
            &["a-file"],
        ),
        case(
            "solve out foreign",
            &[
                "solve",
                "--scene",
                "cube",
                "--basis",
                "haar",
                "--out",
                &d(""),
            ],
            &["did not write"],
        ),
        case(
            "solve out unwritable",
            &[
                "solve",
                "--scene",
                "cube",
                "--basis",
                "haar",
                "--max-level",
                "1",
                "--out",
                "/proc/wavrad-out",
            ],
            &["/proc/wavrad-out"],
        ),
        case(
            "render width 0",
            &[
                "render", "--scene", "cube", "--basis", "haar", "--width", "0", "--out", &out,
            ],
            &["--width"],
        ),
        case(
            "render height huge",
            &[
                "render", "--scene", "cube", "--basis", "haar", "--height", "100000", "--out", &out,
            ],
            &["--height"],
        ),
        case(
            "render spp 0",
            &[
                "render", "--scene", "cube", "--basis", "haar", "--spp", "0", "--out", &out,
            ],
            &["--spp"],
        ),
        case(
            "render camera short",
            &[
                "render", "--scene", "cube", "--basis", "haar", "--camera", "1,2,3", "--out", &out,
            ],
            &["--camera"],
        ),
        case(
            "render camera nan",
            &[
                "render",
                "--scene",
                "cube",
                "--basis",
                "haar",
                "--camera",
                "0.1,0.1,0.5,0.9,0.9,0.4,0,0,1,nan",
                "--out",
                &out,
            ],
            &["--camera"],
        ),
        case(
            "render camera fov",
            &[
                "render",
                "--scene",
                "cube",
                "--basis",
                "haar",
                "--camera",
                "0.1,0.1,0.5,0.9,0.9,0.4,0,0,1,200",
                "--out",
                &out,
            ],
            &["--camera"],
        ),
        case(
            "render exposure negative",
            &[
                "render",
                "--scene",
                "cube",
                "--basis",
                "haar",
                "--exposure",
                "-1",
                "--out",
                &out,
            ],
            &["--exposure"],
        ),
        case(
            "render exposure text",
            &[
                "render",
                "--scene",
                "cube",
                "--basis",
                "haar",
                "--exposure",
                "bright",
                "--out",
                &out,
            ],
            &["--exposure"],
        ),
        case(
            "render eps",
            &[
                "render", "--scene", "cube", "--basis", "haar", "--eps", "-2", "--out", &out,
            ],
            &["--eps"],
        ),
        case(
            "render basis",
            &["render", "--scene", "cube", "--basis", "x", "--out", &out],
            &["--basis"],
        ),
        case(
            "render out file",
            &[
                "render", "--scene", "cube", "--basis", "haar", "--out", &a_file,
            ],
            &["a-file"],
        ),
        case(
            "render ply unwritable",
            &[
                "render",
                "--scene",
                "cube",
                "--basis",
                "haar",
                "--max-level",
                "1",
                "--width",
                "16",
                "--height",
                "12",
                "--export-ply",
                "/proc/wavrad.ply",
                "--out",
                &out,
            ],
            &["/proc/wavrad.ply"],
        ),
        case(
            "study config",
            &["study", "convergence", "--config", "cube", "--out", &out],
            &["--config"],
        ),
        case(
            "study bases",
            &[
                "study",
                "convergence",
                "--config",
                "parallel",
                "--bases",
                "haar,q3",
                "--out",
                &out,
            ],
            &["--bases"],
        ),
        case(
            "study levels",
            &[
                "study",
                "convergence",
                "--config",
                "parallel",
                "--levels",
                "99",
                "--out",
                &out,
            ],
            &["--levels"],
        ),
        case(
            "study eps",
            &[
                "study",
                "convergence",
                "--config",
                "parallel",
                "--eps",
                "1e-3,-1",
                "--out",
                &out,
            ],
            &["--eps"],
        ),
        case(
            "study out file",
            &[
                "study",
                "convergence",
                "--config",
                "parallel",
                "--levels",
                "1",
                "--out",
                &a_file,
            ],
            &["a-file"],
        ),
        case(
            "heightfield interactions",
            &[
                "study",
                "heightfield",
                "--config",
                "perpendicular",
                "--interactions",
                "0",
                "--out",
                &out,
            ],
            &["--interactions"],
        ),
        case(
            "heightfield grid",
            &[
                "study",
                "heightfield",
                "--config",
                "perpendicular",
                "--grid",
                "5000",
                "--out",
                &out,
            ],
            &["--grid"],
        ),
        case(
            "heightfield config",
            &["study", "heightfield", "--config", "office", "--out", &out],
            &["--config"],
        ),
        case(
            "heightfield bases",
            &[
                "study",
                "heightfield",
                "--config",
                "perpendicular",
                "--bases",
                "",
                "--out",
                &out,
            ],
            &["--bases"],
        ),
        case(
            "bench transform n",
            &["bench", "transform", "--n", "-8"],
            &["--n"],
        ),
        case(
            "bench transform huge",
            &["bench", "transform", "--n", "1048576"],
            &["--n"],
        ),
        case(
            "bench assembly huge",
            &["bench", "assembly", "--n", "1048576", "--basis", "m4"],
            &["--n"],
        ),
        case(
            "bench quad case",
            &["bench", "quad", "--case", "kitchen"],
            &["--case"],
        ),
        case(
            "bench quad eps",
            &["bench", "quad", "--case", "parallel-m2", "--eps", "-1"],
            &["--eps"],
        ),
        case(
            "bench refine level",
            &[
                "bench",
                "refine",
                "--scene",
                "flatland_scenes/room.json",
                "--basis",
                "haar",
                "--max-level",
                "64",
            ],
            &["--max-level"],
        ),
        case(
            "bench refine scene",
            &[
                "bench",
                "refine",
                "--scene",
                &d("trunc.json"),
                "--basis",
                "haar",
            ],
            &["trunc.json:"],
        ),
        case(
            "bench render width",
            &["bench", "render", "--scene", "cube", "--width", "0"],
            &["--width"],
        ),
        case(
            "bench render scene",
            &["bench", "render", "--scene", "kitchen"],
            &["kitchen"],
        ),
        case(
            "scene export unknown",
            &["scene", "export", "kitchen", "--out", &d("k.json")],
            &["kitchen"],
        ),
        case(
            "scene export into dir",
            &["scene", "export", "cube", "--out", &out],
            &["out"],
        ),
        case(
            "figures only",
            &["figures", "--only", "nope", "--out", &out],
            &["--only"],
        ),
        case(
            "figures out file",
            &["figures", "--only", "basis", "--out", &a_file],
            &["a-file"],
        ),
        case(
            "figures out foreign",
            &["figures", "--only", "basis", "--out", &d("")],
            &["did not write"],
        ),
        case("unknown subcommand", &["frobnicate"], &["frobnicate"]),
        case(
            "unknown flag",
            &[
                "solve", "--scene", "cube", "--basis", "haar", "--colour", "--out", &out,
            ],
            &["--colour"],
        ),
    ];
    cases.extend(opts);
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
        let stats: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("out/stats.json")).unwrap())
                .unwrap();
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
