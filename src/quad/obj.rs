//! Wavefront OBJ/MTL import (through `tobj`): a mesh of triangles and
//! quadrilaterals becomes a [`Scene`].
//!
//! * **Quadrilaterals** (`f` with 4 vertices) are used as they are: corners
//!   in the file's order, which OBJ defines as counter-clockwise seen from
//!   the front, the same convention as the JSON scenes (front normal
//!   `(c1−c0)×(c3−c0)`, see [`super::geom::QuadGeom`]).
//! * **Triangles** become *degenerate quadrilaterals*: for the triangle
//!   p q r (counter-clockwise) whose longest edge is p→q, the quad is
//!   `[q, r, p, m]` with `m = (p + q)/2`, the midpoint of that edge. The
//!   quad covers exactly the triangle (same area, same front normal),
//!   every corner is distinct, and its one straight corner is corner 3, so
//!   the bilinear map is regular everywhere except that its Jacobian
//!   vanishes at that single point (a repeated vertex instead would make it
//!   vanish along a whole edge). The scene validation accepts exactly this
//!   kind of straight corner (not at corner 0, whose edges give the normal).
//!   Splitting the longest edge keeps the parameter map as even as possible.
//! * **Materials**: the MTL's `Kd` is the reflectance and `Ke` the emission
//!   (0 when absent), each an `[r, g, b]` triple, read as one grey number
//!   when its three components are equal. Every face needs a material
//!   (`usemtl`) whose `Kd` is given.
//! * **Names**: a face is named after its object or group (`o`/`g`); when
//!   that object has several faces, `name.j` with j its index within it
//!   (from 0, in file order).
//! * Points (`p`) and polylines (`l`) are ignored; normals and texture
//!   coordinates are not used.
//!
//! **Errors** (one line each): faces with fewer than 3 or more than 4
//! vertices, vertex indices out of range, degenerate (zero-area),
//! non-planar or non-convex faces, and material problems name the OBJ
//! file, the line and the face number: `room.obj:17: face 3: …`, where
//! face k is the file's k-th `f` line, counting from 1. MTL problems name
//! the MTL file and its line.

use std::cell::RefCell;
use std::collections::HashMap;
use std::io::Cursor;
use std::path::{Path, PathBuf};

use crate::colour::Colour;

use super::geom::{add, cross, norm, polygon_diameter, scale, sub, V3};
use super::scene::{Quad, Scene};
pub use crate::scene_error::ObjError;
use crate::scene_error::QuadField;

/// One `f` line (or an `l` line with ≥ 3 vertices, which tobj reads as a
/// face too): where it is and what it refers to.
#[derive(Debug, Clone)]
struct FaceLine {
    line: usize,
    /// 1-based number among the `f` lines (0 for `l` lines).
    number: usize,
    polyline: bool,
    /// The `usemtl` name in force, if any.
    material: Option<String>,
}

fn face_error(file: &str, f: &FaceLine, message: impl std::fmt::Display) -> ObjError {
    ObjError::Line {
        file: file.to_string(),
        line: f.line,
        message: format!("face {}: {message}", f.number),
    }
}

/// Checks one vertex reference `v[/vt[/vn]]` against the counts so far.
fn check_reference(token: &str, counts: [usize; 3]) -> Result<(), String> {
    let kinds = ["vertex", "texture coordinate", "normal"];
    let parts: Vec<&str> = token.split('/').collect();
    if parts.len() > 3 || parts[0].is_empty() {
        return Err(format!("cannot read vertex reference `{token}`"));
    }
    for (k, part) in parts.iter().enumerate() {
        if part.is_empty() {
            continue;
        }
        let x: isize = part
            .parse()
            .map_err(|_| format!("cannot read vertex reference `{token}`"))?;
        let n = counts[k] as isize;
        let ok = if x > 0 { x <= n } else { x < 0 && n + x >= 0 };
        if !ok {
            return Err(format!(
                "{} index {x} out of range ({} defined above this line)",
                kinds[k], counts[k]
            ));
        }
    }
    Ok(())
}

