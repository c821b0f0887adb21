//! The library pipelines (`quad::solve`, `flatland::solve`) reproduce the
//! command line from a few lines of Rust: the same files, byte for byte
//! (stats.json up to its timings and memory). And their refusals are typed.

mod common;

use std::path::Path;

use wavrad::basis::Basis;
use wavrad::pipeline::LinkCap;
use wavrad::{defaults, flatland, quad};

/// stats.json without the keys that time or measure the run.
fn stats_without_timings(dir: &Path) -> serde_json::Value {
    let mut v = common::read_stats(dir);
    v.as_object_mut()
        .unwrap()
        .retain(|k, _| !k.contains("seconds") && !k.contains("peak"));
    v
}

fn same_files(cli: &Path, lib: &Path, files: &[&str]) {
    for f in files {
        assert_eq!(
            std::fs::read(cli.join(f)).unwrap(),
            std::fs::read(lib.join(f)).unwrap(),
            "{f} differs"
        );
    }
    assert_eq!(stats_without_timings(cli), stats_without_timings(lib));
}

#[test]
fn quad_solve_reproduces_wavrad_solve() {
    let (cli, lib) = (
        common::fresh("pipeline", "quad-cli"),
        common::scratch("pipeline", "quad-lib"),
    );
    let o = common::wavrad(&[
        "--quiet",
        "solve",
        "--scene",
        "parallel",
        "--basis",
        "m2",
        "--max-level",
        "2",
        "--error",
        "composite",
        "--samples",
        "8",
        "--out",
        cli.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let scene = quad::Scene::builtin("parallel").unwrap();
    let options = quad::Options {
        max_level: 2,
        samples: Some(8),
        error: quad::ErrorRule::Composite,
        ..quad::Options::new("parallel", Basis::from_name("m2").unwrap())
    };
    let solved = quad::solve(&scene, &options).unwrap();
    solved.write(&lib).unwrap();

    same_files(&cli, &lib, &["samples.csv", "render.png"]);
    let s = &solved.stats;
    assert_eq!(
        (s.eps, s.tol, s.seed),
        (defaults::EPS, defaults::TOL, defaults::SEED)
    );
    assert!(s.relative_l1_error.unwrap() >= 0.99 * s.floor_l1_error.unwrap());
    assert_eq!(solved.samples().rows.len(), 2 * 8 * 8);
    assert_eq!(solved.link_cap, LinkCap::Unlimited);
}

#[test]
fn flatland_solve_reproduces_wavrad_flatland_solve() {
    let scene_path = "flatland_scenes/occluded.json";
    let (cli, lib) = (
        common::fresh("pipeline", "flat-cli"),
        common::scratch("pipeline", "flat-lib"),
    );
    let o = common::wavrad(&[
        "--quiet",
        "flatland",
        "solve",
        "--scene",
        scene_path,
        "--basis",
        "m2",
        "--max-level",
        "5",
        "--out",
        cli.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let scene = flatland::Scene::load(Path::new(scene_path)).unwrap();
    let options = flatland::Options {
        name: scene_path.into(),
        max_level: 5,
        ..flatland::Options::new(Basis::from_name("m2").unwrap())
    };
    flatland::solve(&scene, &options)
        .unwrap()
        .write(&lib)
        .unwrap();

    same_files(&cli, &lib, &["solution.csv", "solution.png", "links.png"]);
}

#[test]
fn refusals_are_typed() {
    let cube = quad::Scene::builtin("cube").unwrap();
    let haar = Basis::from_name("haar").unwrap();
    let with = |f: &dyn Fn(&mut quad::Options)| {
        let mut o = quad::Options::new("cube", haar.clone());
        f(&mut o);
        quad::Plan::new(&cube, &o).err()
    };
    assert_eq!(
        with(&|o| o.max_level = 13),
        Some(quad::SolveError::LevelTooDeep { level: 13 })
    );
    assert_eq!(
        with(&|o| o.samples = Some(0)),
        Some(quad::SolveError::SamplesOutOfRange { samples: 0 })
    );
    assert_eq!(
        with(&|o| o.max_links = Some(0)),
        Some(quad::SolveError::NoLinks)
    );
    assert!(matches!(
        with(&|o| {
            o.eps = 0.0;
            o.max_level = 8;
        }),
        Some(quad::SolveError::FullMatrixTooLarge { pairs: 30, .. })
    ));
    // eps > 0 on a small budget: capped at the links that fit, not refused.
    let small = quad::Options {
        memory_budget: Some(1 << 20),
        ..quad::Options::new("cube", haar.clone())
    };
    let plan = quad::Plan::new(&cube, &small).unwrap();
    let per_link = wavrad::pipeline::link_bytes(1);
    assert_eq!(
        plan.link_cap,
        LinkCap::Memory(((1u128 << 20) / per_link) as usize)
    );

    let room = flatland::Scene::load(Path::new("flatland_scenes/room.json")).unwrap();
    let mut o = flatland::Options::new(haar);
    o.projection = flatland::Projection::Dense;
    o.max_level = 14;
    assert!(matches!(
        flatland::Plan::new(&room, &o).err(),
        Some(flatland::SolveError::DenseWork { .. })
    ));
    o.max_level = 4;
    o.max_links = Some(10);
    assert!(matches!(
        flatland::Plan::new(&room, &o).err(),
        Some(flatland::SolveError::LinksNeedTopDown { .. })
    ));
}
