//! Flatland scenes: a list of directed segments read from JSON.
//!
//! ```json
//! {"segments": [{"name": "floor", "from": [0, 0], "to": [1, 0],
//!                "emission": 0.0, "reflectance": 0.5}, ...]}
//! ```
//!
//! A segment runs from `from` (parameter s = 0) to `to` (s = 1); its front is
//! the left side of `to − from` (DESIGN, "Kernel and normals"), so a closed
//! convex room listed counter-clockwise has every normal pointing inward.
//! An optional top-level `"description"` string documents the file.
//!
//! Validation (DESIGN, "Files"): serde with `deny_unknown_fields`; every
//! field is required; reflectance ∈ [0, 1]; emission ≥ 0; every number
//! finite (JSON has no NaN/Infinity literal, and serde_json rejects them: we
//! say so plainly); no zero-length segment; at least one segment. Every error
//! is one line, `file:line:column: message`, naming the segment and field
//! ([`SceneError`], shared with the 3D scenes).
//!
//! `emission` and `reflectance` are each a number (grey) or an `[r, g, b]`
//! triple ([`Colour`]).

use std::path::Path;

use serde::Deserialize;

use crate::colour::Colour;

use super::geom::{dist, front_normal, lerp, P2};
pub use crate::scene_error::SceneError;
use crate::scene_error::{parse_json, read_scene_file, Invalid, List, SegmentProblem, SegmentRef};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScene {
    #[serde(default)]
    #[allow(dead_code)]
    description: Option<String>,
    segments: Vec<RawSegment>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSegment {
    name: String,
    from: [f64; 2],
    to: [f64; 2],
    emission: Colour,
    reflectance: Colour,
}

/// One directed segment of a flatland scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    pub name: String,
    pub from: [f64; 2],
    pub to: [f64; 2],
    /// Emitted radiosity E (constant along the segment), ≥ 0 per channel.
    pub emission: Colour,
    /// Reflectance ρ ∈ [0, 1] per channel.
    pub reflectance: Colour,
}

impl Segment {
    /// The point at parameter `s` (0 at `from`, 1 at `to`).
    pub fn point(&self, s: f64) -> [f64; 2] {
        lerp(self.from, self.to, s)
    }

    /// Euclidean length |to − from| (the Jacobian of the parameterisation).
    pub fn length(&self) -> f64 {
        dist(self.from, self.to)
    }

    /// The unit front normal: the tangent rotated by +90°.
    pub fn normal(&self) -> [f64; 2] {
        front_normal(self.from, self.to)
    }
}

/// A flatland scene: its segments, in file order (index = position).
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    pub segments: Vec<Segment>,
}

impl Scene {
    /// Reads and validates a scene file; errors name `path`.
    pub fn load(path: &Path) -> Result<Scene, SceneError> {
        let (file, text) = read_scene_file(path)?;
        Self::from_json_str(&text, &file)
    }

    /// Parses and validates scene JSON; `file` is the name errors report.
    pub fn from_json_str(text: &str, file: &str) -> Result<Scene, SceneError> {
        let (raw, located) =
            parse_json(text, file, List::Segments, |r: &RawScene| r.segments.len())?;
        let mut segments = Vec::with_capacity(raw.segments.len());
        for (i, r) in raw.segments.into_iter().enumerate() {
            let check = |r: &RawSegment| -> Result<(), SegmentProblem> {
                for (key, p) in [("from", r.from), ("to", r.to)] {
                    if !p.iter().all(|v| v.is_finite()) {
                        return Err(SegmentProblem::NotFinite(key));
                    }
                }
                r.emission
                    .check(0.0, f64::INFINITY)
                    .map_err(SegmentProblem::Emission)?;
                r.reflectance
                    .check(0.0, 1.0)
                    .map_err(SegmentProblem::Reflectance)?;
                let len = dist(r.from, r.to);
                let scale = r
                    .from
                    .iter()
                    .chain(&r.to)
                    .fold(0.0f64, |m, v| m.max(v.abs()));
                crate::geometry_scale::check(scale, len, crate::geometry_scale::Surface::Segment)
                    .map_err(SegmentProblem::Scale)?;
                if len <= 1e-12 * scale.max(1e-300) || len == 0.0 {
                    return Err(SegmentProblem::ZeroLength {
                        from: r.from,
                        to: r.to,
                    });
                }
                Ok(())
            };
            if let Err(problem) = check(&r) {
                let segment = SegmentRef {
                    index: i,
                    name: Some(r.name),
                };
                return Err(located.invalid(Some(i), Invalid::Segment { segment, problem }));
            }
            segments.push(Segment {
                name: r.name,
                from: r.from,
                to: r.to,
                emission: r.emission,
                reflectance: r.reflectance,
            });
        }
        Ok(Scene { segments })
    }

    /// Total emitted power Φ = Σ E_i L_i (DESIGN: the scale of top-down eps).
    pub fn total_power(&self) -> f64 {
        self.segments
            .iter()
            .map(|s| s.emission.max() * s.length())
            .sum()
    }

    /// Colour channels a solve needs: 1 when every quantity is grey, else 3.
    pub fn channels(&self) -> usize {
        crate::colour::channel_count(
            self.segments
                .iter()
                .flat_map(|s| [s.emission, s.reflectance]),
        )
    }

    /// The colour channel (0, 1, 2) in which this scene is a closed room
    /// that reflects all light and emits: it has no solution
    /// ([`crate::enclosure`]).
    pub fn lossless_enclosure(&self) -> Option<usize> {
        let ends: Vec<[P2; 2]> = self.segments.iter().map(|s| [s.from, s.to]).collect();
        let surfaces: Vec<_> = self
            .segments
            .iter()
            .map(|s| (s.reflectance, s.emission))
            .collect();
        crate::enclosure::segments_closed(&ends)
            .then(|| crate::enclosure::lossless_channel(&surfaces, 3))
            .flatten()
    }

    /// Whether any segment emits.
    pub fn has_emitter(&self) -> bool {
        self.segments.iter().any(|s| s.emission.max() > 0.0)
    }

    /// The index of the segment called `name` (the first, if repeated).
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.segments.iter().position(|s| s.name == name)
    }

    /// The endpoints of segment `i`.
    pub(crate) fn ends(&self, i: usize) -> (P2, P2) {
        (self.segments[i].from, self.segments[i].to)
    }
}
