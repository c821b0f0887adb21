//! Ray casting of pixels and the radiosity at a hit point.
//!
//! Each pixel averages `spp` primary rays through jittered sub-pixel points.
//! When `spp` is a perfect square g² the points are stratified on a g×g grid
//! (one jittered point per cell); otherwise they are uniform in the pixel.
//! The jitter of sample k of pixel p (row-major index `j·W + i`) comes from
//! SplitMix64 seeded by (run seed, p, k) alone, so the image is the same for
//! any thread count and any order of work.
//!
//! At the nearest hit the parameter point (u, v) of the quad is recovered by
//! inverting its bilinear map, and the radiance is the radiosity there,
//! `L = B(u, v)` (Lambertian: the radiance of a diffuse surface is B/π, and
//! the constant is left to the exposure), evaluated from the basis functions
//! of the leaf that contains (u, v) through [`Solution::eval`], with no
//! smoothing across leaves (the paper renders "directly from the basis
//! functions"). One solution per colour channel; a grey solve (one channel)
//! gives r = g = b. Quads are one-sided: a ray that meets a back side stops
//! there and sees black, as does a ray that meets nothing.

use rayon::prelude::*;

use super::camera::Frame;
use crate::hierarchy::{Solution, Square};
use crate::quad::bvh::RayBvh;
use crate::quad::geom::{add, scale, QuadGeom, V3};
use crate::quad::Scene;

/// The quads of a scene, their BVH and which of them emit.
#[derive(Debug, Clone)]
pub struct Tracer {
    geoms: Vec<QuadGeom>,
    bvh: RayBvh,
    emitting: Vec<bool>,
}

/// Where a ray meets the scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceHit {
    pub surface: usize,
    /// Ray parameter of the hit (in units of the direction's length).
    pub t: f64,
    /// Parameter point of the hit, clamped to [0, 1]².
    pub uv: [f64; 2],
    /// True when the ray meets the front side (the side the normal points to).
    pub front: bool,
}

impl Tracer {
    pub fn new(scene: &Scene) -> Tracer {
        let geoms: Vec<QuadGeom> = scene.quads.iter().map(|q| q.geom).collect();
        let bvh = RayBvh::new(&geoms);
        let emitting = scene.quads.iter().map(|q| q.emission.max() > 0.0).collect();
        Tracer {
            geoms,
            bvh,
            emitting,
        }
    }

    pub fn geoms(&self) -> &[QuadGeom] {
        &self.geoms
    }

    pub fn bvh(&self) -> &RayBvh {
        &self.bvh
    }

    /// The nearest hit of the ray `origin + t·dir`, t > 0.
    pub fn hit(&self, origin: V3, dir: V3) -> Option<SurfaceHit> {
        let h = self.bvh.closest_hit(origin, dir, 0.0)?;
        let g = &self.geoms[h.quad];
        let p = add(origin, scale(dir, h.t));
        let uv = g.inverse(p);
        Some(SurfaceHit {
            surface: h.quad,
            t: h.t,
            uv: [uv[0].clamp(0.0, 1.0), uv[1].clamp(0.0, 1.0)],
            front: h.front,
        })
    }
}

/// The radiosity (r, g, b) at parameter point `uv` of `surface`: each
/// channel's [`Solution::eval`]; one channel is repeated as grey.
pub fn radiance(channels: &[Solution<Square>], surface: usize, uv: [f64; 2]) -> [f64; 3] {
    match channels {
        [] => [0.0; 3],
        [grey] => {
            let b = grey.eval(surface, uv);
            [b, b, b]
        }
        [r, g] => [r.eval(surface, uv), g.eval(surface, uv), 0.0],
        [r, g, b, ..] => [
            r.eval(surface, uv),
            g.eval(surface, uv),
            b.eval(surface, uv),
        ],
    }
}

/// Image size, samples per pixel and the seed of the sub-pixel jitter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RenderParams {
    pub width: usize,
    pub height: usize,
    pub spp: usize,
    pub seed: u64,
}

/// A rendered image in linear radiance, row-major, row 0 at the top.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearImage {
    pub width: usize,
    pub height: usize,
    pub rgb: Vec<[f64; 3]>,
    /// True where every sample met the front of a non-emitting surface
    /// (the pixels the automatic exposure looks at).
    pub reflector: Vec<bool>,
}

/// SplitMix64 finaliser.
#[inline]
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

#[inline]
fn unit(x: u64) -> f64 {
    (x >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Offset in [0, 1)² of sample `k` of `spp` inside pixel `pixel` (its
/// row-major index), for the run seed `seed` (module docs).
#[inline]
pub fn sample_offset(seed: u64, pixel: u64, spp: usize, k: usize) -> [f64; 2] {
    let base = mix(mix(seed) ^ mix(pixel).rotate_left(23));
    let a = unit(mix(base.wrapping_add(2 * k as u64)));
    let b = unit(mix(base.wrapping_add(2 * k as u64 + 1)));
    let g = (spp as f64).sqrt().round() as usize;
    if g > 1 && g * g == spp {
        let (ci, cj) = (k % g, k / g);
        [(ci as f64 + a) / g as f64, (cj as f64 + b) / g as f64]
    } else {
        [a, b]
    }
}

/// Renders the scene seen by `camera`: every pixel is the mean radiance of
/// its `spp` primary rays. Rows run in parallel (rayon); the result does not
/// depend on the thread count.
pub fn render(
    tracer: &Tracer,
    camera: &Frame,
    channels: &[Solution<Square>],
    params: &RenderParams,
) -> LinearImage {
    render_observed(tracer, camera, channels, params, &|| {})
}

/// [`render`], calling `row_done` (from worker threads) after each row,
/// for progress bars.
pub fn render_observed(
    tracer: &Tracer,
    camera: &Frame,
    channels: &[Solution<Square>],
    params: &RenderParams,
    row_done: &(dyn Fn() + Sync),
) -> LinearImage {
    let (w, h) = (params.width, params.height);
    let mut rgb = vec![[0.0; 3]; w * h];
    let mut reflector = vec![false; w * h];
    let spp = params.spp.max(1);
    let inv = 1.0 / spp as f64;
    rgb.par_chunks_mut(w.max(1))
        .zip(reflector.par_chunks_mut(w.max(1)))
        .enumerate()
        .for_each(|(j, (row, mask))| {
            for i in 0..w {
                let pixel = (j * w + i) as u64;
                let mut sum = [0.0; 3];
                let mut all_reflector = true;
                for k in 0..spp {
                    let o = sample_offset(params.seed, pixel, spp, k);
                    let d = camera.direction(w, h, i as f64 + o[0], j as f64 + o[1]);
                    match tracer.hit(camera.eye, d) {
                        Some(hit) if hit.front => {
                            let l = radiance(channels, hit.surface, hit.uv);
                            for c in 0..3 {
                                sum[c] += l[c];
                            }
                            all_reflector &= !tracer.emitting[hit.surface];
                        }
                        _ => all_reflector = false,
                    }
                }
                row[i] = [sum[0] * inv, sum[1] * inv, sum[2] * inv];
                mask[i] = all_reflector;
            }
            row_done();
        });
    LinearImage {
        width: w,
        height: h,
        rgb,
        reflector,
    }
}
