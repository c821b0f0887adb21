//! The built-in `office` scene (Fig 14): size, validity, orientation (every
//! quad faces free space), touching furniture, JSON round trip, and
//! `wavrad scene export`.

mod common;

use common::wavrad;

use wavrad::colour::Colour;
use wavrad::quad::geom::{add, dot, scale, sub, V3};
use wavrad::quad::{Quad, Scene};

fn office() -> Scene {
    Scene::builtin("office").unwrap()
}

fn centre(q: &Quad) -> V3 {
    let c = q.geom.corners;
    scale(add(add(c[0], c[1]), add(c[2], c[3])), 0.25)
}

/// The group of a quad: its name without the last component
/// (`desk2.leg3.east` → `desk2.leg3`, `floor.t1_2` → `floor`).
fn group(name: &str) -> &str {
    name.rsplit_once('.').map(|(g, _)| g).unwrap_or(name)
}

fn is_shell(name: &str) -> bool {
    ["floor.", "ceiling.", "wall_", "door.", "light"]
        .iter()
        .any(|p| name.starts_with(p))
}

/// Axis-aligned bounds of every furniture box (a group of faces).
fn boxes(scene: &Scene) -> Vec<(String, V3, V3)> {
    let mut out: Vec<(String, V3, V3)> = Vec::new();
    for q in scene.quads.iter().filter(|q| !is_shell(&q.name)) {
        let g = group(&q.name);
        let i = match out.iter().position(|(n, _, _)| n == g) {
            Some(i) => i,
            None => {
                out.push((g.to_string(), [f64::INFINITY; 3], [f64::NEG_INFINITY; 3]));
                out.len() - 1
            }
        };
        for c in q.geom.corners {
            for (k, &x) in c.iter().enumerate() {
                out[i].1[k] = out[i].1[k].min(x);
                out[i].2[k] = out[i].2[k].max(x);
            }
        }
    }
    out
}

#[test]
fn office_is_large_lit_coloured_and_valid() {
    let s = office();
    assert!(s.quads.len() >= 500, "{} quads", s.quads.len());
    let lights: Vec<&Quad> = s.quads.iter().filter(|q| q.emission.max() > 0.0).collect();
    assert!(lights.len() >= 4, "{} emitters", lights.len());
    for l in &lights {
        assert!(l.name.starts_with("light"), "{}", l.name);
        // Facing down, set into the ceiling.
        assert!(
            dot(l.geom.normal, [0.0, 0.0, -1.0]) > 1.0 - 1e-12,
            "{}",
            l.name
        );
        assert!(l.geom.corners.iter().all(|c| c[2] == 3.0));
    }
    let saturated = |c: Colour| {
        let [r, g, b] = c.rgb();
        r.max(g).max(b) - r.min(g).min(b) > 0.4
    };
    assert!(s.quads.iter().any(|q| saturated(q.reflectance)));
    assert!(s
        .quads
        .iter()
        .any(|q| q.name.starts_with("wall_east") && saturated(q.reflectance)));
    // Every quad passes the file format's validation again, and names are unique.
    let mut names: Vec<&str> = s.quads.iter().map(|q| q.name.as_str()).collect();
    for q in &s.quads {
        let again = Quad::new(&q.name, q.geom.corners, q.emission, q.reflectance).unwrap();
        assert_eq!(&again, q);
        assert!(q.geom.area() > 0.0);
    }
    names.sort_unstable();
    let n = names.len();
    names.dedup();
    assert_eq!(names.len(), n, "duplicate quad names");
}

