//! A pinhole camera and the default views of scenes.
//!
//! The camera looks from `eye` towards `target`; `up` fixes the roll and
//! `fov` is the *vertical* field of view in degrees. With the forward axis
//! `f = normalize(target − eye)`, right `r = normalize(f × up)` and true up
//! `t = r × f`, the film point `(x, y) ∈ [0, W] × [0, H]` (x to the right,
//! y down, pixel (i, j) covering `[i, i+1] × [j, j+1]`) looks along
//!
//! ```text
//! d = f + (2x/W − 1)·tan(fov/2)·(W/H)·r + (1 − 2y/H)·tan(fov/2)·t
//! ```
//!
//! (not normalised: the renderer only needs the direction).
//!
//! **Default views** ([`default_camera`]). z is up. Candidates are scored by
//! how many of a 32×24 grid of probe rays meet the front side of a quad, and
//! the best wins (ties go to the earlier candidate):
//! * for room-like scenes (every extent of the bounding box at least a
//!   quarter of the largest), the four corners of the box at eye height
//!   (53 % of the height: 1.6 m in a 3 m room), 6–8 % in from the walls,
//!   each looking at the opposite corner at 35 % of the height, with a 65°
//!   vertical field of view;
//! * the eight diagonal views from outside (above first, then below) at the
//!   distance that fits the bounding sphere into a 40° field of view.
//!
//! A closed room therefore gets a view from one corner across the room, and
//! an open configuration (`parallel`, `perpendicular`) a view from outside
//! that sees the fronts of its surfaces.
//!
//! The candidates' coordinates are rounded to 5 significant digits of the
//! box's largest extent (1 mm in a 10 m office), so the default camera
//! prints short (`3.6704`, not `3.6704000000000003`) and the printed
//! `--camera` value is exactly the camera used.

use crate::quad::bvh::RayBvh;
use crate::quad::geom::{add, cross, norm, normalize, scale, sub, Aabb, QuadGeom, V3};

/// Why a camera cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CameraError {
    #[error("expected 10 comma-separated numbers ex,ey,ez,tx,ty,tz,ux,uy,uz,fov, got {count}")]
    Count { count: usize },
    #[error("component {index} (`{text}`) is not a finite number")]
    NotANumber { index: usize, text: String },
    #[error("eye and target coincide")]
    EyeIsTarget,
    #[error("up vector is zero or parallel to the view direction")]
    BadUp,
    #[error("fov {fov} must lie strictly between 0 and 180 degrees")]
    BadFov { fov: f64 },
}

/// A pinhole camera (see the module docs for the conventions).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    pub eye: V3,
    pub target: V3,
    pub up: V3,
    /// Vertical field of view in degrees, in (0, 180).
    pub fov: f64,
}

/// The camera's orthonormal frame, precomputed for ray generation.
#[derive(Debug, Clone, Copy)]
pub struct Frame {
    pub eye: V3,
    pub forward: V3,
    pub right: V3,
    pub up: V3,
    /// `tan(fov/2)`.
    pub tan_half: f64,
}

impl Camera {
    /// A validated camera.
    pub fn new(eye: V3, target: V3, up: V3, fov: f64) -> Result<Camera, CameraError> {
        let c = Camera {
            eye,
            target,
            up,
            fov,
        };
        c.frame()?;
        Ok(c)
    }

    /// Parses `ex,ey,ez,tx,ty,tz,ux,uy,uz,fov`.
    pub fn parse(s: &str) -> Result<Camera, CameraError> {
        let parts: Vec<&str> = s.split(',').map(str::trim).collect();
        if parts.len() != 10 {
            return Err(CameraError::Count { count: parts.len() });
        }
        let mut x = [0.0; 10];
        for (i, p) in parts.iter().enumerate() {
            x[i] = p
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| CameraError::NotANumber {
                    index: i + 1,
                    text: p.to_string(),
                })?;
        }
        Camera::new(
            [x[0], x[1], x[2]],
            [x[3], x[4], x[5]],
            [x[6], x[7], x[8]],
            x[9],
        )
    }

    /// `ex,ey,ez,tx,ty,tz,ux,uy,uz,fov`, the form [`Camera::parse`] reads.
    pub fn to_arg(&self) -> String {
        let v: Vec<String> = self
            .eye
            .iter()
            .chain(&self.target)
            .chain(&self.up)
            .chain(std::iter::once(&self.fov))
            .map(|x| crate::io::fmt_f64(*x))
            .collect();
        v.join(",")
    }

    /// The orthonormal frame, or why there is none.
    pub fn frame(&self) -> Result<Frame, CameraError> {
        if !(self.fov > 0.0 && self.fov < 180.0) {
            return Err(CameraError::BadFov { fov: self.fov });
        }
        let d = sub(self.target, self.eye);
        let len = norm(d);
        if !(len > 0.0 && len.is_finite()) {
            return Err(CameraError::EyeIsTarget);
        }
        let forward = scale(d, 1.0 / len);
        let r = cross(forward, self.up);
        let ul = norm(self.up);
        if !(ul > 0.0 && ul.is_finite() && norm(r) > 1e-9 * ul) {
            return Err(CameraError::BadUp);
        }
        let right = normalize(r);
        Ok(Frame {
            eye: self.eye,
            forward,
            right,
            up: cross(right, forward),
            tan_half: (0.5 * self.fov.to_radians()).tan(),
        })
    }
}