/// The face lines of the OBJ text, checked for what tobj would reject
/// without saying where (bad numbers and indices), and the `mtllib` names.
fn scan_obj(text: &str, file: &str) -> Result<Vec<FaceLine>, ObjError> {
    let mut faces = Vec::new();
    let mut counts = [0usize; 3];
    let mut material: Option<String> = None;
    let mut number = 0;
    let at = |line: usize, message: String| ObjError::Line {
        file: file.to_string(),
        line,
        message,
    };
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let mut words = raw.split_whitespace();
        let Some(key) = words.next() else { continue };
        match key {
            "v" | "vt" | "vn" => {
                let need = if key == "vt" { 2 } else { 3 };
                let ok = words
                    .take(need)
                    .filter(|w| w.parse::<f64>().is_ok())
                    .count()
                    == need;
                if !ok {
                    return Err(at(line, format!("`{key}` needs {need} numbers")));
                }
                counts[match key {
                    "v" => 0,
                    "vt" => 1,
                    _ => 2,
                }] += 1;
            }
            "f" | "l" => {
                let refs: Vec<&str> = words.collect();
                let face = FaceLine {
                    line,
                    number: if key == "f" { number + 1 } else { 0 },
                    polyline: key == "l",
                    material: material.clone(),
                };
                if key == "f" {
                    number += 1;
                    if refs.len() < 3 {
                        return Err(face_error(
                            file,
                            &face,
                            format!("{} vertices; a face needs 3 or 4", refs.len()),
                        ));
                    }
                    if refs.len() > 4 {
                        return Err(face_error(
                            file,
                            &face,
                            format!(
                                "{} vertices; only triangles and quadrilaterals are supported \
                                 (split the polygon)",
                                refs.len()
                            ),
                        ));
                    }
                }
                // tobj reads `l` lines of 3 or more vertices as faces too.
                if refs.len() >= 3 {
                    for r in &refs {
                        check_reference(r, counts).map_err(|m| {
                            if face.polyline {
                                at(line, m)
                            } else {
                                face_error(file, &face, m)
                            }
                        })?;
                    }
                    faces.push(face);
                }
            }
            "usemtl" | "mtllib" => {
                // The rest of the line (names may hold spaces).
                let name = raw
                    .trim_start()
                    .split_once(char::is_whitespace)
                    .map(|x| x.1.trim())
                    .unwrap_or("");
                if name.is_empty() {
                    let what = if key == "usemtl" {
                        "a material name"
                    } else {
                        "a file name"
                    };
                    return Err(at(line, format!("`{key}` without {what}")));
                }
                if key == "usemtl" {
                    material = Some(name.to_string());
                }
            }
            _ => {}
        }
    }
    Ok(faces)
}

/// Checks the MTL lines tobj would mis-read (colour keys need three
/// numbers; tobj panics on fewer).
fn scan_mtl(text: &str, file: &str) -> Result<(), ObjError> {
    for (i, raw) in text.lines().enumerate() {
        let mut words = raw.split_whitespace();
        let Some(key) = words.next() else { continue };
        let bad = match key {
            "Ka" | "Kd" | "Ks" | "Ke" => {
                words.take(3).filter(|w| w.parse::<f64>().is_ok()).count() != 3
            }
            "Ns" | "Ni" | "d" => words.next().and_then(|w| w.parse::<f64>().ok()).is_none(),
            "illum" => words.next().and_then(|w| w.parse::<u8>().ok()).is_none(),
            "newmtl" => raw.trim().len() <= "newmtl".len(),
            _ => false,
        };
        if bad {
            let want = match key {
                "newmtl" => "a material name",
                "illum" => "an integer 0..=255",
                "Ns" | "Ni" | "d" => "a number",
                _ => "three numbers (r g b)",
            };
            return Err(ObjError::Line {
                file: file.to_string(),
                line: i + 1,
                message: format!("`{key}` needs {want}"),
            });
        }
    }
    Ok(())
}

