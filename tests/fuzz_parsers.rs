//! Mutated valid scenes fed to the parsers (flatland JSON, 3D JSON, OBJ,
//! MTL and MGF): truncations, byte flips, swapped numbers, huge and tiny values. The
//! parsers must never panic, and either load the scene or give one clear,
//! one-line error.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

use proptest::prelude::*;
use wavrad::quad::obj;

const FLAT: &str = include_str!("../flatland_scenes/room.json");
const OBJ: &str = include_str!("../docs/scenes/cube_room.obj");
const MTL: &str = include_str!("../docs/scenes/cube_room.mtl");
const MGF: &str = include_str!("../scenes/mgf/room.mgf");
const MGF_NESTED: &str = include_str!("data/mgf/nested.mgf");

fn cube_json() -> String {
    wavrad::quad::Scene::builtin("cube").unwrap().to_json()
}

/// One mutation of `text`.
#[derive(Debug, Clone)]
enum Mutation {
    Truncate(usize),
    Flip(usize, u8),
    SwapNumbers(usize, usize),
    Number(usize, &'static str),
    Delete(usize, usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let extreme = prop::sample::select(vec![
        "1e308",
        "-1e308",
        "1e400",
        "1e-308",
        "5e-324",
        "-0",
        "0",
        "NaN",
        "inf",
        "1e-150",
        "1e150",
        "-1",
        "2",
        "18446744073709551616",
        "",
    ]);
    prop_oneof![
        any::<usize>().prop_map(Mutation::Truncate),
        (any::<usize>(), 32u8..127).prop_map(|(i, b)| Mutation::Flip(i, b)),
        (any::<usize>(), any::<usize>()).prop_map(|(i, j)| Mutation::SwapNumbers(i, j)),
        (any::<usize>(), extreme).prop_map(|(i, v)| Mutation::Number(i, v)),
        (any::<usize>(), 1usize..40).prop_map(|(i, n)| Mutation::Delete(i, n)),
    ]
}

/// Byte ranges of the numbers in `text`.
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_digit() || (b[i] == b'-' && i + 1 < b.len() && b[i + 1].is_ascii_digit()) {
            let s = i;
            i += 1;
            while i < b.len() && (b[i].is_ascii_digit() || b"+-.eE".contains(&b[i])) {
                i += 1;
            }
            out.push((s, i));
        } else {
            i += 1;
        }
    }
    out
}

fn apply(text: &str, m: &Mutation) -> String {
    let b = text.as_bytes();
    if b.is_empty() {
        return String::new();
    }
    let n = b.len();
    let nums = numbers(text);
    let bytes: Vec<u8> = match *m {
        Mutation::Truncate(i) => b[..i % n].to_vec(),
        Mutation::Flip(i, c) => {
            let mut v = b.to_vec();
            v[i % n] = c;
            v
        }
        Mutation::Delete(i, k) => {
            let s = i % n;
            let e = (s + k).min(b.len());
            [&b[..s], &b[e..]].concat()
        }
        Mutation::SwapNumbers(i, j) if nums.len() >= 2 => {
            let (a, c) = (nums[i % nums.len()], nums[j % nums.len()]);
            let (x, y) = if a.0 <= c.0 { (a, c) } else { (c, a) };
            if x == y {
                b.to_vec()
            } else {
                [
                    &b[..x.0],
                    &b[y.0..y.1],
                    &b[x.1..y.0],
                    &b[x.0..x.1],
                    &b[y.1..],
                ]
                .concat()
            }
        }
        Mutation::Number(i, v) if !nums.is_empty() => {
            let (s, e) = nums[i % nums.len()];
            [&b[..s], v.as_bytes(), &b[e..]].concat()
        }
        _ => b.to_vec(),
    };
    String::from_utf8_lossy(&bytes).into_owned()
}