impl Frame {
    /// Direction through film point `(x, y)` of a `width × height` image.
    #[inline]
    pub fn direction(&self, width: usize, height: usize, x: f64, y: f64) -> V3 {
        let aspect = width as f64 / height as f64;
        let sx = (2.0 * x / width as f64 - 1.0) * self.tan_half * aspect;
        let sy = (1.0 - 2.0 * y / height as f64) * self.tan_half;
        add(self.forward, add(scale(self.right, sx), scale(self.up, sy)))
    }
}

/// The default view of a scene (module docs): the best-scoring candidate.
pub fn default_camera(geoms: &[QuadGeom], bvh: &RayBvh) -> Camera {
    let mut bounds = Aabb::empty();
    for g in geoms {
        for &c in &g.corners {
            bounds.grow(c);
        }
    }
    let cands = candidates(&bounds);
    let mut best = (0usize, cands[0]);
    for cam in &cands {
        let s = front_score(cam, bvh);
        if s > best.0 {
            best = (s, *cam);
        }
    }
    best.1
}

/// The candidate views of a bounding box, in order of preference.
pub fn candidates(b: &Aabb) -> Vec<Camera> {
    let up = [0.0, 0.0, 1.0];
    let ext = sub(b.hi, b.lo);
    let largest = ext[0].max(ext[1]).max(ext[2]);
    let mut out = Vec::new();
    let at = |fx: f64, fy: f64, fz: f64| {
        [
            b.lo[0] + fx * ext[0],
            b.lo[1] + fy * ext[1],
            b.lo[2] + fz * ext[2],
        ]
    };
    if largest.is_finite() && ext.iter().all(|&e| e >= 0.25 * largest) {
        for (fx, fy) in [(0.06, 0.08), (0.94, 0.08), (0.94, 0.92), (0.06, 0.92)] {
            out.push(Camera {
                eye: at(fx, fy, 0.53),
                target: at(1.0 - fx, 1.0 - fy, 0.35),
                up,
                fov: 65.0,
            });
        }
    }
    let centre = if largest.is_finite() {
        b.centre()
    } else {
        [0.0; 3]
    };
    let radius = if largest.is_finite() {
        (0.5 * norm(ext)).max(1e-300)
    } else {
        1.0
    };
    let fov: f64 = 40.0;
    // A 4:3 image is wider than high, so the vertical field binds.
    let dist = radius / (0.5 * fov.to_radians()).sin();
    for dz in [0.8, -0.8] {
        for (dx, dy) in [(1.0, -1.0), (-1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)] {
            let d = normalize([dx, dy, dz]);
            out.push(Camera {
                eye: add(centre, scale(d, dist)),
                target: centre,
                up,
                fov,
            });
        }
    }
    // Round every coordinate to 5 significant digits of the largest extent.
    let decimals = if largest.is_finite() && largest > 0.0 {
        (4 - largest.log10().floor() as i32).clamp(0, 15) as usize
    } else {
        4
    };
    let round = |v: V3| v.map(|x| format!("{x:.decimals$}").parse().unwrap_or(x));
    out.into_iter()
        .map(|c| Camera {
            eye: round(c.eye),
            target: round(c.target),
            up: round(c.up),
            fov: c.fov,
        })
        .collect()
}

/// Probe rays (32×24) of a camera that meet a quad's front side.
pub fn front_score(cam: &Camera, bvh: &RayBvh) -> usize {
    let Ok(f) = cam.frame() else { return 0 };
    let (w, h) = (32usize, 24usize);
    let mut n = 0;
    for j in 0..h {
        for i in 0..w {
            let d = f.direction(w, h, i as f64 + 0.5, j as f64 + 0.5);
            if bvh.closest_hit(f.eye, d, 0.0).is_some_and(|hit| hit.front) {
                n += 1;
            }
        }
    }
    n
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The candidates print short and read back as themselves.
    #[test]
    fn candidates_print_short() {
        for (lo, hi) in [
            ([0.0, 0.0, 0.0], [1.0, 1.0, 1.0]),
            ([-0.3, 0.1, 0.0], [9.177, 6.3, 3.0]),
            ([0.0, 0.0, 0.0], [1.0, 1.0, 0.01]),
        ] {
            let b = Aabb { lo, hi };
            for c in candidates(&b) {
                let arg = c.to_arg();
                assert_eq!(Camera::parse(&arg).unwrap(), c, "{arg}");
                for part in arg.split(',') {
                    assert!(part.len() <= 8, "{part} in {arg}");
                }
            }
        }
    }
}
