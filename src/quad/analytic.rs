//! Exact receiver radiosity of `parallel` and `perpendicular`, relative L1
//! errors, and the best-approximation floors.
//!
//! In both configurations the emitter is black (ρ = 0) and the receiver
//! cannot see itself, so the receiver's radiosity is one bounce:
//! `B(x) = ρ_r · E · F(dx → emitter)`, with F Lambert's exact
//! point-to-polygon form factor.
//!
//! **Relative L1 error** `∫|B̂ − B| dA / ∫|B| dA` over the receiver, by a
//! composite rule: in each finest element of level L, `sub × sub` sub-cells
//! with a 4×4 Gauss rule in each (default sub = 4). Not the element's own
//! Gauss nodes (M4 is superconvergent there) and not cell centres. The
//! receivers here are parallelograms (constant Jacobian), so dA ∝ du.
//!
//! **Floor.** The L2 projection of B onto the finest space of level L is
//! computed element by element, `c_a = ∫_e B φ_a du` (the node functions
//! are orthonormal in parameter measure), with a composite 6×6-Gauss rule
//! on sub-cells (8×8 per element for M_M and Haar), and its error is measured
//! with the same composite rule. For box bases the sub-cells of both rules
//! are aligned to the boxes ([`Basis::projection_subcells`],
//! [`subcells_for`]), so that no sub-cell straddles a box edge.
//!
//! **Grid errors** ([`grid_errors`]): relative L1 and L2 over the centres
//! of a fixed 251 × 251 grid of receiver cells. Their cost does not grow
//! with L (63 001 points), so `wavrad solve` reports them by default; the
//! composite rule and the floor grow 4× a level and are computed on
//! request (`--error composite`). 251 is prime: no grid point sits at the
//! midpoint of a dyadic element, where odd residuals vanish.

use super::kernel::point_polygon_ff;
use super::quadrature::node_functions;
use super::scene::Scene;
use crate::basis::Basis;
use crate::hierarchy::{Domain, Square};
use crate::quadrature::GaussLegendre;

/// Cells per axis of [`grid_errors`].
pub const GRID_CELLS: usize = 251;

/// Relative L1 and L2 errors over the centres of the `GRID_CELLS²` grid.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct GridErrors {
    pub l1: f64,
    pub l2: f64,
}

/// `Σ|B̂ − B| / Σ|B|` and `(Σ(B̂ − B)² / ΣB²)^½` over the centres of an
/// `n × n` grid of the unit parameter square. Rows are summed in parallel
/// and added in row order, so the result does not depend on the threads.
pub fn grid_errors_n(
    eval: impl Fn([f64; 2]) -> f64 + Sync,
    exact: impl Fn([f64; 2]) -> f64 + Sync,
    n: usize,
) -> GridErrors {
    use rayon::prelude::*;
    let h = 1.0 / n as f64;
    let rows: Vec<[f64; 4]> = (0..n)
        .into_par_iter()
        .map(|i| {
            let mut s = [0.0; 4];
            for j in 0..n {
                let u = [(i as f64 + 0.5) * h, (j as f64 + 0.5) * h];
                let b = exact(u);
                let d = eval(u) - b;
                s[0] += d.abs();
                s[1] += b.abs();
                s[2] += d * d;
                s[3] += b * b;
            }
            s
        })
        .collect();
    let mut t = [0.0; 4];
    for r in &rows {
        t.iter_mut().zip(r).for_each(|(a, b)| *a += b);
    }
    GridErrors {
        l1: t[0] / t[1],
        l2: (t[2] / t[3]).sqrt(),
    }
}

/// [`grid_errors_n`] on the [`GRID_CELLS`]² grid.
pub fn grid_errors(
    eval: impl Fn([f64; 2]) -> f64 + Sync,
    exact: impl Fn([f64; 2]) -> f64 + Sync,
) -> GridErrors {
    grid_errors_n(eval, exact, GRID_CELLS)
}

/// `B(u) = ρ_r E_e F(x(u) → emitter)` on surface `receiver`.
pub fn one_bounce(
    scene: &Scene,
    receiver: usize,
    emitter: usize,
) -> impl Fn([f64; 2]) -> f64 + Sync + '_ {
    let r = &scene.quads[receiver];
    let e = &scene.quads[emitter];
    let c = r.reflectance.max() * e.emission.max();
    move |u| {
        c * point_polygon_ff(
            r.geom.point(u),
            r.geom.normal,
            &e.geom.corners,
            e.geom.normal,
        )
    }
}