#[test]
fn every_quad_faces_free_space_inside_the_room() {
    let s = office();
    let solids = boxes(&s);
    let in_room =
        |p: V3| p[0] > 0.0 && p[0] < 6.0 && p[1] > -0.12 && p[1] < 4.0 && p[2] > 0.0 && p[2] < 3.0;
    let in_solid = |p: V3| {
        solids
            .iter()
            .find(|(_, lo, hi)| (0..3).all(|k| p[k] > lo[k] && p[k] < hi[k]))
            .map(|(n, _, _)| n.as_str())
    };
    for q in &s.quads {
        // Points just in front of a 5×5 grid on the quad: all inside the
        // room (the door recess reaches to y = −0.12), and not all inside
        // furniture (a wall may be partly hidden behind a cabinet, a shelf
        // board partly under books, but no quad is buried).
        let front: Vec<V3> = (0..25)
            .map(|i| {
                let uv = [
                    (i % 5) as f64 / 4.0 * 0.98 + 0.01,
                    (i / 5) as f64 / 4.0 * 0.98 + 0.01,
                ];
                add(q.geom.point(uv), scale(q.geom.normal, 1e-4))
            })
            .collect();
        assert!(
            front.iter().all(|&p| in_room(p)),
            "{} faces out of the room",
            q.name
        );
        assert!(
            front.iter().any(|&p| in_solid(p).is_none()),
            "{} faces into {:?}",
            q.name,
            in_solid(front[12])
        );
        // Furniture faces point away from their box's centre.
        if !is_shell(&q.name) {
            let (_, lo, hi) = solids.iter().find(|(n, _, _)| n == group(&q.name)).unwrap();
            let mid = scale(add(*lo, *hi), 0.5);
            assert!(dot(q.geom.normal, sub(centre(q), mid)) > 0.0, "{}", q.name);
        }
    }
}

#[test]
fn furniture_touches_the_floor_walls_and_each_other() {
    let s = office();
    let find = |n: &str| {
        s.quads
            .iter()
            .find(|q| q.name == n)
            .unwrap_or_else(|| panic!("no quad {n}"))
    };
    // Desk legs stand on the floor and reach the underside of the top.
    let leg = find("desk1.leg1.west");
    let bottom = find("desk1.slab.bottom");
    let zs: Vec<f64> = leg.geom.corners.iter().map(|c| c[2]).collect();
    assert_eq!(zs.iter().cloned().fold(f64::INFINITY, f64::min), 0.0);
    assert_eq!(
        zs.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
        bottom.geom.corners[0][2]
    );
    // desk1's top reaches the north wall; its face there is omitted.
    let top = find("desk1.slab.top");
    assert!(top.geom.corners.iter().any(|c| c[1] == 4.0));
    assert!(s.index_of("desk1.slab.north").is_none());
    // desk2 touches the partition: the face there is omitted.
    let p = find("partition.west");
    let t2 = find("desk2.slab.top");
    assert!(t2.geom.corners.iter().any(|c| c[0] == p.geom.corners[0][0]));
    assert!(s.index_of("desk2.slab.east").is_none());
    // Nothing has a bottom face on the floor.
    assert!(s.quads.iter().all(
        |q| !(q.geom.normal == [0.0, 0.0, -1.0] && q.geom.corners.iter().all(|c| c[2] == 0.0))
    ));
}

#[test]
fn office_json_round_trips() {
    let s = office();
    let text = s.to_json();
    let back = Scene::parse(&text, "office.json").unwrap();
    assert_eq!(back.quads.len(), s.quads.len());
    for (a, b) in back.quads.iter().zip(&s.quads) {
        assert_eq!(a, b, "{}", b.name);
    }
}

#[test]
fn scene_export_writes_the_builtin_as_json() {
    let dir = common::fresh("office", "export");
    let file = dir.join("office.json");
    let r = wavrad(&["scene", "export", "office", "--out", file.to_str().unwrap()]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let back = Scene::load(&file).unwrap();
    let s = office();
    assert_eq!(back.quads.len(), s.quads.len());
    for (a, b) in back.quads.iter().zip(&s.quads) {
        assert_eq!(a, b, "{}", b.name);
    }
    // The export is also a scene the solver takes by path.
    assert_eq!(
        Scene::by_name_or_path(file.to_str().unwrap()).unwrap(),
        back
    );
    // Unknown name: one line, exit code 2, nothing written.
    let bad = dir.join("nosuch.json");
    let r = wavrad(&["scene", "export", "nosuch", "--out", bad.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(2));
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("unknown built-in scene `nosuch`"), "{err}");
    assert!(!bad.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
