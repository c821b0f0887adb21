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
//! is one line, `file:line:column: message`, naming the segment and field.
//!
//! `emission` and `reflectance` are read through [`Channel`], a number today;
//! an `[r, g, b]` triple can be added there (issue 5) without touching the
//! rest of the file format.

use std::path::Path;

use serde::Deserialize;

use crate::colour::Colour;

use super::geom::{dist, front_normal, lerp, P2};
use super::locate::{line_col, offset_of, scan, SceneSpans};

/// A scene that cannot be used, with its place in the file.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read.
    #[error("{file}: cannot read scene: {source}")]
    Io {
        file: String,
        #[source]
        source: std::io::Error,
    },
    /// Malformed JSON, an unknown or missing field, a wrong type.
    #[error("{file}:{line}:{column}: {}", crate::io::one_line(.message))]
    Parse {
        file: String,
        line: usize,
        column: usize,
        message: String,
    },
    /// Well-formed JSON describing an invalid scene.
    #[error("{file}:{line}:{column}: {}", crate::io::one_line(.message))]
    Invalid {
        file: String,
        line: usize,
        column: usize,
        message: String,
    },
}

impl SceneError {
    /// The 1-based line of the error, if it has one.
    pub fn line(&self) -> Option<usize> {
        match self {
            SceneError::Io { .. } => None,
            SceneError::Parse { line, .. } | SceneError::Invalid { line, .. } => Some(*line),
        }
    }
}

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
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            file: file.clone(),
            source,
        })?;
        Self::from_json_str(&text, &file)
    }

    /// Parses and validates scene JSON; `file` is the name errors report.
    pub fn from_json_str(text: &str, file: &str) -> Result<Scene, SceneError> {
        let raw: RawScene = serde_json::from_str(text).map_err(|e| parse_error(text, file, &e))?;
        let spans = scan(text);
        let invalid = |offset: usize, message: String| {
            let (line, column) = line_col(text, offset);
            SceneError::Invalid {
                file: file.to_string(),
                line,
                column,
                message,
            }
        };
        if raw.segments.is_empty() {
            return Err(invalid(
                spans.segments_key.unwrap_or(0),
                "the scene has no segments (at least one is required)".into(),
            ));
        }
        let mut segments = Vec::with_capacity(raw.segments.len());
        for (i, r) in raw.segments.into_iter().enumerate() {
            let span = spans.segments.get(i);
            let at = |key: &str| span.map_or(0, |s| s.key_offset(key));
            let who = format!("segment {i} ({:?})", r.name);
            for (key, p) in [("from", r.from), ("to", r.to)] {
                if !p.iter().all(|v| v.is_finite()) {
                    return Err(invalid(at(key), format!("{who}: {key} must be finite")));
                }
            }
            let (emission, reflectance) = (r.emission, r.reflectance);
            if let Err(m) = emission.check(0.0, f64::INFINITY) {
                return Err(invalid(at("emission"), format!("{who}: emission {m}")));
            }
            if let Err(m) = reflectance.check(0.0, 1.0) {
                return Err(invalid(
                    at("reflectance"),
                    format!("{who}: reflectance {m}"),
                ));
            }
            let len = dist(r.from, r.to);
            let scale = r
                .from
                .iter()
                .chain(&r.to)
                .fold(0.0f64, |m, v| m.max(v.abs()));
            if let Err(m) = crate::geometry_scale::check(scale, len, "segment", "long") {
                return Err(invalid(at("from"), format!("{who}: {m}")));
            }
            if len <= 1e-12 * scale.max(1e-300) || len == 0.0 {
                return Err(invalid(
                    at("to"),
                    format!(
                        "{who}: zero-length segment (from {:?} equals to {:?})",
                        r.from, r.to
                    ),
                ));
            }
            segments.push(Segment {
                name: r.name,
                from: r.from,
                to: r.to,
                emission,
                reflectance,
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
        let ends: Vec<[[f64; 2]; 2]> = self.segments.iter().map(|s| [s.from, s.to]).collect();
        if !crate::enclosure::segments_closed(&ends) {
            return None;
        }
        let rho_e: Vec<_> = self
            .segments
            .iter()
            .map(|s| (s.reflectance, s.emission))
            .collect();
        crate::enclosure::lossless_channel(&rho_e, 3)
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

/// Turns a serde_json error into a one-line message at its position, naming
/// the segment when the error lies inside one.
fn parse_error(text: &str, file: &str, e: &serde_json::Error) -> SceneError {
    let (mut line, mut column) = (e.line(), e.column());
    let full = e.to_string();
    let suffix = format!(" at line {line} column {column}");
    let mut message = full.strip_suffix(&suffix).unwrap_or(&full).to_string();
    let offset = offset_of(text, line, column);
    if e.is_syntax() {
        if let Some((tok, at)) = non_finite_token(text, offset) {
            (line, column) = line_col(text, at);
            message = format!(
                "`{tok}` is not a number JSON allows: every number in a scene must be finite"
            );
        }
    } else if e.is_data() {
        let spans: SceneSpans = scan(text);
        if let Some((i, s)) = spans
            .segments
            .iter()
            .enumerate()
            .find(|(_, s)| s.start <= offset && offset <= s.end)
        {
            let who = match &s.name {
                Some(n) => format!("segment {i} ({n:?})"),
                None => format!("segment {i}"),
            };
            message = format!("{who}: {message}");
        }
    }
    SceneError::Parse {
        file: file.to_string(),
        line,
        column,
        message,
    }
}

/// A `NaN`/`Infinity`-like token near `offset` (serde_json points at or just
/// after the character it could not read).
fn non_finite_token(text: &str, offset: usize) -> Option<(&'static str, usize)> {
    const TOKENS: [&str; 6] = ["-Infinity", "Infinity", "-inf", "inf", "NaN", "nan"];
    let lo = offset.saturating_sub(10);
    let hi = (offset + 2).min(text.len());
    for start in lo..hi {
        if !text.is_char_boundary(start) {
            continue;
        }
        for tok in TOKENS {
            let after_value_start = text[..start].trim_end().ends_with([':', ',', '[']);
            if after_value_start && text[start..].starts_with(tok) {
                return Some((tok, start));
            }
        }
    }
    None
}