/// The exact receiver radiosity of a built-in analytic configuration
/// (`parallel`, `perpendicular`: receiver 0, emitter 1), or None.
pub fn exact_receiver<'a>(
    scene_name: &str,
    scene: &'a Scene,
) -> Option<impl Fn([f64; 2]) -> f64 + Sync + 'a> {
    matches!(scene_name, "parallel" | "perpendicular").then(|| one_bounce(scene, 0, 1))
}

/// Composite sub-cells per element axis for a basis: 4, rounded up to a
/// multiple of the boxes per axis of a box basis (M for F_M), so that no
/// sub-cell straddles a box edge.
pub fn subcells_for(basis: &Basis) -> usize {
    let boxes = basis.boxes_per_axis().unwrap_or(1);
    4usize.div_ceil(boxes) * boxes
}

/// Σ over the composite rule of `f(u)·w` for level L, `sub` sub-cells.
fn composite(level: u8, sub: usize, mut f: impl FnMut([f64; 2], f64)) {
    let g = GaussLegendre::new(4);
    let cells = (1usize << level) * sub;
    let h = 1.0 / cells as f64;
    for i in 0..cells {
        for j in 0..cells {
            for (a, wa) in g.mapped(i as f64 * h, (i + 1) as f64 * h) {
                for (b, wb) in g.mapped(j as f64 * h, (j + 1) as f64 * h) {
                    f([a, b], wa * wb);
                }
            }
        }
    }
}

/// `∫|B̂ − B| / ∫|B|` over the unit parameter square, composite rule with
/// 4 sub-cells per finest element of level L.
pub fn relative_l1_error(
    eval: impl Fn([f64; 2]) -> f64,
    exact: impl Fn([f64; 2]) -> f64,
    level: u8,
) -> f64 {
    relative_l1_error_sub(eval, exact, level, 4)
}

/// [`relative_l1_error`] with `sub` sub-cells per element axis.
pub fn relative_l1_error_sub(
    eval: impl Fn([f64; 2]) -> f64,
    exact: impl Fn([f64; 2]) -> f64,
    level: u8,
    sub: usize,
) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    composite(level, sub, |u, w| {
        let b = exact(u);
        num += w * (eval(u) - b).abs();
        den += w * b.abs();
    });
    num / den
}

/// The relative L1 error of the L2 projection of `exact` onto the finest
/// space of `basis` at level L.
pub fn floor_l1_error(basis: &Basis, exact: impl Fn([f64; 2]) -> f64, level: u8) -> f64 {
    let m = basis.m();
    let n = m * m;
    let per = 1usize << level;
    let sub = basis.projection_subcells();
    let g = GaussLegendre::new(6);
    let mut coeffs = vec![0.0; per * per * n];
    let mut phi = vec![0.0; n];
    let w = 1.0 / per as f64;
    for i in 0..per {
        for j in 0..per {
            let key = Square::containing(0, level, [(i as f64 + 0.5) * w, (j as f64 + 0.5) * w]);
            let c = &mut coeffs[(i * per + j) * n..(i * per + j + 1) * n];
            let h = w / sub as f64;
            for a in 0..sub {
                for b in 0..sub {
                    let (x0, y0) = (i as f64 * w + a as f64 * h, j as f64 * w + b as f64 * h);
                    for (x, wx) in g.mapped(x0, x0 + h) {
                        for (y, wy) in g.mapped(y0, y0 + h) {
                            let f = exact([x, y]) * wx * wy;
                            node_functions(basis, key, [x, y], &mut phi);
                            c.iter_mut().zip(&phi).for_each(|(ci, p)| *ci += f * p);
                        }
                    }
                }
            }
        }
    }
    let projected = |u: [f64; 2]| {
        let i = ((u[0] * per as f64) as usize).min(per - 1);
        let j = ((u[1] * per as f64) as usize).min(per - 1);
        let key = Square::containing(0, level, u);
        let mut phi = vec![0.0; n];
        node_functions(basis, key, u, &mut phi);
        coeffs[(i * per + j) * n..(i * per + j + 1) * n]
            .iter()
            .zip(&phi)
            .map(|(c, p)| c * p)
            .sum::<f64>()
    };
    relative_l1_error_sub(projected, exact, level, subcells_for(basis))
}
