//! The remainder integral of the touching M_M rule (`singular.rs`):
//! `∫_Q G(x, y) J (φ_b − φ*_b) dv` on a quadtree of Q refined toward the
//! outer point x, with a Gauss rule per leaf cell.
//!
//! The cells' geometry (image polygon, diameter) and their leaves' samples
//! (point, weight times Jacobian, node functions) do not depend on x, and
//! the outer points of one sub-pair visit mostly the same cells: [`Cells`]
//! keeps them for the sub-pair, so that each is computed once. The values,
//! and the order in which they are combined, are those of computing them
//! per outer point.

use super::super::geom::{
    point_polygon_normal, polygon_diameter, polygon_normal_or_zero, QuadGeom, V3,
};
use super::super::kernel::g_kernel;
use super::ctx::{axis_functions, tensor_functions, Ctx, SubBox};
use super::rules::gauss_rule;
use super::singular::SingularRule;
use crate::basis::MAX_M;
use crate::hierarchy::{Domain, Square};

/// No children or no samples yet.
const NONE: usize = usize::MAX;

/// One quadtree cell of the source sub-box.
struct Cell {
    cell: SubBox,
    poly: [V3; 4],
    /// The polygon's normal (for [`point_polygon_normal`], computed once).
    normal: V3,
    diam: f64,
    /// Index of the first of the four children in [`Cells::cells`].
    children: usize,
    /// Offset of the leaf samples in [`Cells::samples`].
    samples: usize,
}

/// The quadtree of one touching sub-pair's source box, grown as the outer
/// points ask.
pub(super) struct Cells {
    cells: Vec<Cell>,
    /// Per leaf Gauss point: `y` (3), `w_i w_j h² J(v)`, then the n node
    /// functions.
    samples: Vec<f64>,
}

impl Cells {
    /// The tree with only its root, the source sub-box `q`.
    pub(super) fn new(sq: &QuadGeom, q: SubBox) -> Cells {
        let mut cells = Cells {
            cells: Vec::new(),
            samples: Vec::new(),
        };
        cells.push(sq, q);
        cells
    }

    /// Starts over from the root once the tree holds more than about
    /// 64 KiB, which bounds the memory a thread's touching pair holds.
    pub(super) fn bound(&mut self, sq: &QuadGeom) {
        let bytes = self.cells.len() * std::mem::size_of::<Cell>() + 8 * self.samples.len();
        if bytes > 1 << 16 {
            let root = self.cells[0].cell;
            self.cells.clear();
            self.samples.clear();
            self.push(sq, root);
        }
    }

    fn push(&mut self, sq: &QuadGeom, cell: SubBox) {
        let poly = sq.box_polygon(cell.lo, cell.w);
        self.cells.push(Cell {
            cell,
            poly,
            normal: polygon_normal_or_zero(&poly),
            diam: polygon_diameter(&poly),
            children: NONE,
            samples: NONE,
        });
    }
}

impl Ctx<'_> {
    /// `h_b += ∫_cell G(x, y) J (φ_b − φ*_b) dv` on a quadtree toward x,
    /// from the cell `ci` of `cells` (0: the root).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn remainder(
        &mut self,
        rule: &SingularRule,
        cells: &mut Cells,
        x: V3,
        ci: usize,
        phs: &[f64],
        [dx, qdiam]: [f64; 2],
        depth: usize,
        h: &mut [f64],
    ) {
        // The distance last: the cheap tests settle most leaves.
        let c = &cells.cells[ci];
        let diam = c.diam;
        if depth < rule.depth
            && diam > 2.0 * dx
            && diam > rule.cell_min * qdiam
            && point_polygon_normal(x, &c.poly, c.normal) < 0.5 * diam
        {
            if cells.cells[ci].children == NONE {
                cells.cells[ci].children = cells.cells.len();
                for c in cells.cells[ci].cell.children() {
                    cells.push(self.sq, c);
                }
            }
            let first = cells.cells[ci].children;
            for c in first..first + 4 {
                self.remainder(rule, cells, x, c, phs, [dx, qdiam], depth + 1, h);
            }
            return;
        }
        let np = self.basis.polynomial_degree() + 2;
        let n = self.n;
        let stride = 4 + n;
        if cells.cells[ci].samples == NONE {
            cells.cells[ci].samples = cells.samples.len();
            let cell = cells.cells[ci].cell;
            self.leaf_samples(cell, np, &mut cells.samples);
        }
        let off = cells.cells[ci].samples;
        let (nr, ns) = (self.rq.normal, self.sq.normal);
        for s in cells.samples[off..off + np * np * stride].chunks_exact(stride) {
            let gk = g_kernel(x, nr, [s[0], s[1], s[2]], ns);
            if gk == 0.0 {
                continue;
            }
            let wgt = s[3] * gk;
            for ((hb, f), fs) in h.iter_mut().zip(&s[4..]).zip(phs) {
                *hb += wgt * (f - fs);
            }
        }
        self.evals += (np * np) as u64;
    }

    /// Appends the samples of a leaf cell (`np` Gauss points per axis) to
    /// `out`, laid out as [`Cells::samples`].
    fn leaf_samples(&self, cell: SubBox, np: usize, out: &mut Vec<f64>) {
        let g = gauss_rule(np);
        let (m, n) = (self.basis.m(), self.n);
        // φ along each axis at the cell's Gauss nodes (np ≤ 16 points).
        let mut fu = [0.0; 16 * MAX_M];
        let mut fv = [0.0; 16 * MAX_M];
        let nodes = |lo: f64| g.nodes.iter().map(move |&a| lo + cell.w * a);
        axis_functions(
            self.basis,
            self.skey,
            0,
            nodes(cell.lo[0]),
            &mut fu[..np * m],
        );
        axis_functions(
            self.basis,
            self.skey,
            1,
            nodes(cell.lo[1]),
            &mut fv[..np * m],
        );
        let ws = Square::param_box(self.skey).1;
        let mut phi = [0.0; MAX_M * MAX_M];
        let phi = &mut phi[..n];
        for (i, &a) in g.nodes.iter().enumerate() {
            for (j, &b) in g.nodes.iter().enumerate() {
                let v = cell.at(a, b);
                let y = self.sq.point(v);
                let base = g.weights[i] * g.weights[j] * cell.w * cell.w * self.sq.jacobian(v);
                tensor_functions(&fu[i * m..(i + 1) * m], &fv[j * m..(j + 1) * m], ws, phi);
                out.extend_from_slice(&y);
                out.push(base);
                out.extend_from_slice(phi);
            }
        }
    }
}
