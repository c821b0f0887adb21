//! One pair's matrices: K from the dense Galerkin assembly, the top-down
//! links from a solve of the whole scene, and the finest-level K̂ of links.

use ndarray::Array2;

use crate::basis::Basis;
use crate::flatland::{dense_galerkin, phi_means, solve_scene, Options, Scene, Visibility};
use crate::hierarchy::refine::Link;
use crate::hierarchy::Split;
use crate::transform::{pyramid_down, CoeffKind};

/// The corner pair of `flatland_scenes/room.json`: the floor (the room's
/// bottom wall) receives from the right wall; they meet at s = 1, t = 0.
pub const CORNER_PAIR: (&str, &str) = ("floor", "right");

/// The index of the segment named `name` ([`Scene::index_of`]).
pub fn segment_index(scene: &Scene, name: &str) -> Option<usize> {
    scene.index_of(name)
}

/// The visibility estimator of a default solve (16 rays, seed 0), shared by
/// K and the links so that both see the same fractions.
pub fn default_visibility() -> Visibility {
    let c = Options::new(Basis::from_name("haar").expect("haar exists"));
    Visibility::new(c.rays, c.seed)
}

/// `K = ρ_recv · dense_galerkin(recv, src)` at n elements per segment.
pub fn pair_kernel(
    scene: &Scene,
    basis: &Basis,
    recv: usize,
    src: usize,
    n: usize,
    vis: &Visibility,
) -> Array2<f64> {
    let rho = scene.segments[recv].reflectance.max();
    let mut k = dense_galerkin(scene, basis, recv, src, n, vis).matrix;
    k.mapv_inplace(|x| x * rho);
    k
}

/// The top-down links of one pair, from a solve of the whole scene.
#[derive(Debug, Clone)]
pub struct PairLinks {
    pub links: Vec<Link>,
    /// Links and leaves of the whole scene.
    pub scene_links: u64,
    pub leaves: u64,
}

/// Solves `scene` top-down (`--split both`, default oracle, rays and seed)
/// at `eps` and finest level `level`, and returns the links of (recv, src).
pub fn pair_links(
    scene: &Scene,
    basis: &Basis,
    eps: f64,
    level: u8,
    recv: usize,
    src: usize,
) -> anyhow::Result<PairLinks> {
    let mut c = Options::new(basis.clone());
    c.eps = eps;
    c.max_level = level;
    c.split = Split::Both;
    let r = solve_scene(scene, &c, u128::MAX)?;
    let links = r
        .links
        .into_iter()
        .filter(|l| l.recv.surface() == recv && l.src.surface() == src)
        .collect();
    Ok(PairLinks {
        links,
        scene_links: r.counters.links,
        leaves: r.counters.leaves,
    })
}

/// The finest-level coefficients of the unit smooth function `a` of a node
/// `levels` above the finest level, pushed down with the dual synthesis.
fn push_vectors(basis: &Basis, levels: u32) -> Vec<Vec<f64>> {
    let m = basis.m();
    let len = (1usize << levels) * m;
    (0..m)
        .map(|a| {
            let mut t = vec![0.0; len];
            t[a] = 1.0;
            pyramid_down(basis, CoeffKind::Dual, &t)
        })
        .collect()
}

/// The top-down K̂ of `links` at n elements per segment: each link's block
/// pushed down to the finest level on both indices.
///
/// Panics if a link lies below level log₂ n.
pub fn links_to_finest(basis: &Basis, links: &[Link], n: usize) -> Array2<f64> {
    let m = basis.m();
    let fine = n.trailing_zeros();
    let side = n * m;
    let mut out = Array2::<f64>::zeros((side, side));
    let mut cache: Vec<Option<Vec<Vec<f64>>>> = vec![None; fine as usize + 1];
    for l in links {
        for key in [l.recv, l.src] {
            assert!(
                key.level as u32 <= fine,
                "link at level {} below the finest level {fine}",
                key.level
            );
            let up = (fine - key.level as u32) as usize;
            if cache[up].is_none() {
                cache[up] = Some(push_vectors(basis, up as u32));
            }
        }
        let ps = cache[(fine - l.recv.level as u32) as usize]
            .as_ref()
            .expect("filled");
        let pt = cache[(fine - l.src.level as u32) as usize]
            .as_ref()
            .expect("filled");
        let (ls, lt) = (ps[0].len(), pt[0].len());
        let (r0, c0) = (l.recv.index as usize * ls, l.src.index as usize * lt);
        // row_a[y] = Σ_b k_ab P_t[b][y], then K̂[x, y] += Σ_a P_s[a][x] row_a[y].
        let mut row = vec![0.0; lt];
        for (a, psa) in ps.iter().enumerate() {
            row.fill(0.0);
            for (kab, ptb) in l.k[a * m..(a + 1) * m].iter().zip(pt) {
                if *kab != 0.0 {
                    row.iter_mut().zip(ptb).for_each(|(r, p)| *r += kab * p);
                }
            }
            for (x, &pa) in psa.iter().enumerate() {
                if pa == 0.0 {
                    continue;
                }
                let mut dst = out.row_mut(r0 + x);
                let dst = dst.as_slice_mut().expect("rows are contiguous");
                dst[c0..c0 + lt]
                    .iter_mut()
                    .zip(&row)
                    .for_each(|(d, r)| *d += pa * r);
            }
        }
    }
    out
}

/// The mean of k over a link's square: `⟨1_p, k 1_q⟩ / (w_s w_t)`, with
/// `1_p = √w_s Σ_a (∫φ_a) φ_{p,a}` (the smooth functions of one node are
/// orthonormal in every basis).
pub fn link_mean(basis: &Basis, link: &Link) -> f64 {
    let m = basis.m();
    let mu = phi_means(basis);
    let ws = 1.0 / (1u64 << link.recv.level) as f64;
    let wt = 1.0 / (1u64 << link.src.level) as f64;
    let mut sum = 0.0;
    for a in 0..m {
        for b in 0..m {
            sum += mu[a] * mu[b] * link.k[a * m + b];
        }
    }
    sum / (ws * wt).sqrt()
}
