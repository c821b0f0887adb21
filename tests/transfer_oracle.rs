//! The transfer oracle (`--oracle transfer`, docs/DESIGN.md "The transfer
//! oracle"): its estimate against a fine rule, its links' constant-source
//! column against the world's accurate coefficients, the furnace and the
//! occluded scene against the kernel oracle, the analytic receivers against
//! the closed form, eps = 0 against the kernel oracle bit for bit, and the
//! same result on any thread count.

mod common;

use wavrad::basis::Basis;
use wavrad::hierarchy::oracle::{ask_oracle_sampled, ask_transfer, OracleRule, OracleSamples};
use wavrad::hierarchy::{
    project_kernel, Domain, NodeKey, Oracle, RefineParams, SolveParams, Square, World,
};
use wavrad::quad::{self, QuadWorld, Scene};
use wavrad::quadrature::GaussLegendre;

fn params(eps: f64, level: u8, oracle: Oracle) -> RefineParams {
    RefineParams {
        eps,
        max_level: level,
        oracle,
        ..Default::default()
    }
}

/// Receiver nodes of `parallel` at levels 2–4 against the emitter's root
/// and its level-1 children: near and far, large and small.
fn parallel_pairs() -> Vec<(NodeKey, NodeKey)> {
    let mut v = Vec::new();
    for level in 2..=4u8 {
        let n = 1u64 << (2 * level);
        for index in (0..n).step_by((n as usize / 7).max(1)) {
            let p = NodeKey::new(0, level, index);
            v.push((p, NodeKey::root(1)));
            for c in 0..4 {
                v.push((p, NodeKey::new(1, 1, c)));
            }
        }
    }
    v
}

/// The transfer misfit `∫_p |t − t̂|` of the oracle's (n+1)-point check
/// against the same quantity on a 24 × 24 Gauss rule over p (t̂ the same
/// fit from the basis's sample points): the estimate is within a factor of
/// the truth where t is smooth over p.
#[test]
fn transfer_estimate_follows_a_fine_rule() {
    let world = QuadWorld::new(Scene::builtin("parallel").unwrap(), 0);
    let fine = GaussLegendre::new(24);
    for name in ["m2", "m3", "m4"] {
        let basis = Basis::from_name(name).unwrap();
        let rule = OracleRule::new(&basis);
        let m = basis.m();
        let (mut worst_lo, mut worst_hi) = (f64::INFINITY, 0.0f64);
        for (p, q) in parallel_pairs() {
            let (estimate, _, _) = ask_transfer(&world, &rule, p, q).expect("a closed form");
            // t at the sample points, its interpolating polynomial (M Gauss
            // points per axis: Lagrange), and ∫_p |t − t̂| on the fine rule.
            let (lo, w) = Square::param_box(p);
            let mut us = Vec::new();
            Square::points(lo, w, &rule.samples, &mut us);
            let mut ts = vec![0.0; us.len()];
            assert!(world.constant_transfer(0, &us, q, &mut ts));
            let lagrange = |x: f64, i: usize| {
                (0..m)
                    .filter(|&j| j != i)
                    .map(|j| (x - rule.samples[j]) / (rule.samples[i] - rule.samples[j]))
                    .product::<f64>()
            };
            let mut truth = 0.0;
            for (a, wa) in fine.mapped(0.0, 1.0) {
                for (b, wb) in fine.mapped(0.0, 1.0) {
                    let u = [lo[0] + w * a, lo[1] + w * b];
                    let mut t = [0.0];
                    world.constant_transfer(0, &[u], q, &mut t);
                    let mut fit = 0.0;
                    for i in 0..m {
                        for j in 0..m {
                            fit += ts[i * m + j] * lagrange(a, i) * lagrange(b, j);
                        }
                    }
                    truth += wa * wb * (t[0] - fit).abs();
                }
            }
            truth *= Square::measure(w);
            if truth > 1e-9 {
                worst_lo = worst_lo.min(estimate / truth);
                worst_hi = worst_hi.max(estimate / truth);
            }
        }
        eprintln!("{name}: transfer estimate / fine-rule misfit in [{worst_lo:.3}, {worst_hi:.3}]");
        assert!(
            worst_lo > 0.5 && worst_hi < 2.0,
            "{name}: estimate/truth in [{worst_lo}, {worst_hi}]"
        );
    }
}

