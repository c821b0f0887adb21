//! Quad scenes: planar convex quadrilaterals read from JSON, and the
//! built-in configurations of the paper.
//!
//! ```json
//! {"quads": [{"name": "floor", "corners": [[0,0,0],[1,0,0],[1,1,0],[0,1,0]],
//!             "emission": 0.0, "reflectance": 0.5}]}
//! ```
//!
//! Corners are counter-clockwise seen from the front; the front normal is
//! `normalize((c1−c0)×(c3−c0))`. Validation (DESIGN.md, "Files"): serde with
//! `deny_unknown_fields`; exactly 4 corners of 3 finite numbers; planar
//! within tolerance ([`PLANARITY_TOL`]: every corner within 1e-6 × diameter
//! of the mean plane, whose normal is Newell's); strictly convex and not
//! self-intersecting (every corner turn agrees with the normal, but one
//! corner other than c0 may be straight: a triangle as a degenerate
//! quadrilateral, see [`super::obj`]); non-zero
//! area (> 1e-12 × diameter²); reflectance in [0, 1]; emission ≥ 0 and
//! finite. Every error is one line, `file:line:column: message`, naming the
//! quad and the field.

use std::path::Path;

use serde::Deserialize;

use crate::colour::Colour;

use super::geom::{add, cross, dot, norm, polygon_diameter, scale, sub, QuadGeom, V3};

/// Relative planarity tolerance: corner distance from the mean plane over the diameter.
pub const PLANARITY_TOL: f64 = 1e-6;

/// A scene that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("{file}: cannot read scene: {source}")]
    Io {
        file: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}:{line}:{column}: {}", crate::io::one_line(.message))]
    Parse {
        file: String,
        line: usize,
        column: usize,
        message: String,
    },
    #[error("{file}:{line}:{column}: {}", crate::io::one_line(.message))]
    Invalid {
        file: String,
        line: usize,
        column: usize,
        message: String,
    },
    #[error("unknown scene `{name}` (expected parallel, perpendicular, cube, office, or a .json or .obj file)")]
    UnknownName { name: String },
    #[error(transparent)]
    Obj(#[from] super::obj::ObjError),
}

impl SceneError {
    pub fn line(&self) -> Option<usize> {
        match self {
            SceneError::Parse { line, .. } | SceneError::Invalid { line, .. } => Some(*line),
            SceneError::Obj(e) => e.line(),
            _ => None,
        }
    }
}

/// One validated quadrilateral surface.
#[derive(Debug, Clone, PartialEq)]
pub struct Quad {
    pub name: String,
    pub geom: QuadGeom,
    pub emission: Colour,
    pub reflectance: Colour,
}

impl Quad {
    /// A quad after validation; the error is a message naming the field.
    pub fn new(
        name: &str,
        corners: [V3; 4],
        emission: impl Into<Colour>,
        reflectance: impl Into<Colour>,
    ) -> Result<Quad, String> {
        let (emission, reflectance) = (emission.into(), reflectance.into());
        validate_corners(&corners).map_err(|m| format!("quad `{name}`: field `corners`: {m}"))?;
        emission
            .check(0.0, f64::INFINITY)
            .map_err(|m| format!("quad `{name}`: field `emission`: {m}"))?;
        reflectance
            .check(0.0, 1.0)
            .map_err(|m| format!("quad `{name}`: field `reflectance`: {m}"))?;
        Ok(Quad {
            name: name.to_string(),
            geom: QuadGeom::new(corners),
            emission,
            reflectance,
        })
    }
}

fn validate_corners(c: &[V3; 4]) -> Result<(), String> {
    if c.iter().flatten().any(|x| !x.is_finite()) {
        return Err("every coordinate must be a finite number".into());
    }
    let diam = polygon_diameter(c);
    let extent = c.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    crate::geometry_scale::check(extent, diam, "quad", "across")?;
    let turns: Vec<V3> = (0..4)
        .map(|i| {
            cross(
                sub(c[(i + 1) % 4], c[i]),
                sub(c[(i + 2) % 4], c[(i + 1) % 4]),
            )
        })
        .collect();
    if diam == 0.0 || turns.iter().all(|t| norm(*t) <= 1e-12 * diam * diam) {
        return Err("zero area".into());
    }
    // Newell normal and mean plane.
    let mut nw = [0.0; 3];
    for i in 0..4 {
        nw = add(nw, cross(c[i], c[(i + 1) % 4]));
    }
    let nn = norm(nw);
    if nn == 0.0 {
        return Err("non-convex or self-intersecting (zero net orientation)".into());
    }
    let n = scale(nw, 1.0 / nn);
    let centroid = scale(add(add(c[0], c[1]), add(c[2], c[3])), 0.25);
    let off = c
        .iter()
        .map(|&p| dot(n, sub(p, centroid)).abs())
        .fold(0.0, f64::max);
    if off > PLANARITY_TOL * diam {
        return Err(format!(
            "non-planar: a corner is {off:.3e} from the mean plane (tolerance {PLANARITY_TOL:e} × diameter = {:.3e})",
            PLANARITY_TOL * diam
        ));
    }
    // One straight corner (collinear with its neighbours, between them) is
    // allowed, except corner 0 whose edges give the front normal: a triangle
    // as a degenerate quadrilateral (src/quad/obj.rs).
    let mut straight = false;
    for (i, t) in turns.iter().enumerate() {
        let (prev, cur, next) = (c[i], c[(i + 1) % 4], c[(i + 2) % 4]);
        if !straight
            && (i + 1) % 4 != 0
            && norm(*t) <= 1e-12 * diam * diam
            && dot(sub(cur, prev), sub(next, cur)) > 0.0
        {
            straight = true;
            continue;
        }
        if dot(*t, n) <= 1e-12 * diam * diam {
            return Err(format!(
                "non-convex or self-intersecting at corner {}",
                (i + 1) % 4
            ));
        }
    }
    let area = 0.5 * norm(cross(sub(c[2], c[0]), sub(c[3], c[1])));
    if area <= 1e-12 * diam * diam {
        return Err("zero area".into());
    }
    Ok(())
}