/// An `[r, g, b]` triple as a colour: one grey number when all three agree.
fn colour(c: [f64; 3]) -> Colour {
    if c[0] == c[1] && c[1] == c[2] {
        Colour::Grey(c[0])
    } else {
        Colour::Rgb(c)
    }
}

fn parse3(s: &str) -> Option<[f64; 3]> {
    let v: Vec<f64> = s
        .split_whitespace()
        .take(3)
        .map(|w| w.parse::<f64>())
        .collect::<Result<_, _>>()
        .ok()?;
    (v.len() == 3).then(|| [v[0], v[1], v[2]])
}

/// The corners of a triangle p q r (counter-clockwise) as a degenerate
/// quadrilateral: `[q, r, p, m]`, m the midpoint of the longest edge p→q.
pub fn triangle_corners(t: [V3; 3]) -> [V3; 4] {
    let len = |i: usize| norm(sub(t[(i + 1) % 3], t[i]));
    let i = (0..3)
        .max_by(|&a, &b| len(a).total_cmp(&len(b)))
        .unwrap_or(0);
    let (p, q, r) = (t[i], t[(i + 1) % 3], t[(i + 2) % 3]);
    [q, r, p, scale(add(p, q), 0.5)]
}

/// Reads an OBJ file (and the MTL libraries it names, relative to its
/// directory) as a scene.
pub fn load(path: impl AsRef<Path>) -> Result<Scene, ObjError> {
    let path = path.as_ref();
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| ObjError::Io {
        file: file.clone(),
        message: e.to_string(),
    })?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    parse(&text, &file, &dir)
}