/// A link made from the transfer oracle's samples carries the accurate
/// constant-source column: against the world's own coefficients at full
/// accuracy, its error is at most about the transfer misfit.
#[test]
fn transfer_links_carry_the_accurate_constant_column() {
    let world = QuadWorld::new(Scene::builtin("parallel").unwrap(), 0);
    for name in ["m2", "m3", "m4"] {
        let basis = Basis::from_name(name).unwrap();
        let rule = OracleRule::new(&basis);
        let n = basis.m() * basis.m();
        let mut worst = 0.0f64;
        for (p, q) in parallel_pairs() {
            let (_, g) = ask_oracle_sampled(&world, &rule, p, q);
            let (transfer, _, t) = ask_transfer(&world, &rule, p, q).unwrap();
            let samples = OracleSamples {
                values: &g,
                nodes: &rule.eval_nodes,
                weights: &rule.eval_weights,
                transfer: Some(&t),
                source_constant: false,
                seen: None,
            };
            let sampled = world.link_coefficients_sampled(&basis, p, q, 1e-6, &samples);
            assert_eq!(
                sampled.kernel_evaluations, 0,
                "{name}: the samples were used"
            );
            let exact = world.link_coefficients(&basis, p, q);
            // Column 0 (the constant source function, 1/w_q on q): the
            // receiver's projection of t, so |Δk_a0| · w_q ≤ ∫_p |Φ_a| |Δt|
            // ≲ max|Φ_a| · ∫_p |t − t̂|, with max|Φ_a| ≤ M / w_p.
            let (_, wp) = Square::param_box(p);
            let (_, wq) = Square::param_box(q);
            let scale = basis.m() as f64 / wp;
            for a in 0..n {
                let d = (sampled.k[a * n] - exact.k[a * n]).abs() * wq;
                let bound = scale * transfer + 1e-9;
                worst = worst.max(d / bound);
            }
        }
        eprintln!("{name}: constant column error / (max|Φ| · transfer misfit) ≤ {worst:.3}");
        // Measured: at most 0.009 of the bound (m2), 0.006 (m4).
        assert!(worst <= 0.05, "{name}: {worst}");
    }
}

/// The furnace: a closed cube, E = 1 and ρ = 0.5 everywhere, B = 2. The
/// transfer oracle's largest error stays within 1.6 times the kernel
/// oracle's at the same eps and L (measured: M2 2.5e-2 against 1.6e-2, the
/// cube's edges; M3 7.8e-4 against 7.3e-4), below 1e-3 with M3, with
/// fewer links (M3: 696 against 13 440).
#[test]
fn furnace_holds_with_the_transfer_oracle() {
    let world = QuadWorld::new(
        Scene {
            quads: Scene::cube_faces(|_| 1.0, 0.5),
        },
        3,
    );
    let sp = SolveParams {
        tol: 1e-10,
        ..Default::default()
    };
    for name in ["m2", "m3"] {
        let basis = Basis::from_name(name).unwrap();
        let mut worst = [0.0f64; 2];
        let mut links = [0usize; 2];
        for (k, oracle) in [Oracle::Kernel, Oracle::Transfer].into_iter().enumerate() {
            let sol = project_kernel(&world, &basis, &params(1e-4, 4, oracle), &sp);
            assert!(sol.converged);
            links[k] = sol.links.len();
            for s in 0..6 {
                for i in 0..13 {
                    for j in 0..13 {
                        let u = [(i as f64 + 0.37) / 13.0, (j as f64 + 0.61) / 13.0];
                        worst[k] = worst[k].max((sol.solution.eval(s, u) - 2.0).abs() / 2.0);
                    }
                }
            }
        }
        eprintln!(
            "furnace {name} eps 1e-4 L4: kernel {:.2e} ({} links), transfer {:.2e} ({} links)",
            worst[0], links[0], worst[1], links[1]
        );
        assert!(worst[1] <= 1.6 * worst[0], "{name}: {worst:?}");
        assert!(links[1] < links[0], "{name}: {links:?}");
        if name == "m3" {
            assert!(worst[1] < 1e-3, "{name}: {}", worst[1]);
        }
    }
}

/// The analytic receivers: the transfer oracle meets 2e-3 at m3, eps 1e-4,
/// L = 4 on both, with fewer links than the kernel oracle at the same
/// settings, whose error is larger.
#[test]
fn analytic_receivers_with_fewer_links() {
    for config in ["parallel", "perpendicular"] {
        let scene = Scene::builtin(config).unwrap();
        let basis = Basis::from_name("m3").unwrap();
        let run = |oracle| {
            let options = quad::Options {
                eps: 1e-4,
                max_level: 4,
                samples: Some(1),
                oracle,
                ..quad::Options::new(config, basis.clone())
            };
            let s = quad::solve(&scene, &options).unwrap().stats;
            (s.grid_l1_error.unwrap(), s.work.links)
        };
        let (kernel, transfer) = (run(Oracle::Kernel), run(Oracle::Transfer));
        eprintln!(
            "{config} m3 1e-4 L4: kernel L1 {:.3e} ({} links), transfer L1 {:.3e} ({} links)",
            kernel.0, kernel.1, transfer.0, transfer.1
        );
        assert!(transfer.0 <= 2e-3, "{config}: transfer L1 {}", transfer.0);
        assert!(
            transfer.0 < kernel.0,
            "{config}: {transfer:?} vs {kernel:?}"
        );
        assert!(
            transfer.1 < kernel.1,
            "{config}: {transfer:?} vs {kernel:?}"
        );
    }
}

