//! `wavrad solve --max-level auto`: refinement without a preset depth, down
//! to a minimum element area, as the oracle asks.

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

use common::bin;
use wavrad::basis::Basis;
use wavrad::quad::{self, Scene};

fn scratch(name: &str) -> PathBuf {
    common::fresh("max-level-auto", name)
}

fn solve(args: &[&str], out: &Path) -> Output {
    bin()
        .args(["--quiet", "solve"])
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .expect("run wavrad")
}

#[test]
fn auto_level_is_the_deepest_level_the_area_allows() {
    // parallel: a 2×2 receiver and a 1×1 emitter, total area 5.
    let scene = Scene::builtin("parallel").unwrap();
    // 4 / 4^L ≥ 5e-6 ⇔ L ≤ 9.8; 4 / 4^L ≥ 5e-2 ⇔ L ≤ 3.2.
    assert_eq!(quad::pipeline::auto_level(&scene, 1e-6), 9);
    assert_eq!(quad::pipeline::auto_level(&scene, 1e-2), 3);
    assert_eq!(quad::pipeline::auto_level(&scene, 0.9), 0);
    assert_eq!(
        quad::pipeline::auto_level(&scene, 1e-30),
        quad::pipeline::MAX_LEVEL
    );
}

#[test]
fn a_coarse_minimum_area_is_the_fixed_level() {
    // perpendicular (two unit squares, total 2) at min area 1e-3 · 2:
    // elements of level 4 (1/256) are the smallest allowed, and no node
    // above level 4 is kept from splitting, so the links are those of
    // --max-level 4 exactly.
    let (a, b) = (scratch("coarse-auto"), scratch("coarse-fixed"));
    let common = [
        "--scene",
        "perpendicular",
        "--basis",
        "m2",
        "--samples",
        "8",
    ];
    let o = solve(
        &[
            &common[..],
            &["--max-level", "auto", "--min-element-area", "1e-3"],
        ]
        .concat(),
        &a,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = solve(&[&common[..], &["--max-level", "4"]].concat(), &b);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        std::fs::read(a.join("samples.csv")).unwrap(),
        std::fs::read(b.join("samples.csv")).unwrap()
    );
    let sa = common::read_stats(&a);
    let sb = common::read_stats(&b);
    assert_eq!(sa["max_level"], 4);
    assert_eq!(sa["min_element_area"], 1e-3);
    assert_eq!(sa["links"], sb["links"]);
    assert!(sb.get("min_element_area").is_none());
}

#[test]
fn auto_refines_the_singular_edge_deeper_than_a_fixed_level() {
    // perpendicular's radiosity is singular along the shared edge: with no
    // preset depth the oracle refines there past level 4, and the error
    // falls below the fixed level's at the same eps.
    let scene = Scene::builtin("perpendicular").unwrap();
    let basis = Basis::from_name("m3").unwrap();
    let fixed = quad::Options {
        eps: 1e-4,
        max_level: 4,
        samples: Some(1),
        ..quad::Options::new("perpendicular", basis.clone())
    };
    let auto = quad::Options {
        min_element_area: Some(1e-6),
        ..fixed.clone()
    };
    let f = quad::solve(&scene, &fixed).unwrap();
    let a = quad::solve(&scene, &auto).unwrap();
    assert_eq!(a.stats.max_level, 9);
    let deepest = a
        .result
        .links
        .iter()
        .map(|l| l.recv.level.max(l.src.level))
        .max();
    assert!(deepest.unwrap() > 4, "deepest link level {deepest:?}");
    assert!(a.result.links.len() > f.result.links.len());
    let (ea, ef) = (
        a.stats.grid_l1_error.unwrap(),
        f.stats.grid_l1_error.unwrap(),
    );
    assert!(ea < ef, "auto {ea} vs fixed {ef}");
    // No element below the minimum area: 1e-6 of 2, elements of 4^-L.
    assert!(deepest.unwrap() <= 9);
}

#[test]
fn auto_needs_eps_and_min_area_needs_auto() {
    let out = scratch("refused");
    for (args, needle) in [
        (
            vec!["--max-level", "auto", "--eps", "0"],
            "--max-level auto: needs --eps > 0",
        ),
        (
            vec!["--min-element-area", "1e-4"],
            "--min-element-area: only with --max-level auto",
        ),
        (
            vec!["--max-level", "auto", "--min-element-area", "2"],
            "--min-element-area 2",
        ),
        (vec!["--max-level", "deep"], "--max-level"),
    ] {
        let all = [&["--scene", "parallel", "--basis", "m2"][..], &args[..]].concat();
        let o = solve(&all, &out);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
}
