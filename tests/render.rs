//! The renderer (`wavrad::render`): pixels are the basis functions at the
//! primary ray's hit, channels map to r, g, b, the image is the same for
//! any thread count, the PLY mesh is well formed. `wavrad render` itself is
//! tests/render_cli.rs's.
//!
//! Most tests render a synthetic solution (random M2 coefficients on the
//! uniform level-2 tree of the cube), so that the radiosity varies inside
//! every leaf and no solve is needed.

mod common;

use common::ply_header;
use wavrad::basis::Basis;
use wavrad::hierarchy::{Domain, Solution, Square};
use wavrad::quad::bvh::{ray_hits_quad, Bvh, RayBvh};
use wavrad::quad::geom::{QuadGeom, V3};
use wavrad::quad::{Quad, Scene};
use wavrad::render::camera::{default_camera, Camera, CameraError};
use wavrad::render::trace::{radiance, render, sample_offset, RenderParams, Tracer};
use wavrad::render::{ply, tone};

const LEVEL: u8 = 2;

/// Deterministic numbers in [-1, 1).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

/// Random M2 coefficients on every level-2 node of the cube's six faces,
/// with a positive mean so that the radiosity is mostly positive.
fn synthetic(seed: u64) -> Solution<Square> {
    let basis = Basis::from_name("m2").unwrap();
    let surfaces = 6;
    let per = 1usize << (2 * LEVEL);
    let n = 4;
    let mut rng = Lcg(seed);
    let mut x = vec![0.0; surfaces * per * n];
    for (i, c) in x.iter_mut().enumerate() {
        // φ_0 carries the mean (times w = 1/4 for a level-2 node).
        *c = if i % n == 0 {
            0.25 * (1.0 + 0.5 * rng.next())
        } else {
            0.05 * rng.next()
        };
    }
    let e = vec![0.0; x.len()];
    Solution::uniform(&basis, surfaces, LEVEL, vec![0.0; surfaces], &x, &e)
}

fn cube() -> Scene {
    Scene::builtin("cube").unwrap()
}

fn inside_camera() -> Camera {
    Camera::new([0.2, 0.25, 0.55], [0.9, 0.8, 0.3], [0.0, 0.0, 1.0], 70.0).unwrap()
}

fn normalize(a: V3) -> V3 {
    let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    [a[0] / n, a[1] / n, a[2] / n]
}

fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The primary ray of film point (x, y), computed here from the camera's
/// definition (vertical fov, y down), not through the library.
fn my_ray(cam: &Camera, w: usize, h: usize, x: f64, y: f64) -> V3 {
    let f = normalize([
        cam.target[0] - cam.eye[0],
        cam.target[1] - cam.eye[1],
        cam.target[2] - cam.eye[2],
    ]);
    let r = normalize(cross(f, cam.up));
    let u = cross(r, f);
    let t = (cam.fov.to_radians() / 2.0).tan();
    let sx = (2.0 * x / w as f64 - 1.0) * t * w as f64 / h as f64;
    let sy = (1.0 - 2.0 * y / h as f64) * t;
    [
        f[0] + sx * r[0] + sy * u[0],
        f[1] + sx * r[1] + sy * u[1],
        f[2] + sx * r[2] + sy * u[2],
    ]
}

/// Where a ray from inside the unit cube leaves it: (face name, point), or
/// None when two faces are within 1e-9 (an edge of the cube).
fn exit_unit_cube(o: V3, d: V3) -> Option<(&'static str, V3)> {
    let names = [("x0", "x1"), ("y0", "y1"), ("floor", "ceiling")];
    let mut ts: Vec<(f64, &'static str)> = (0..3)
        .filter(|&k| d[k] != 0.0)
        .map(|k| {
            if d[k] > 0.0 {
                ((1.0 - o[k]) / d[k], names[k].1)
            } else {
                (-o[k] / d[k], names[k].0)
            }
        })
        .collect();
    ts.sort_by(|a, b| a.0.total_cmp(&b.0));
    if ts.len() > 1 && ts[1].0 - ts[0].0 < 1e-9 * ts[0].0 {
        return None;
    }
    let t = ts[0].0;
    Some((ts[0].1, [o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]]))
}

/// True when `x` lies within `tol` of a leaf boundary k·2^-LEVEL.
fn near_boundary(x: f64, tol: f64) -> bool {
    let s = x * (1u32 << LEVEL) as f64;
    (s - s.round()).abs() < tol * (1u32 << LEVEL) as f64
}