/// eps = 0 links every pair at the finest level with the world's own
/// coefficients whatever the oracle: the same solution bit for bit.
#[test]
fn eps_zero_is_the_same_full_matrix() {
    let world = QuadWorld::new(Scene::builtin("perpendicular").unwrap(), 0);
    let basis = Basis::from_name("m2").unwrap();
    let sp = SolveParams::default();
    let a = project_kernel(&world, &basis, &params(0.0, 2, Oracle::Kernel), &sp);
    let b = project_kernel(&world, &basis, &params(0.0, 2, Oracle::Transfer), &sp);
    assert_eq!(a.links, b.links);
    assert_eq!(a.solution.b, b.solution.b);
    // Under a link budget too: the queue refines in the kernel oracle's
    // order (a capped full matrix of the cube, several passes).
    let world = QuadWorld::new(Scene::builtin("cube").unwrap(), 0);
    let capped = |oracle| RefineParams {
        max_links: Some(3000),
        ..params(0.0, 3, oracle)
    };
    let a = project_kernel(&world, &basis, &capped(Oracle::Kernel), &sp);
    let b = project_kernel(&world, &basis, &capped(Oracle::Transfer), &sp);
    assert!(a.budget_cut, "the budget binds");
    assert_eq!(a.links, b.links);
    assert_eq!(a.solution.b, b.solution.b);
}

/// Partly occluded pairs keep their own rules and per-sample visibility:
/// the occluded scene with the transfer oracle stays within eps-sized
/// differences of the kernel oracle, on 1 and 2 threads alike.
#[test]
fn occluded_scene_and_threads() {
    // tests/quad.rs's occluded scene (receiver, emitter above it, a black
    // blocker over x ≤ 0.5) with a grey wall beside them, so that a second
    // bounce varies.
    let mut scene = common::occluded_scene();
    scene.quads.push(common::quad(
        "wall",
        [[1., 0., 0.], [1., 0., 1.], [1., 1., 1.], [1., 1., 0.]],
        0.0,
        0.5,
    ));
    let world = QuadWorld::new(scene, 5);
    let basis = Basis::from_name("m2").unwrap();
    let sp = SolveParams::default();
    let run = |threads: usize, oracle| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| project_kernel(&world, &basis, &params(1e-4, 3, oracle), &sp))
    };
    let (one, two) = (run(1, Oracle::Transfer), run(2, Oracle::Transfer));
    assert_eq!(one.links, two.links);
    assert_eq!(one.solution.b, two.solution.b);
    let kernel = run(2, Oracle::Kernel);
    let (mut num, mut den) = (0.0, 0.0);
    for s in 0..world.surface_count() {
        for i in 0..9 {
            for j in 0..9 {
                let u = [(i as f64 + 0.5) / 9.0, (j as f64 + 0.5) / 9.0];
                let (a, b) = (one.solution.eval(s, u), kernel.solution.eval(s, u));
                num += (a - b).abs();
                den += b.abs();
            }
        }
    }
    eprintln!(
        "occluded m2 1e-4 L3: transfer vs kernel relative L1 {:.2e} ({} vs {} links)",
        num / den,
        one.links.len(),
        kernel.links.len()
    );
    assert!(num / den < 1e-2, "{}", num / den);
}

/// Flatland's closed room (several bounces, sources that vary): with the
/// point-to-segment closed form, the transfer oracle at eps 1e-6 and L8
/// is more accurate than the kernel oracle with fewer links (measured:
/// relative L1 4.0e-5 with 3 490 links against 1.6e-4 with 8 154; the
/// reference a dense solve at level 10).
#[test]
fn flatland_room_more_accurate_with_fewer_links() {
    let run = |oracle: &str| {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_wavrad"))
            .args([
                "--quiet",
                "bench",
                "refine",
                "--scene",
                "flatland_scenes/room.json",
                "--basis",
                "m2",
                "--eps",
                "1e-6",
                "--max-level",
                "8",
                "--reference-level",
                "10",
                "--repeat",
                "1",
                "--oracle",
                oracle,
            ])
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let text = String::from_utf8_lossy(&o.stdout).to_string();
        let mut lines = text.lines().filter(|l| !l.is_empty());
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let row: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
        let col = |c: &str| row[header.iter().position(|h| *h == c).unwrap()].clone();
        (
            col("relative_l1_error").parse::<f64>().unwrap(),
            col("links").parse::<u64>().unwrap(),
        )
    };
    let (kernel, transfer) = (run("kernel"), run("transfer"));
    eprintln!("flatland room m2 1e-6 L8: kernel {kernel:?}, transfer {transfer:?}");
    assert!(transfer.0 < 0.5 * kernel.0, "{transfer:?} vs {kernel:?}");
    assert!(transfer.1 < kernel.1, "{transfer:?} vs {kernel:?}");
}