/// A scene: its quads, in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    pub quads: Vec<Quad>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScene {
    #[serde(default)]
    #[allow(dead_code)]
    description: Option<String>,
    quads: Vec<RawQuad>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawQuad {
    name: String,
    corners: Vec<Vec<f64>>,
    emission: Colour,
    reflectance: Colour,
}

fn quad(name: &str, c: [V3; 4], e: f64, r: f64) -> Quad {
    Quad::new(name, c, e, r).expect("built-in quads are valid")
}

impl Scene {
    /// The colour channel (0, 1, 2) in which this scene is a closed room
    /// that reflects all light and emits: it has no solution
    /// ([`crate::enclosure`]).
    pub fn lossless_enclosure(&self) -> Option<usize> {
        let quads: Vec<[[f64; 3]; 4]> = self.quads.iter().map(|q| q.geom.corners).collect();
        if !crate::enclosure::quads_closed(&quads) {
            return None;
        }
        let rho_e: Vec<_> = self
            .quads
            .iter()
            .map(|q| (q.reflectance, q.emission))
            .collect();
        crate::enclosure::lossless_channel(&rho_e, 3)
    }

    /// The built-in configurations: `parallel`, `perpendicular`, `cube`,
    /// and the `office` of Fig 14 ([`super::office`]).
    pub fn builtin(name: &str) -> Result<Scene, SceneError> {
        let quads = match name {
            "parallel" => vec![
                quad(
                    "receiver",
                    [
                        [-1.0, -1.0, 0.0],
                        [1.0, -1.0, 0.0],
                        [1.0, 1.0, 0.0],
                        [-1.0, 1.0, 0.0],
                    ],
                    0.0,
                    1.0,
                ),
                quad(
                    "emitter",
                    [
                        [-0.5, -0.5, 0.1],
                        [-0.5, 0.5, 0.1],
                        [0.5, 0.5, 0.1],
                        [0.5, -0.5, 0.1],
                    ],
                    1.0,
                    0.0,
                ),
            ],
            "perpendicular" => vec![
                quad(
                    "receiver",
                    [
                        [0.0, 0.0, 0.0],
                        [1.0, 0.0, 0.0],
                        [1.0, 1.0, 0.0],
                        [0.0, 1.0, 0.0],
                    ],
                    0.0,
                    1.0,
                ),
                quad(
                    "emitter",
                    [
                        [0.25, 0.0, 0.0],
                        [0.25, 0.0, 1.0],
                        [0.75, 0.0, 1.0],
                        [0.75, 0.0, 0.0],
                    ],
                    1.0,
                    0.0,
                ),
            ],
            "cube" => Self::cube_faces(|name| if name == "ceiling" { 1.0 } else { 0.0 }, 0.5),
            "office" => return Ok(super::office::office()),
            _ => {
                return Err(SceneError::UnknownName {
                    name: name.to_string(),
                })
            }
        };
        Ok(Scene { quads })
    }

    /// The inside of the unit cube (normals inward) with the given emission
    /// per face name and one reflectance: `floor, ceiling, x0, x1, y0, y1`.
    pub fn cube_faces(emission: impl Fn(&str) -> f64, reflectance: f64) -> Vec<Quad> {
        let faces: [(&str, [V3; 4]); 6] = [
            (
                "floor",
                [[0., 0., 0.], [1., 0., 0.], [1., 1., 0.], [0., 1., 0.]],
            ),
            (
                "ceiling",
                [[0., 0., 1.], [0., 1., 1.], [1., 1., 1.], [1., 0., 1.]],
            ),
            (
                "x0",
                [[0., 0., 0.], [0., 1., 0.], [0., 1., 1.], [0., 0., 1.]],
            ),
            (
                "x1",
                [[1., 0., 0.], [1., 0., 1.], [1., 1., 1.], [1., 1., 0.]],
            ),
            (
                "y0",
                [[0., 0., 0.], [0., 0., 1.], [1., 0., 1.], [1., 0., 0.]],
            ),
            (
                "y1",
                [[0., 1., 0.], [1., 1., 0.], [1., 1., 1.], [0., 1., 1.]],
            ),
        ];
        faces
            .iter()
            .map(|(n, c)| quad(n, *c, emission(n), reflectance))
            .collect()
    }

