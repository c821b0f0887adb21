//! The flatland scene and segment pair of a command line (`--scene`,
//! `--pair`), read with one-line errors.

use std::path::Path;

use wavrad::flatland::Scene;

use super::input_error;

/// Loads a scene, turning every scene error into an input error.
pub fn load_scene(path: &Path) -> anyhow::Result<Scene> {
    Scene::load(path).map_err(|e| input_error(e.to_string()))
}

/// Parses `--pair I,J` against a scene of `count` segments.
pub fn parse_pair(s: &str, count: usize) -> anyhow::Result<(usize, usize)> {
    let bad = || {
        input_error(format!(
            "--pair `{s}`: expected two 0-based segment indices `I,J`"
        ))
    };
    let (i, j) = s.split_once(',').ok_or_else(bad)?;
    let i: usize = i.trim().parse().map_err(|_| bad())?;
    let j: usize = j.trim().parse().map_err(|_| bad())?;
    for k in [i, j] {
        if k >= count {
            return Err(input_error(format!(
                "--pair {s}: segment index {k} is out of range (the scene has {count} segments, 0..{})",
                count - 1
            )));
        }
    }
    if i == j {
        return Err(input_error(format!(
            "--pair {s}: receiver and source must be different segments"
        )));
    }
    Ok((i, j))
}