/// Parses OBJ text; `file` names it in errors and MTL libraries are read
/// relative to `dir`.
pub fn parse(text: &str, file: &str, dir: &Path) -> Result<Scene, ObjError> {
    let lines = scan_obj(text, file)?;
    let mtl_error: RefCell<Option<ObjError>> = RefCell::new(None);
    let options = tobj::LoadOptions {
        single_index: true,
        triangulate: false,
        ignore_points: true,
        ignore_lines: true,
    };
    // Tabs separate words as spaces do (`usemtl<TAB>name`); tobj is given
    // the text with them made spaces (line numbers are unchanged).
    let spaced = text.replace('\t', " ");
    let loaded = tobj::load_obj_buf(&mut Cursor::new(spaced.as_bytes()), &options, |p| {
        let full: PathBuf = dir.join(p);
        let name = full.display().to_string();
        let record = |e: ObjError| {
            mtl_error.borrow_mut().get_or_insert(e);
        };
        let mtl = match std::fs::read_to_string(&full) {
            Ok(t) => t,
            Err(e) => {
                record(ObjError::Io {
                    file: name,
                    message: e.to_string(),
                });
                return Err(tobj::LoadError::OpenFileFailed);
            }
        };
        if let Err(e) = scan_mtl(&mtl, &name) {
            record(e);
            return Err(tobj::LoadError::MaterialParseError);
        }
        tobj::load_mtl_buf(&mut Cursor::new(mtl.replace('\t', " ").as_bytes())).inspect_err(|e| {
            record(ObjError::File {
                file: name.clone(),
                message: format!("cannot read material library: {e}"),
            })
        })
    });
    if let Some(e) = mtl_error.into_inner() {
        return Err(e);
    }
    let (models, materials) = loaded.map_err(|e| ObjError::File {
        file: file.to_string(),
        message: format!("cannot read OBJ: {e}"),
    })?;
    let materials = materials.map_err(|e| ObjError::File {
        file: file.to_string(),
        message: format!("cannot read material library: {e}"),
    })?;

    // tobj keeps the faces in file order (models split at `o`, `g` and
    // `usemtl`), so the k-th face read is the k-th face line scanned.
    let total: usize = models.iter().map(|m| face_count(&m.mesh)).sum();
    if total != lines.len() {
        return Err(ObjError::File {
            file: file.to_string(),
            message: format!(
                "read {total} faces but the file has {} face lines",
                lines.len()
            ),
        });
    }
    // Faces (not polylines) per object name, for naming.
    let mut per_name: HashMap<&str, usize> = HashMap::new();
    let mut k = 0;
    for m in &models {
        for _ in 0..face_count(&m.mesh) {
            if !lines[k].polyline {
                *per_name.entry(m.name.as_str()).or_default() += 1;
            }
            k += 1;
        }
    }
    let mut seen: HashMap<&str, usize> = HashMap::new();
    let mut quads = Vec::new();
    let mut next = 0;
    for m in &models {
        let mesh = &m.mesh;
        let mut start = 0;
        for arity in face_arities(mesh) {
            let f = &lines[next];
            next += 1;
            let idx = &mesh.indices[start..start + arity];
            start += arity;
            if f.polyline {
                continue;
            }
            let j = seen.entry(m.name.as_str()).or_default();
            let name = if per_name[m.name.as_str()] == 1 {
                m.name.clone()
            } else {
                format!("{}.{j}", m.name)
            };
            *j += 1;
            let p = |k: usize| {
                let i = idx[k] as usize * 3;
                [
                    mesh.positions[i],
                    mesh.positions[i + 1],
                    mesh.positions[i + 2],
                ]
            };
            let corners = if arity == 3 {
                let t = [p(0), p(1), p(2)];
                let area = 0.5 * norm(cross(sub(t[1], t[0]), sub(t[2], t[0])));
                let d = polygon_diameter(&t);
                // (A non-finite coordinate falls through to Quad::new, which says so.)
                if area <= 1e-12 * d * d {
                    return Err(face_error(file, f, "degenerate triangle (zero area)"));
                }
                triangle_corners(t)
            } else {
                [p(0), p(1), p(2), p(3)]
            };
            let mat = match mesh.material_id.and_then(|i| materials.get(i)) {
                Some(mat) => mat,
                None => {
                    let why = match &f.material {
                        None => "no material (no `usemtl` before it)".to_string(),
                        Some(n) => format!("material `{n}` is not in any material library"),
                    };
                    return Err(face_error(file, f, why));
                }
            };
            let Some(kd) = mat.diffuse else {
                return Err(face_error(
                    file,
                    f,
                    format!("material `{}` has no `Kd` (reflectance)", mat.name),
                ));
            };
            let ke = mat
                .emissive
                .or_else(|| mat.unknown_param.get("Ke").and_then(|s| parse3(s)))
                .unwrap_or([0.0; 3]);
            let quad = Quad::new(&name, corners, colour(ke), colour(kd)).map_err(|e| {
                // Quad::new names the JSON field; say what it is in OBJ terms.
                let field = match e.field {
                    QuadField::Corners => "vertices".to_string(),
                    QuadField::Reflectance => format!("material `{}` Kd", mat.name),
                    QuadField::Emission => format!("material `{}` Ke", mat.name),
                };
                face_error(
                    file,
                    f,
                    format!("quad `{}`: {field}: {}", e.name, e.problem),
                )
            })?;
            quads.push(quad);
        }
    }
    if quads.is_empty() {
        return Err(ObjError::File {
            file: file.to_string(),
            message: "no faces".into(),
        });
    }
    Ok(Scene { quads })
}

fn face_count(mesh: &tobj::Mesh) -> usize {
    if mesh.face_arities.is_empty() {
        mesh.indices.len() / 3
    } else {
        mesh.face_arities.len()
    }
}

fn face_arities(mesh: &tobj::Mesh) -> Vec<usize> {
    if mesh.face_arities.is_empty() {
        vec![3; mesh.indices.len() / 3]
    } else {
        mesh.face_arities.iter().map(|&a| a as usize).collect()
    }
}