    /// A built-in name, or a path to a `.json` scene or an `.obj` mesh
    /// ([`super::obj`]).
    pub fn by_name_or_path(s: &str) -> Result<Scene, SceneError> {
        let lower = s.to_ascii_lowercase();
        if lower.ends_with(".obj") {
            Ok(super::obj::load(s)?)
        } else if lower.ends_with(".json") {
            Scene::load(s)
        } else {
            Scene::builtin(s)
        }
    }

    /// Reads and validates a JSON scene.
    pub fn load(path: impl AsRef<Path>) -> Result<Scene, SceneError> {
        let path = path.as_ref();
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            file: file.clone(),
            source,
        })?;
        Scene::parse(&text, &file)
    }

    /// Parses and validates JSON text; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Scene, SceneError> {
        let raw: RawScene = serde_json::from_str(text).map_err(|e| SceneError::Parse {
            file: file.to_string(),
            line: e.line(),
            column: e.column(),
            message: e.to_string().replace(" at line", " (at line"),
        })?;
        let invalid = |qi: usize, field: &str, message: String| {
            let (line, column) = locate(text, qi, field);
            SceneError::Invalid {
                file: file.to_string(),
                line,
                column,
                message,
            }
        };
        if raw.quads.is_empty() {
            return Err(invalid(
                usize::MAX,
                "quads",
                "field `quads`: no quads".into(),
            ));
        }
        let mut quads = Vec::with_capacity(raw.quads.len());
        for (i, q) in raw.quads.iter().enumerate() {
            if q.corners.len() != 4 {
                return Err(invalid(
                    i,
                    "corners",
                    format!(
                        "quad `{}`: field `corners`: expected 4 corners, got {}",
                        q.name,
                        q.corners.len()
                    ),
                ));
            }
            let mut c = [[0.0; 3]; 4];
            for (k, p) in q.corners.iter().enumerate() {
                if p.len() != 3 {
                    return Err(invalid(
                        i,
                        "corners",
                        format!(
                            "quad `{}`: field `corners`: corner {k} has {} coordinates, expected 3",
                            q.name,
                            p.len()
                        ),
                    ));
                }
                c[k] = [p[0], p[1], p[2]];
            }
            let field = |m: &str| {
                if m.contains("`emission`") {
                    "emission"
                } else if m.contains("`reflectance`") {
                    "reflectance"
                } else {
                    "corners"
                }
            };
            let quad = Quad::new(&q.name, c, q.emission, q.reflectance)
                .map_err(|m| invalid(i, field(&m), m))?;
            quads.push(quad);
        }
        Ok(Scene { quads })
    }

    /// The scene as JSON text (the file format above).
    pub fn to_json(&self) -> String {
        let quads: Vec<serde_json::Value> = self
            .quads
            .iter()
            .map(|q| {
                serde_json::json!({
                    "name": q.name,
                    "corners": q.geom.corners,
                    "emission": q.emission,
                    "reflectance": q.reflectance,
                })
            })
            .collect();
        serde_json::to_string_pretty(&serde_json::json!({ "quads": quads })).expect("serialisable")
    }

    /// Index of the surface called `name`.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.quads.iter().position(|q| q.name == name)
    }
}

/// 1-based (line, column) of `"field"` inside the `qi`-th object of the
/// top-level `quads` array (or of the `quads` key itself when `qi` is out of
/// range or the field is not found). A small scanner that skips strings.
fn locate(text: &str, qi: usize, field: &str) -> (usize, usize) {
    let bytes = text.as_bytes();
    let mut depth = 0usize;
    let mut in_quads_depth: Option<usize> = None;
    let mut obj_count = 0usize;
    let mut in_target = false;
    let mut last_key_quads = 0usize;
    let mut found = None;
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'"' => {
                let start = i;
                i += 1;
                while i < bytes.len() && bytes[i] != b'"' {
                    if bytes[i] == b'\\' {
                        i += 1;
                    }
                    i += 1;
                }
                let s = &text[start + 1..i.min(text.len())];
                if depth == 1 && s == "quads" {
                    last_key_quads = start;
                }
                if in_target && s == field && depth == in_quads_depth.unwrap_or(0) + 1 {
                    found = Some(start);
                    break;
                }
            }
            b'{' | b'[' => {
                depth += 1;
                if bytes[i] == b'[' && depth == 2 && in_quads_depth.is_none() && last_key_quads > 0
                {
                    in_quads_depth = Some(2);
                } else if bytes[i] == b'{' && Some(depth - 1) == in_quads_depth {
                    if obj_count == qi {
                        in_target = true;
                    }
                    obj_count += 1;
                }
            }
            b'}' | b']' => {
                if in_target && Some(depth - 1) == in_quads_depth {
                    in_target = false;
                }
                depth = depth.saturating_sub(1);
            }
            _ => {}
        }
        i += 1;
    }
    let off = found.unwrap_or(last_key_quads);
    let before = &text[..off.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = off - before.rfind('\n').map(|p| p + 1).unwrap_or(0) + 1;
    (line, column)
}
