//! The bad scene files of the hostile table: flatland JSON, 3D JSON and
//! OBJ, each through the commands that read it.

use super::table::{case, cube_json, flat_room, Case, Table, FLAT_GOOD};

/// Every bad file, written into the table's directory, as cases.
pub fn cases(t: &Table) -> Vec<Case> {
    let (dir, out) = (t.dir.clone(), t.out.clone());
    let write = |f: &str, text: &str| t.write(f, text);
    let d = |f: &str| t.path(f);
    // Bad files.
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
    cases
}
