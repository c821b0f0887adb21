//! OBJ/MTL import: the cube room reproduces the built-in `cube` (scene and
//! solution), triangles import as degenerate quadrilaterals of the right
//! area, and bad faces are reported with their file, line and face number.

mod common;

use std::path::Path;

use wavrad::basis::Basis;
use wavrad::colour::Colour;
use wavrad::hierarchy::{project_kernel, RefineParams, SolveParams};
use wavrad::quad::geom::{cross, dot, norm, sub};
use wavrad::quad::obj::{self, ObjError};
use wavrad::quad::{QuadWorld, Scene};

fn data(name: &str) -> String {
    format!("{}/tests/data/obj/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn dir() -> std::path::PathBuf {
    Path::new(&data("")).to_path_buf()
}

/// Parses OBJ text with the test MTL libraries at hand.
fn parse(text: &str) -> Result<Scene, ObjError> {
    obj::parse(text, "t.obj", &dir())
}

#[test]
fn cube_obj_reproduces_the_builtin_cube() {
    let imported = Scene::by_name_or_path(&data("cube.obj")).unwrap();
    let builtin = Scene::builtin("cube").unwrap();
    // The same quads: names, corners in order, normals, grey materials.
    assert_eq!(imported, builtin);
    // And the same solution: same basis, eps, level and seed.
    // (Haar keeps the test fast: M2 forces every touching pair of the
    // cube's 12 edges down to level L.)
    let basis = Basis::from_name("haar").unwrap();
    let rp = RefineParams {
        eps: 1e-4,
        max_level: 3,
        ..Default::default()
    };
    let sp = SolveParams {
        tol: 1e-10,
        ..Default::default()
    };
    let a = project_kernel(&QuadWorld::new(imported, 5), &basis, &rp, &sp);
    let b = project_kernel(&QuadWorld::new(builtin, 5), &basis, &rp, &sp);
    assert!(a.converged && b.converged);
    assert_eq!(a.counters.links, b.counters.links);
    assert_eq!(a.channels.len(), 1, "a grey OBJ scene solves one channel");
    let mut mean = 0.0;
    for s in 0..6 {
        for i in 0..9 {
            for j in 0..9 {
                let u = [(i as f64 + 0.3) / 9.0, (j as f64 + 0.55) / 9.0];
                let (x, y) = (a.solution.eval(s, u), b.solution.eval(s, u));
                assert_eq!(x, y, "surface {s} at {u:?}");
                mean += x / (6.0 * 81.0);
            }
        }
    }
    // Not trivially zero: the walls are lit (ρ = 1/2, E = 1 on the ceiling).
    assert!(mean > 0.2, "mean radiosity {mean}");
}

#[test]
fn triangles_import_as_degenerate_quads_with_the_right_area() {
    let s = Scene::by_name_or_path(&data("triangles.obj")).unwrap();
    let names: Vec<&str> = s.quads.iter().map(|q| q.name.as_str()).collect();
    assert_eq!(names, ["floor.0", "floor.1", "lamp"]);
    // Triangles (0,0,0) (2,0,0) (2,1,0) and (0,0,0) (2,1,0) (0,1,0): area 1 each.
    for q in &s.quads[..2] {
        assert!((q.geom.area() - 1.0).abs() < 1e-15, "{}", q.name);
        assert!(
            (q.geom.normal[2] - 1.0).abs() < 1e-15,
            "{} faces up",
            q.name
        );
        assert_eq!(q.reflectance, Colour::Grey(0.6));
        assert_eq!(q.emission, Colour::Grey(0.0));
    }
    // The fourth corner is the midpoint of the longest edge (the diagonal
    // (0,0,0)–(2,1,0)), and the Jacobian integrates to the area.
    let c = s.quads[0].geom.corners;
    assert_eq!(c[3], [1.0, 0.5, 0.0]);
    let g = wavrad::quadrature::GaussLegendre::new(4);
    let mut integral = 0.0;
    for (x, wx) in g.nodes.iter().zip(&g.weights) {
        for (y, wy) in g.nodes.iter().zip(&g.weights) {
            integral += wx * wy * s.quads[0].geom.jacobian([*x, *y]);
        }
    }
    assert!((integral - 1.0).abs() < 1e-14, "∫J = {integral}");
    // The lamp: triangle (0.5,0.2,1) (1,0.8,1) (1.5,0.2,1), area ½·1·0.6, facing down.
    let lamp = &s.quads[2];
    assert!((lamp.geom.area() - 0.3).abs() < 1e-15);
    assert!((lamp.geom.normal[2] + 1.0).abs() < 1e-15);
    assert_eq!(lamp.emission, Colour::Rgb([2.0, 1.5, 1.0]));
    assert_eq!(lamp.reflectance, Colour::Grey(0.0));
    // The JSON format accepts the same degenerate quads.
    let back = Scene::parse(&s.to_json(), "triangles.json").unwrap();
    assert_eq!(back, s);
}

#[test]
fn triangle_corners_cover_the_triangle() {
    // Any orientation of the longest edge: same area, same normal direction.
    let t = [[0.0, 0.0, 0.0], [0.3, 1.0, 0.2], [-0.5, 0.4, 2.0]];
    for k in 0..3 {
        let r = [t[k], t[(k + 1) % 3], t[(k + 2) % 3]];
        let c = obj::triangle_corners(r);
        let n = cross(sub(r[1], r[0]), sub(r[2], r[0]));
        let g = wavrad::quad::geom::QuadGeom::new(c);
        assert!((g.area() - 0.5 * norm(n)).abs() < 1e-14);
        assert!(dot(g.normal, n) > 0.999_999 * norm(n));
        // Corner 3 is the midpoint of the longest edge, between corners 2 and 0.
        let mid = [
            0.5 * (c[2][0] + c[0][0]),
            0.5 * (c[2][1] + c[0][1]),
            0.5 * (c[2][2] + c[0][2]),
        ];
        assert_eq!(c[3], mid);
    }
}

#[test]
fn non_planar_face_is_reported_with_its_line_and_index() {
    let e = Scene::by_name_or_path(&data("nonplanar.obj")).unwrap_err();
    let msg = e.to_string();
    assert_eq!(e.line(), Some(14), "{msg}");
    let want = format!("{}:14: face 2:", data("nonplanar.obj"));
    assert!(msg.starts_with(&want), "{msg}");
    assert!(msg.contains("non-planar"), "{msg}");
    assert!(!msg.contains('\n'), "{msg}");
}

#[test]
fn bad_faces_and_materials_name_line_and_face() {
    let head = "mtllib cube.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 2 0\nusemtl wall\n";
    let cases: [(&str, &str, usize); 8] = [
        // A pentagon.
        ("f 1 2 3 4\nf 1 2 5 3 4\n", "face 2: 5 vertices", 9),
        // A line as a face.
        ("f 1 2\n", "face 1: 2 vertices", 8),
        // Collinear triangle (zero area).
        ("f 1 2 3\nf 1 3 5\n", "face 2: degenerate triangle", 9),
        // A repeated vertex in a quad (zero-length edge): rejected, not guessed.
        (
            "f 1 2 3 3\n",
            "face 1: quad `unnamed_object`: vertices: non-convex",
            8,
        ),
        // Self-intersecting (bow tie).
        (
            "f 1 3 2 4\n",
            "face 1: quad `unnamed_object`: vertices: non-convex",
            8,
        ),
        // Vertex index beyond those defined.
        ("f 1 2 9\n", "face 1: vertex index 9 out of range", 8),
        // A material that the library does not define.
        (
            "usemtl glass\nf 1 2 3 4\n",
            "face 1: material `glass` is not in any",
            9,
        ),
        // Bad number.
        ("v 1 x 0\nf 1 2 3\n", "`v` needs 3 numbers", 8),
    ];
    for (body, want, line) in cases {
        let e = parse(&format!("{head}{body}")).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains(want), "{msg}");
        assert!(msg.starts_with(&format!("t.obj:{line}:")), "{msg}");
        assert!(!msg.contains('\n'), "{msg}");
    }
    // No material at all.
    let e = parse("v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n").unwrap_err();
    assert!(
        e.to_string().contains("t.obj:4: face 1: no material"),
        "{e}"
    );
    // Missing and malformed material libraries name the MTL file.
    let e = parse("mtllib nosuch.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n").unwrap_err();
    assert!(e.to_string().contains("nosuch.mtl: cannot read"), "{e}");
    // A reflectance above 1 in the MTL is a material error at the face.
    let tmp = common::scratch("obj", "files");
    std::fs::write(
        tmp.join("m.mtl"),
        "newmtl hot\nKd 1.5 0.2 0.2\nnewmtl short\nKd 0.5\n",
    )
    .unwrap();
    let text = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nusemtl hot\nf 1 2 3\n";
    let e = obj::parse(text, "t.obj", &tmp).unwrap_err().to_string();
    assert!(e.contains("m.mtl:4: `Kd` needs three numbers"), "{e}");
    std::fs::write(tmp.join("m.mtl"), "newmtl hot\nKd 1.5 0.2 0.2\n").unwrap();
    let e = obj::parse(text, "t.obj", &tmp).unwrap_err().to_string();
    assert!(
        e.starts_with("t.obj:6: face 1:") && e.contains("material `hot` Kd"),
        "{e}"
    );
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn cli_reports_a_bad_obj_in_one_line_with_exit_code_2() {
    let out = common::fresh("obj", "cli");
    let r = common::bin()
        .args([
            "solve",
            "--scene",
            &data("nonplanar.obj"),
            "--basis",
            "m2",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(2));
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("nonplanar.obj:14: face 2:"), "{err}");
    assert!(!out.exists(), "nothing written");
}

#[test]
fn the_shipped_sample_obj_is_the_cube_room_and_solves_from_the_cli() {
    // README's OBJ example: docs/scenes/cube_room.obj with its .mtl.
    let sample = format!("{}/docs/scenes/cube_room.obj", env!("CARGO_MANIFEST_DIR"));
    let imported = Scene::by_name_or_path(&sample).unwrap();
    assert_eq!(imported, Scene::builtin("cube").unwrap());
    let out = common::fresh("obj", "sample");
    let r = common::bin()
        .args([
            "--quiet",
            "solve",
            "--scene",
            &sample,
            "--basis",
            "haar",
            "--max-level",
            "3",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let stats = common::read_stats(&out);
    assert!(stats["links"].as_u64().unwrap() > 0, "{stats}");
    assert!(out.join("samples.csv").exists());
    let _ = std::fs::remove_dir_all(&out);
}