#[test]
fn pixels_are_the_basis_functions_at_the_primary_hit() {
    let scene = cube();
    let sol = synthetic(11);
    let tracer = Tracer::new(&scene);
    let cam = inside_camera();
    let (w, h, seed) = (40usize, 30usize, 5u64);
    let params = RenderParams {
        width: w,
        height: h,
        spp: 1,
        seed,
    };
    let img = render(
        &tracer,
        &cam.frame().unwrap(),
        std::slice::from_ref(&sol),
        &params,
    );
    let mut checked = 0;
    for j in 0..h {
        for i in 0..w {
            let p = j * w + i;
            let o = sample_offset(seed, p as u64, 1, 0);
            assert!((0.0..1.0).contains(&o[0]) && (0.0..1.0).contains(&o[1]));
            let d = my_ray(&cam, w, h, i as f64 + o[0], j as f64 + o[1]);
            let Some((face, x)) = exit_unit_cube(cam.eye, d) else {
                continue;
            };
            let s = scene.index_of(face).unwrap();
            let uv = scene.quads[s].geom.inverse(x);
            if near_boundary(uv[0], 1e-7) || near_boundary(uv[1], 1e-7) {
                continue;
            }
            let want = sol.eval(s, uv);
            for c in 0..3 {
                let got = img.rgb[p][c];
                assert!(
                    (got - want).abs() <= 1e-9 * want.abs().max(1.0),
                    "pixel ({i},{j}) on {face} at {uv:?}: {got} vs Solution::eval {want}"
                );
            }
            assert!(img.reflector[p], "the cube's faces emit nothing here");
            checked += 1;
        }
    }
    assert!(checked > 9 * w * h / 10, "checked {checked} of {}", w * h);
}

#[test]
fn samples_per_pixel_average_their_rays() {
    let scene = cube();
    let sol = synthetic(3);
    let tracer = Tracer::new(&scene);
    let cam = inside_camera();
    let frame = cam.frame().unwrap();
    let (w, h, seed, spp) = (8usize, 6usize, 9u64, 4usize);
    let img = render(
        &tracer,
        &frame,
        std::slice::from_ref(&sol),
        &RenderParams {
            width: w,
            height: h,
            spp,
            seed,
        },
    );
    let (i, j) = (5usize, 2usize);
    let p = j * w + i;
    let mut mean = 0.0;
    for k in 0..spp {
        let o = sample_offset(seed, p as u64, spp, k);
        // Stratified: sample k lies in cell (k % 2, k / 2) of the 2×2 grid.
        assert_eq!(
            ((o[0] * 2.0) as usize, (o[1] * 2.0) as usize),
            (k % 2, k / 2)
        );
        let d = my_ray(&cam, w, h, i as f64 + o[0], j as f64 + o[1]);
        let (face, x) = exit_unit_cube(cam.eye, d).unwrap();
        let s = scene.index_of(face).unwrap();
        mean += sol.eval(s, scene.quads[s].geom.inverse(x)) / spp as f64;
    }
    assert!((img.rgb[p][0] - mean).abs() <= 1e-9 * mean.abs().max(1.0));
}

#[test]
fn one_channel_is_grey_and_three_channels_are_r_g_b() {
    let scene = cube();
    let tracer = Tracer::new(&scene);
    let frame = inside_camera().frame().unwrap();
    let params = RenderParams {
        width: 24,
        height: 18,
        spp: 2,
        seed: 1,
    };
    let grey = render(&tracer, &frame, &[synthetic(1)], &params);
    for c in &grey.rgb {
        assert!(c[0] == c[1] && c[1] == c[2], "{c:?}");
    }
    let rgb8 = tone::to_rgb8(&grey, tone::auto_exposure(&grey));
    for px in rgb8.chunks(3) {
        assert!(px[0] == px[1] && px[1] == px[2]);
    }
    // Three different solutions land in r, g and b in that order.
    let chans = [synthetic(1), synthetic(2), synthetic(3)];
    let colour = render(&tracer, &frame, &chans, &params);
    for (p, c) in colour.rgb.iter().enumerate() {
        assert_eq!(c[0], grey.rgb[p][0], "channel r is the first solution");
    }
    let hit = tracer
        .hit(frame.eye, frame.direction(24, 18, 12.5, 9.5))
        .unwrap();
    let want: Vec<f64> = chans.iter().map(|s| s.eval(hit.surface, hit.uv)).collect();
    assert_eq!(radiance(&chans, hit.surface, hit.uv).to_vec(), want);
    assert!(want[0] != want[1] && want[1] != want[2]);
}

