//! The leaf mesh as a PLY file with per-vertex colours, for MeshLab or Blender.
//!
//! Every leaf of every surface's quadtree becomes `c × c` quads: its
//! parameter box `[u0, u0+w] × [v0, v0+w]` is cut into a `(c+1) × (c+1)`
//! grid, each grid point is mapped to 3D through the quad's bilinear map,
//! and its colour is the radiosity of *that leaf* there, evaluated from the
//! basis functions (grid points on the leaf's border are moved 1e-9·w
//! inside, so a point on a shared edge takes the value of its own leaf).
//! Leaves do not share vertices: the jumps between leaves stay visible, as
//! in the renderer. Colours are tone-mapped exactly as the image (see
//! [`super::tone`]). Faces keep the quads' orientation (counter-clockwise
//! seen from the front).
//!
//! Format: `binary_little_endian 1.0`; `vertex` with `float x, y, z` and
//! `uchar red, green, blue` (15 bytes); `face` with
//! `list uchar uint vertex_indices`, always 4 indices (17 bytes).

use super::tone::tone_map;
use super::trace::radiance;
use crate::hierarchy::{Domain, Solution, Square};
use crate::quad::geom::QuadGeom;

/// Grid cells per axis and leaf that show a basis's variation: M (one cell
/// for Haar, whose leaves are constant).
pub fn default_cells(m: usize) -> usize {
    m.max(1)
}

/// Vertex and face counts of the mesh [`ply_bytes`] writes.
pub fn mesh_size(channels: &[Solution<Square>], cells: usize) -> (usize, usize) {
    let cells = cells.max(1);
    let leaves = channels.first().map_or(0, |s| s.tree.leaves().len());
    (leaves * (cells + 1).pow(2), leaves * cells * cells)
}

/// The PLY bytes of the leaf mesh (module docs); `comment` goes in the header.
pub fn ply_bytes(
    geoms: &[QuadGeom],
    channels: &[Solution<Square>],
    exposure: f64,
    cells: usize,
    comment: &str,
) -> Vec<u8> {
    let cells = cells.max(1);
    let Some(first) = channels.first() else {
        return header(0, 0, comment).into_bytes();
    };
    let leaves = first.tree.leaves();
    let (nv, nf) = mesh_size(channels, cells);
    let mut out = header(nv, nf, comment).into_bytes();
    out.reserve(nv * 15 + nf * 17);
    let k = cells + 1;
    let inside = |f: f64| f.clamp(1e-9, 1.0 - 1e-9);
    for &leaf in &leaves {
        let key = first.tree.nodes[leaf as usize].key;
        let s = key.surface();
        let (lo, w) = Square::param_box(key);
        let g = &geoms[s];
        for j in 0..k {
            for i in 0..k {
                let (fu, fv) = (i as f64 / cells as f64, j as f64 / cells as f64);
                let x = g.point([lo[0] + w * fu, lo[1] + w * fv]);
                let uv = [lo[0] + w * inside(fu), lo[1] + w * inside(fv)];
                let c = tone_map(radiance(channels, s, uv), exposure);
                for v in x {
                    out.extend_from_slice(&(v as f32).to_le_bytes());
                }
                out.extend_from_slice(&c);
            }
        }
    }
    for l in 0..leaves.len() {
        let base = (l * k * k) as u32;
        let v = |a: usize, b: usize| base + (b * k + a) as u32;
        for j in 0..cells {
            for i in 0..cells {
                out.push(4);
                for idx in [v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1)] {
                    out.extend_from_slice(&idx.to_le_bytes());
                }
            }
        }
    }
    out
}

fn header(nv: usize, nf: usize, comment: &str) -> String {
    let comment: String = comment
        .chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect();
    format!(
        "ply\nformat binary_little_endian 1.0\ncomment {comment}\n\
         element vertex {nv}\nproperty float x\nproperty float y\nproperty float z\n\
         property uchar red\nproperty uchar green\nproperty uchar blue\n\
         element face {nf}\nproperty list uchar uint vertex_indices\nend_header\n"
    )
}
