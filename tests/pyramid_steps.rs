//! The pyramid step by step (`wavrad flatland pyramid`,
//! study::pyramid_steps): the last tableau is the non-standard transform
//! (= `flatland matrix`'s wavelet.csv), every step is undone by XformDown
//! on the same rows or columns, and the 1D pyramid of one function is Fig 2's
//! averaging and differencing.

mod common;

use std::path::{Path, PathBuf};

use common::bin;

use ndarray::Array2;
use wavrad::basis::Basis;
use wavrad::flatland::{Scene, Visibility};
use wavrad::study::pyramid_steps::{
    finest_inner_products, function_pyramid, projection_at, pyramid_steps, step_down, PyramidStep,
    StepKind,
};
use wavrad::study::sparsity::pair_matrices;
use wavrad::transform::{xform_down, CoeffKind, Filters};

fn scene(name: &str) -> Scene {
    Scene::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("flatland_scenes/{name}")))
        .unwrap()
}

fn max_diff(a: &Array2<f64>, b: &Array2<f64>) -> f64 {
    assert_eq!(a.dim(), b.dim());
    a.iter()
        .zip(b.iter())
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

/// XformDown written out here, on the rows or columns 0..block of `s`,
/// with the given filters (the kernel's: [`CoeffKind::Dual`]).
fn undo(f: &Filters, s: &PyramidStep) -> Array2<f64> {
    let mut a = s.matrix.clone();
    let b = s.block;
    for i in 0..b {
        let v: Vec<f64> = match s.kind {
            StepKind::Rows => (0..b).map(|k| a[[i, k]]).collect(),
            StepKind::Columns => (0..b).map(|k| a[[k, i]]).collect(),
            StepKind::Kernel => unreachable!(),
        };
        let back = xform_down(f, &v[..b / 2], &v[b / 2..]);
        for (k, x) in back.into_iter().enumerate() {
            match s.kind {
                StepKind::Rows => a[[i, k]] = x,
                _ => a[[k, i]] = x,
            }
        }
    }
    a
}

#[test]
fn last_step_is_the_nonstandard_transform_and_each_step_undoes() {
    let sc = scene("parallel.json");
    let room = scene("room.json");
    let corner = (
        room.index_of("bottom")
            .or_else(|| room.index_of("floor"))
            .unwrap(),
        room.index_of("right").unwrap(),
    );
    for (sc, (r, c), n) in [(&sc, (0, 1), 16), (&room, corner, 8)] {
        for name in ["haar", "m2", "f2"] {
            let basis = Basis::from_name(name).unwrap();
            let pm = pair_matrices(sc, &basis, r, c, n, &Visibility::default());
            let steps = pyramid_steps(&basis, &pm.kernel).unwrap();
            let levels = n.trailing_zeros() as usize;
            assert_eq!(steps.len(), 2 * levels + 1, "{name}");
            assert_eq!(steps[0].kind, StepKind::Kernel);
            assert_eq!(steps[0].matrix, pm.kernel);
            let last = &steps.last().unwrap().matrix;
            let d = max_diff(last, &pm.wavelet);
            assert!(d <= 1e-12, "{name} n={n}: last step differs by {d:e}");
            let f = Filters::new(&basis, CoeffKind::Dual);
            for w in steps.windows(2) {
                let (prev, s) = (&w[0], &w[1]);
                // The step did something (so that undoing it is a test) …
                let moved = max_diff(&s.matrix, &prev.matrix);
                assert!(moved > 1e-6, "{name} step {}: no change", s.index);
                // … and XformDown on the same rows or columns gives the previous one back.
                let back = undo(&f, s);
                let e = max_diff(&back, &prev.matrix);
                assert!(e <= 1e-12, "{name} step {}: undo off by {e:e}", s.index);
                assert!(max_diff(&step_down(&basis, s), &prev.matrix) <= 1e-12);
                // Only the current block moved.
                for ((i, j), &x) in s.matrix.indexed_iter() {
                    if i >= s.block || j >= s.block {
                        assert_eq!(x, prev.matrix[[i, j]]);
                    }
                }
            }
            // The order: rows then columns, level by level, halving the block.
            for (k, s) in steps.iter().enumerate().skip(1) {
                let level = (levels - (k - 1) / 2) as u32;
                assert_eq!(s.level, level);
                assert_eq!(s.block, basis.m() << level);
                let kind = if k % 2 == 1 {
                    StepKind::Rows
                } else {
                    StepKind::Columns
                };
                assert_eq!(s.kind, kind, "{name} step {k}");
            }
        }
    }
}

#[test]
fn f2_steps_undo_only_with_the_kernel_filters() {
    // F2 is not orthonormal: the kernel moves up with S on both indices, so
    // a step is undone with S⁻¹ = Dᵀ; the primal-coefficient filters
    // (D up, Sᵀ down) do not undo it. For Haar (orthonormal) both agree.
    let sc = scene("parallel.json");
    for (name, agree) in [("f2", false), ("haar", true)] {
        let basis = Basis::from_name(name).unwrap();
        let pm = pair_matrices(&sc, &basis, 0, 1, 8, &Visibility::default());
        let steps = pyramid_steps(&basis, &pm.kernel).unwrap();
        let wrong = Filters::new(&basis, CoeffKind::Primal);
        let e = max_diff(&undo(&wrong, &steps[1]), &steps[0].matrix);
        assert_eq!(e <= 1e-12, agree, "{name}: primal filters undo to {e:e}");
    }
}

#[test]
fn pyramid_rejects_a_matrix_of_the_wrong_shape() {
    let basis = Basis::from_name("m2").unwrap();
    assert!(pyramid_steps(&basis, &Array2::zeros((6, 6))).is_err());
    assert!(pyramid_steps(&basis, &Array2::zeros((8, 4))).is_err());
    assert!(pyramid_steps(&basis, &Array2::zeros((0, 0))).is_err());
    assert!(pyramid_steps(&basis, &Array2::zeros((8, 8))).is_ok());
}

fn scratch(name: &str) -> PathBuf {
    common::scratch("pyramid", name)
}

fn read_matrix(path: &Path) -> Array2<f64> {
    let text = std::fs::read_to_string(path).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    let n = rows.len();
    Array2::from_shape_vec((n, rows[0].len()), rows.concat()).unwrap()
}

#[test]
fn cli_writes_every_step_and_its_last_csv_is_wavelet_csv() {
    let dir = scratch("cli");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("flatland_scenes/parallel.json");
    for basis in ["f2", "m2"] {
        let pyr = dir.join(format!("pyr_{basis}"));
        let mat = dir.join(format!("mat_{basis}"));
        let common = [
            "--scene",
            scene.to_str().unwrap(),
            "--n",
            "8",
            "--basis",
            basis,
        ];
        let o = bin()
            .args(["flatland", "pyramid", "--pair", "0,1", "--out"])
            .arg(&pyr)
            .args(common)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let o = bin()
            .args(["flatland", "matrix", "--out"])
            .arg(&mat)
            .args(common)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let mut names = vec!["step_00_kernel.png".to_string()];
        for level in (1..=3).rev() {
            let k = 2 * (3 - level) + 1;
            names.push(format!("step_{k:02}_rows_level_{level}.png"));
            names.push(format!("step_{:02}_columns_level_{level}.png", k + 1));
        }
        for k in 0..=6 {
            names.push(format!("step_{k:02}.csv"));
        }
        names.extend(["pyramid_strip.png".into(), "steps.csv".into()]);
        for f in &names {
            assert!(pyr.join(f).is_file(), "{basis}: {f} missing");
        }
        // Beside them only wavrad's manifest of the directory (wavrad::outdir).
        assert!(pyr.join(".wavrad-manifest").is_file());
        let count = std::fs::read_dir(&pyr)
            .unwrap()
            .filter(|e| e.as_ref().unwrap().file_name() != ".wavrad-manifest")
            .count();
        assert_eq!(
            count,
            names.len(),
            "{basis}: unexpected files (scratch left?)"
        );
        assert_eq!(
            read_matrix(&pyr.join("step_00.csv")),
            read_matrix(&mat.join("kernel.csv"))
        );
        let d = max_diff(
            &read_matrix(&pyr.join("step_06.csv")),
            &read_matrix(&mat.join("wavelet.csv")),
        );
        assert!(d <= 1e-12, "{basis}: step_06.csv vs wavelet.csv: {d:e}");
        let steps = std::fs::read_to_string(pyr.join("steps.csv")).unwrap();
        assert_eq!(steps.lines().count(), 8);
        assert!(steps.starts_with("step,name,kind,level,block,max_abs\n"));
    }
    // Same input, same bytes.
    let again = dir.join("again");
    let o = bin()
        .args(["flatland", "pyramid", "--n", "8", "--basis", "m2", "--out"])
        .arg(&again)
        .arg("--scene")
        .arg(&scene)
        .output()
        .unwrap();
    assert!(o.status.success());
    for f in [
        "step_03.csv",
        "pyramid_strip.png",
        "step_03_rows_level_2.png",
    ] {
        assert_eq!(
            std::fs::read(again.join(f)).unwrap(),
            std::fs::read(dir.join("pyr_m2").join(f)).unwrap(),
            "{f}"
        );
    }
}

#[test]
fn cli_rejects_bad_input_with_exit_code_2() {
    let dir = scratch("bad");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("flatland_scenes/parallel.json");
    for (args, needle) in [
        (vec!["--n", "512", "--basis", "haar"], "--n 512"),
        (vec!["--n", "12", "--basis", "haar"], "power of two"),
        (vec!["--n", "8", "--basis", "q7"], "unknown basis"),
        (
            vec!["--n", "8", "--basis", "haar", "--pair", "0,5"],
            "--pair",
        ),
        (
            vec!["--n", "8", "--basis", "haar", "--pair", "1,1"],
            "--pair",
        ),
    ] {
        let out = dir.join("out");
        let o = bin()
            .args(["flatland", "pyramid", "--scene"])
            .arg(&scene)
            .arg("--out")
            .arg(&out)
            .args(&args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?}: output written");
    }
}

#[test]
fn haar_1d_pyramid_is_pairwise_averaging_and_differencing() {
    let haar = Basis::from_name("haar").unwrap();
    let f = |s: f64| (3.0 * s).sin() + s * s;
    let finest = finest_inner_products(&haar, 4, f);
    // Box inner products: ⟨f, φ_{4,j}⟩ = 4 ∫_{j/16}^{(j+1)/16} f.
    for (j, &c) in finest.iter().enumerate() {
        let (a, b) = (j as f64 / 16.0, (j + 1) as f64 / 16.0);
        let exact =
            4.0 * ((-(3.0 * b).cos() + (3.0 * a).cos()) / 3.0 + (b.powi(3) - a.powi(3)) / 3.0);
        assert!((c - exact).abs() < 1e-14, "box {j}: {c} vs {exact}");
    }
    let p = function_pyramid(&haar, &finest);
    assert_eq!(p.phi.len(), 5);
    assert_eq!(p.psi.len(), 4);
    let r = std::f64::consts::FRAC_1_SQRT_2;
    for i in 0..4 {
        for j in 0..1 << i {
            let (a, b) = (p.phi[i + 1][2 * j], p.phi[i + 1][2 * j + 1]);
            assert!((p.phi[i][j] - r * (a + b)).abs() < 1e-15);
            assert!((p.psi[i][j] - r * (a - b)).abs() < 1e-15);
        }
    }
    // P_i f is the box average of f.
    let avg = p.phi[2][1] * 2.0; // height 2 of a level-2 box
    assert!((projection_at(&haar, 2, &p.phi[2], 0.3) - avg).abs() < 1e-15);
}

#[test]
fn f2_details_of_a_linear_function_vanish_and_haar_ones_do_not() {
    let lin = |s: f64| 1.0 + 3.0 * s;
    for (name, vanish) in [("f2", true), ("m2", true), ("haar", false)] {
        let basis = Basis::from_name(name).unwrap();
        let p = function_pyramid(&basis, &finest_inner_products(&basis, 4, lin));
        let dmax = p.psi.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
        assert_eq!(dmax < 1e-13, vanish, "{name}: max |⟨f,ψ⟩| = {dmax:e}");
        // Every level's projection reproduces the mean of f (= 2.5).
        for level in 0..=4u32 {
            let c = &p.phi[level as usize];
            let mean: f64 = (0..4096)
                .map(|i| projection_at(&basis, level, c, (i as f64 + 0.5) / 4096.0))
                .sum::<f64>()
                / 4096.0;
            assert!(
                (mean - 2.5).abs() < 1e-12,
                "{name} level {level}: mean {mean}"
            );
        }
    }
}