#[test]
fn image_is_identical_for_one_and_two_threads() {
    let scene = cube();
    let tracer = Tracer::new(&scene);
    let frame = inside_camera().frame().unwrap();
    let chans = [synthetic(4), synthetic(5), synthetic(6)];
    let params = RenderParams {
        width: 64,
        height: 48,
        spp: 3,
        seed: 42,
    };
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let img = render(&tracer, &frame, &chans, &params);
            let rgb8 = tone::to_rgb8(&img, tone::auto_exposure(&img));
            let png = tone::png_bytes(params.width, params.height, &rgb8).unwrap();
            (img, png)
        })
    };
    let (a, pa) = run(1);
    let (b, pb) = run(2);
    let bits = |img: &wavrad::render::LinearImage| -> Vec<u64> {
        img.rgb.iter().flatten().map(|x| x.to_bits()).collect()
    };
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(a.reflector, b.reflector);
    assert_eq!(pa, pb);
    // A different seed moves the jitter.
    let c = render(
        &tracer,
        &frame,
        &chans,
        &RenderParams { seed: 43, ..params },
    );
    assert_ne!(bits(&a), bits(&c));
}

#[test]
fn ply_mesh_has_one_block_per_leaf_with_vertex_colours() {
    let scene = cube();
    let sol = synthetic(8);
    let geoms: Vec<QuadGeom> = scene.quads.iter().map(|q| q.geom).collect();
    let cells = 2;
    let exposure = 1.5;
    let bytes = ply::ply_bytes(&geoms, std::slice::from_ref(&sol), exposure, cells, "test");
    let (nv, nf, start, props) = ply_header(&bytes);
    let leaves = 6 * 16; // the uniform level-2 tree of six faces
    assert_eq!((nv, nf), (leaves * 9, leaves * 4));
    assert_eq!(
        props,
        [
            "property float x",
            "property float y",
            "property float z",
            "property uchar red",
            "property uchar green",
            "property uchar blue",
            "property list uchar uint vertex_indices"
        ]
    );
    assert_eq!(bytes.len() - start, nv * 15 + nf * 17);
    let body = &bytes[start..];
    let f32_at = |o: usize| f32::from_le_bytes(body[o..o + 4].try_into().unwrap());
    let mut colours = std::collections::BTreeSet::new();
    for v in 0..nv {
        let o = v * 15;
        let x = [f32_at(o), f32_at(o + 4), f32_at(o + 8)];
        // On the cube's surface.
        assert!(x.iter().all(|c| (-1e-6..=1.0 + 1e-6).contains(c)));
        assert!(x.iter().any(|c| c.abs() < 1e-6 || (c - 1.0).abs() < 1e-6));
        let c = &body[o + 12..o + 15];
        assert!(c[0] == c[1] && c[1] == c[2], "grey solve, grey vertices");
        colours.insert(c[0]);
    }
    assert!(colours.len() > 20, "the basis functions' variation shows");
    // The first leaf's first vertex is its own leaf's value at its corner.
    let key = sol.tree.nodes[sol.tree.leaves()[0] as usize].key;
    let (lo, w) = Square::param_box(key);
    let b = sol.eval(key.surface(), [lo[0] + 1e-9 * w, lo[1] + 1e-9 * w]);
    assert_eq!(body[12], tone::tone_map_channel(b, exposure));
    let faces = &body[nv * 15..];
    for f in 0..nf {
        let o = f * 17;
        assert_eq!(faces[o], 4);
        let idx: Vec<usize> = (0..4)
            .map(|k| {
                u32::from_le_bytes(faces[o + 1 + 4 * k..o + 5 + 4 * k].try_into().unwrap()) as usize
            })
            .collect();
        assert!(idx.iter().all(|&i| i < nv));
        // All four corners in the same leaf's block of 9 vertices.
        assert!(idx.iter().all(|&i| i / 9 == idx[0] / 9));
    }
}