/// The parse did not panic, and an error is one non-empty line.
fn check<E: std::fmt::Display>(
    r: std::thread::Result<Result<impl Sized, E>>,
) -> Result<(), String> {
    match r {
        Err(_) => Err("the parser panicked".into()),
        Ok(Ok(_)) => Ok(()),
        Ok(Err(e)) => {
            let msg = e.to_string();
            if msg.trim().is_empty() || msg.trim().lines().count() != 1 {
                Err(format!("not one line: {msg:?}"))
            } else {
                Ok(())
            }
        }
    }
}

fn scratch() -> PathBuf {
    let d = std::env::temp_dir().join(format!("wavrad-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn flatland_json_never_panics(ms in prop::collection::vec(mutation(), 1..4)) {
        let text = ms.iter().fold(FLAT.to_string(), |t, m| apply(&t, m));
        let r = catch_unwind(|| wavrad::flatland::Scene::from_json_str(&text, "room.json"));
        prop_assert!(check(r).is_ok(), "{:?}", ms);
    }

    #[test]
    fn quad_json_never_panics(ms in prop::collection::vec(mutation(), 1..4)) {
        let text = ms.iter().fold(cube_json(), |t, m| apply(&t, m));
        let r = catch_unwind(|| wavrad::quad::Scene::parse(&text, "cube.json"));
        prop_assert!(check(r).is_ok(), "{:?}", ms);
    }

    #[test]
    fn mgf_never_panics(ms in prop::collection::vec(mutation(), 1..4), nested in any::<bool>()) {
        let base = if nested { MGF_NESTED } else { MGF };
        let text = ms.iter().fold(base.to_string(), |t, m| apply(&t, m));
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/mgf");
        let r = catch_unwind(AssertUnwindSafe(|| wavrad::quad::mgf::parse(&text, "room.mgf", &dir)));
        prop_assert!(check(r).is_ok(), "{:?}", ms);
    }

    #[test]
    fn obj_never_panics(ms in prop::collection::vec(mutation(), 1..4)) {
        let text = ms.iter().fold(OBJ.to_string(), |t, m| apply(&t, m));
        let dir = scratch();
        std::fs::write(dir.join("cube_room.mtl"), MTL).unwrap();
        let r = catch_unwind(AssertUnwindSafe(|| obj::parse(&text, "cube_room.obj", &dir)));
        prop_assert!(check(r).is_ok(), "{:?}", ms);
    }

    #[test]
    fn mtl_never_panics(ms in prop::collection::vec(mutation(), 1..4), k in 0u32..1_000_000) {
        let mtl = ms.iter().fold(MTL.to_string(), |t, m| apply(&t, m));
        let dir = scratch().join(format!("mtl-{k}"));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("cube_room.mtl"), &mtl).unwrap();
        let r = catch_unwind(AssertUnwindSafe(|| obj::parse(OBJ, "cube_room.obj", &dir)));
        let _ = std::fs::remove_dir_all(&dir);
        prop_assert!(check(r).is_ok(), "{:?}", ms);
    }
}

#[test]
fn the_unmutated_scenes_load() {
    assert!(wavrad::flatland::Scene::from_json_str(FLAT, "room.json").is_ok());
    assert!(wavrad::quad::Scene::parse(&cube_json(), "cube.json").is_ok());
    // A directory of its own: obj_never_panics rewrites scratch()'s
    // cube_room.mtl on every case, and a read between its truncation and
    // its write saw an empty file (seen once in a CI run).
    let dir = scratch().join("unmutated");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("cube_room.mtl"), MTL).unwrap();
    assert!(obj::parse(OBJ, "cube_room.obj", &dir).is_ok());
}

#[test]
fn a_mutation_can_break_a_scene() {
    // The mutations reach the parsers' error paths (the property is not
    // vacuous): truncating the room halfway is an error naming the file.
    let e =
        wavrad::flatland::Scene::from_json_str(&FLAT[..FLAT.len() / 2], "room.json").unwrap_err();
    assert!(e.to_string().contains("room.json:"), "{e}");
    let e = wavrad::quad::Scene::parse(
        &apply(&cube_json(), &Mutation::Number(0, "NaN")),
        "cube.json",
    )
    .unwrap_err();
    assert!(e.to_string().contains("cube.json:"), "{e}");
}
