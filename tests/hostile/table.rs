//! What the hostile table is made of: its cases, its directory, the valid
//! scenes the bad ones are made from, and how a case is run and checked.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Output;

use super::common::bin;

/// Every file below `dir` with its bytes (hidden ones too).
pub fn snapshot(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        if let Ok(rd) = std::fs::read_dir(&d) {
            for e in rd.flatten() {
                let p = e.path();
                if p.is_dir() {
                    stack.push(p);
                } else {
                    let rel = p.strip_prefix(dir).unwrap().display().to_string();
                    out.insert(rel, std::fs::read(&p).unwrap());
                }
            }
        }
    }
    out
}

pub fn run(args: &[String]) -> Output {
    bin().args(args).output().unwrap()
}

pub const FLAT_GOOD: &str = r#"{
  "segments": [
    {"name": "a", "from": [0, 0], "to": [1, 0], "emission": 0, "reflectance": 0.5},
    {"name": "b", "from": [1, 1], "to": [0, 1], "emission": 1, "reflectance": 0}
  ]
}"#;

/// The closed 1×1 flatland room, counter-clockwise, reflectance `rho`.
pub fn flat_room(rho: f64, light: f64) -> String {
    let p = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    let segs: Vec<String> = (0..4)
        .map(|i| {
            format!(
                r#"{{"name": "s{i}", "from": {:?}, "to": {:?}, "emission": {}, "reflectance": {rho}}}"#,
                p[i],
                p[(i + 1) % 4],
                if i == 2 { light } else { 0.0 }
            )
        })
        .collect();
    format!("{{\"segments\": [\n{}\n]}}", segs.join(",\n"))
}

/// The built-in cube as JSON (from `wavrad scene export`), scaled by `s`,
/// with every reflectance set to `rho` when given.
pub fn cube_json(dir: &Path, s: f64, rho: Option<f64>) -> String {
    let f = dir.join("cube-export.json");
    let o = run(&[
        "--quiet".into(),
        "scene".into(),
        "export".into(),
        "cube".into(),
        "--out".into(),
        f.display().to_string(),
    ]);
    assert!(o.status.success());
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&f).unwrap()).unwrap();
    for q in v["quads"].as_array_mut().unwrap() {
        let corners = q["corners"].as_array_mut().unwrap();
        for c in corners {
            for x in c.as_array_mut().unwrap() {
                *x = serde_json::json!(x.as_f64().unwrap() * s);
            }
        }
        if let Some(r) = rho {
            q["reflectance"] = serde_json::json!(r);
        }
    }
    serde_json::to_string_pretty(&v).unwrap()
}

pub struct Case {
    pub name: String,
    pub args: Vec<String>,
    /// Each must appear in the one line of stderr.
    pub needles: Vec<String>,
}

pub fn case(name: &str, args: &[&str], needles: &[&str]) -> Case {
    Case {
        name: name.into(),
        args: args.iter().map(|s| s.to_string()).collect(),
        needles: needles.iter().map(|s| s.to_string()).collect(),
    }
}

/// The table's directory, the real output directory no case may touch,
/// and the files the option cases name.
pub struct Table {
    pub dir: PathBuf,
    pub out: String,
    /// A valid flatland scene.
    pub flat_ok: String,
    /// A file where a directory is expected.
    pub a_file: String,
}

impl Table {
    /// `DIR/f` as text.
    pub fn path(&self, f: &str) -> String {
        self.dir.join(f).display().to_string()
    }

    /// Writes `DIR/f` and returns its path.
    pub fn write(&self, f: &str, text: &str) -> String {
        std::fs::write(self.dir.join(f), text).unwrap();
        self.path(f)
    }
}