#[test]
fn camera_parsing_rejects_bad_input() {
    let c = Camera::parse("0,0,1.5, 1,1,1, 0,0,1, 60").unwrap();
    assert_eq!(c.eye, [0.0, 0.0, 1.5]);
    assert_eq!(c.fov, 60.0);
    assert_eq!(Camera::parse(&c.to_arg()).unwrap(), c);
    assert_eq!(Camera::parse("1,2,3"), Err(CameraError::Count { count: 3 }));
    assert!(matches!(
        Camera::parse("0,0,0,1,1,1,0,0,1,nan"),
        Err(CameraError::NotANumber { index: 10, .. })
    ));
    assert!(matches!(
        Camera::parse("0,0,0,1,x,1,0,0,1,60"),
        Err(CameraError::NotANumber { index: 5, .. })
    ));
    assert_eq!(
        Camera::parse("1,1,1,1,1,1,0,0,1,60"),
        Err(CameraError::EyeIsTarget)
    );
    assert_eq!(
        Camera::parse("0,0,0,0,0,2,0,0,1,60"),
        Err(CameraError::BadUp)
    );
    assert_eq!(
        Camera::parse("0,0,0,1,0,0,0,0,0,60"),
        Err(CameraError::BadUp)
    );
    for fov in ["0", "180", "-10", "400"] {
        assert!(matches!(
            Camera::parse(&format!("0,0,0,1,0,0,0,0,1,{fov}")),
            Err(CameraError::BadFov { .. })
        ));
    }
}

#[test]
fn default_views_see_the_fronts() {
    // The cube is a closed room: the view is from inside, and every probe
    // ray meets a front face.
    let tracer = Tracer::new(&cube());
    let cam = default_camera(tracer.geoms(), tracer.bvh());
    assert!(cam.eye.iter().all(|&x| x > 0.0 && x < 1.0), "{cam:?}");
    let frame = cam.frame().unwrap();
    for (x, y) in [(0.5, 0.5), (400.0, 300.0), (799.5, 599.5), (0.5, 599.5)] {
        let hit = tracer
            .hit(frame.eye, frame.direction(800, 600, x, y))
            .unwrap();
        assert!(hit.front);
    }
    // `parallel`: the receiver (z = 0) faces +z and the emitter above it
    // faces down, so the view is from above and sees the receiver's front
    // around the emitter's (black) back.
    let tracer = Tracer::new(&Scene::builtin("parallel").unwrap());
    let cam = default_camera(tracer.geoms(), tracer.bvh());
    assert!(cam.eye[2] > 0.1, "{cam:?}");
    let frame = cam.frame().unwrap();
    let mut receiver_front = 0;
    for j in 0..12 {
        for i in 0..16 {
            let d = frame.direction(16, 12, i as f64 + 0.5, j as f64 + 0.5);
            if let Some(hit) = tracer.hit(frame.eye, d) {
                assert!(hit.surface == 0 && hit.front || hit.surface == 1 && !hit.front);
                receiver_front += (hit.surface == 0) as usize;
            }
        }
    }
    assert!(receiver_front > 16 * 12 / 10, "{receiver_front}");
}

#[test]
fn closest_hit_agrees_with_brute_force() {
    // 150 random axis-aligned rectangles of either orientation in a 4 m box.
    let mut rng = Lcg(77);
    let mut quads = Vec::new();
    for q in 0..150 {
        let axis = q % 3;
        let c = [
            2.0 + 2.0 * rng.next(),
            2.0 + 2.0 * rng.next(),
            2.0 + 2.0 * rng.next(),
        ];
        let (a, b) = ((axis + 1) % 3, (axis + 2) % 3);
        let (ha, hb) = (0.1 + 0.4 * rng.next().abs(), 0.1 + 0.4 * rng.next().abs());
        let corner = |sa: f64, sb: f64| {
            let mut p = c;
            p[a] += sa * ha;
            p[b] += sb * hb;
            p
        };
        let mut corners = [
            corner(-1.0, -1.0),
            corner(1.0, -1.0),
            corner(1.0, 1.0),
            corner(-1.0, 1.0),
        ];
        if rng.next() < 0.0 {
            corners.reverse();
        }
        quads.push(Quad::new(&format!("q{q}"), corners, 0.0, 0.5).unwrap());
    }
    let geoms: Vec<QuadGeom> = quads.iter().map(|q| q.geom).collect();
    let bvh = Bvh::new(&geoms);
    let ray_bvh = RayBvh::new(&geoms);
    let (mut hits, mut differ) = (0, 0);
    for _ in 0..3000 {
        let o = [
            2.0 + 2.5 * rng.next(),
            2.0 + 2.5 * rng.next(),
            2.0 + 2.5 * rng.next(),
        ];
        let d = [rng.next(), rng.next(), rng.next()];
        let brute = geoms
            .iter()
            .enumerate()
            .filter_map(|(i, g)| ray_hits_quad(g, o, d, 0.0).map(|(t, f)| (t, i, f)))
            .min_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        let fast = bvh.closest_hit(o, d, 0.0).map(|h| (h.t, h.quad, h.front));
        assert_eq!(fast, brute, "ray {o:?} + t {d:?}");
        hits += brute.is_some() as usize;
        // The renderer's BVH (SAH, flat) against brute force over its own
        // per-quad test, and that test against `ray_hits_quad`.
        let brute_ray = (0..geoms.len())
            .filter_map(|i| ray_bvh.quad_hit(i, o, d, 0.0).map(|(t, f)| (t, i, f)))
            .min_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        let fast_ray = ray_bvh
            .closest_hit(o, d, 0.0)
            .map(|h| (h.t, h.quad, h.front));
        assert_eq!(fast_ray, brute_ray, "ray {o:?} + t {d:?}");
        if fast_ray != fast {
            // Only a ray within rounding of an edge may differ between the two tests.
            let (a, b) = (fast_ray.or(fast).unwrap(), fast.or(fast_ray).unwrap());
            let g = &geoms[a.1];
            let p = [o[0] + a.0 * d[0], o[1] + a.0 * d[1], o[2] + a.0 * d[2]];
            let uv = g.inverse(p);
            let edge = uv.iter().map(|x| x.min(1.0 - x).abs()).fold(1.0, f64::min);
            assert!(
                edge < 1e-6 || (a.0 - b.0).abs() < 1e-9,
                "{fast:?} vs {fast_ray:?}"
            );
            differ += 1;
        }
    }
    assert!(hits > 500, "{hits} hits: the test must exercise hits");
    assert!(
        differ <= 3,
        "{differ} rays differ between the two quad tests"
    );
}

#[test]
fn closest_hit_in_the_office_agrees_with_brute_force() {
    // Touching, coplanar and nested boxes: the renderer's real workload.
    let scene = Scene::builtin("office").unwrap();
    let geoms: Vec<QuadGeom> = scene.quads.iter().map(|q| q.geom).collect();
    let ray_bvh = RayBvh::new(&geoms);
    let mut rng = Lcg(5);
    let mut fronts = 0;
    for _ in 0..2000 {
        let o = [
            3.0 + 2.9 * rng.next(),
            2.0 + 1.9 * rng.next(),
            1.5 + 1.4 * rng.next(),
        ];
        let d = [rng.next(), rng.next(), rng.next()];
        let brute = (0..geoms.len())
            .filter_map(|i| ray_bvh.quad_hit(i, o, d, 0.0).map(|(t, f)| (t, i, f)))
            .min_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        let fast = ray_bvh
            .closest_hit(o, d, 0.0)
            .map(|h| (h.t, h.quad, h.front));
        assert_eq!(fast, brute, "ray {o:?} + t {d:?}");
        assert!(fast.is_some(), "the room is closed");
        fronts += fast.is_some_and(|h| h.2) as usize;
    }
    // Most random points in the room are in free space and see fronts.
    assert!(fronts > 1500, "{fronts}");
}

#[test]
fn tone_mapping_closed_forms() {
    assert_eq!(tone::tone_map_channel(0.0, 1.0), 0);
    assert_eq!(tone::tone_map_channel(1.0, 1.0), 255);
    assert_eq!(tone::tone_map_channel(7.0, 1.0), 255);
    assert_eq!(tone::tone_map_channel(-1.0, 1.0), 0);
    assert_eq!(tone::tone_map_channel(f64::NAN, 1.0), 0);
    // srgb(0.5) = 1.055·0.5^(1/2.4) − 0.055 = 0.7354; ·255 = 187.5 → 188.
    assert_eq!(tone::tone_map_channel(0.25, 2.0), 188);
    assert!((tone::srgb_encode(0.002) - 0.02584).abs() < 1e-12);
    // Automatic exposure: the 95th percentile of the reflector pixels → 0.6.
    let n = 101;
    let img = wavrad::render::LinearImage {
        width: n,
        height: 1,
        rgb: (0..n).map(|i| [i as f64; 3]).collect(),
        reflector: (0..n).map(|i| i != 100).collect(),
    };
    // Luminances 1..99 (0 is dropped; pixel 100 is no reflector): 99 values,
    // the 95th percentile is index round(98·0.95) = 93, luminance 94.
    let x = tone::auto_exposure(&img);
    assert!((x - 0.6 / 94.0).abs() < 1e-12 * x, "{x}");
}
