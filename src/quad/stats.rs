//! What a 3D solve reports: `stats.json` ([`Stats`], and [`RenderStats`]
//! for `wavrad render`), `samples.csv` ([`Samples`]) and the `render.png`
//! of `wavrad solve` (every surface's radiosity as an image panel).

use std::path::Path;

use crate::basis::Basis;
use crate::colour::radiosity_columns;
use crate::hierarchy::{Counters, HierarchicalSolve, RefineParams, Solution};
use crate::io::{fmt_f64, peak_resident_bytes, write_atomic};
use crate::pipeline::{write_sample_rows, WriteError};
use crate::plot::{image_plot, ImagePanel, ImagePlot};

use super::{QuadWorld, Scene};

/// Surfaces `render.png` shows at most.
pub const MAX_PANELS: usize = 36;

/// `stats.json` of a 3D solve: the settings (`max_links` is the cap in
/// force), the work counters, the memory, and the receiver's error where
/// the scene has an exact solution. Written with its keys in sorted order.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Stats {
    pub scene: String,
    pub basis: String,
    pub eps: f64,
    pub max_level: u8,
    /// The oracle's smoothness test (`kernel`, the paper's, unless asked).
    pub oracle: crate::hierarchy::Oracle,
    /// `--max-level auto`'s smallest element (a fraction of the scene's
    /// area); `max_level` is then the deepest level it allows.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_element_area: Option<f64>,
    pub seed: u64,
    pub tol: f64,
    #[serde(flatten)]
    pub work: Counters,
    /// Whether the surfaces were clustered.
    #[serde(serialize_with = "on_off")]
    pub clusters: bool,
    /// The links by the kinds of their receiver and source.
    pub links_by_kind: crate::hierarchy::LinkKinds,
    pub converged: bool,
    pub channels: usize,
    pub max_links: Option<usize>,
    pub budget_cut: bool,
    pub node_bytes: u64,
    pub link_bytes: u64,
    /// The process's peak resident memory when the solve finished.
    pub peak_resident_bytes: Option<u64>,
    /// Relative L1 error of the receiver of `parallel` and `perpendicular`
    /// over the centres of a fixed 251² grid
    /// ([`super::analytic::grid_errors`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub grid_l1_error: Option<f64>,
    /// The same, relative L2.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub grid_l2_error: Option<f64>,
    /// Wall seconds of the error evaluation.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error_seconds: Option<f64>,
    /// Relative L1 error there by the composite rule per finest element
    /// (`--error composite`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub relative_l1_error: Option<f64>,
    /// The basis's best-approximation error there at level L.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub floor_l1_error: Option<f64>,
}

impl Stats {
    /// The stats of `result` of scene `name`, solved with `basis`, `params`,
    /// `tol` and `seed` (the errors are left for the caller).
    pub fn new(
        name: &str,
        basis: &Basis,
        params: &RefineParams,
        tol: f64,
        seed: u64,
        result: &HierarchicalSolve<crate::hierarchy::Square>,
    ) -> Stats {
        let memory = result.memory();
        Stats {
            scene: name.to_string(),
            basis: basis.name().to_string(),
            eps: params.eps,
            max_level: params.max_level,
            oracle: params.oracle,
            min_element_area: None,
            seed,
            tol,
            work: result.counters,
            clusters: params.clusters,
            links_by_kind: crate::hierarchy::LinkKinds::of(&result.links),
            converged: result.converged,
            channels: result.channels.len(),
            max_links: params.max_links,
            budget_cut: result.budget_cut,
            node_bytes: memory.node_bytes,
            link_bytes: memory.link_bytes,
            peak_resident_bytes: peak_resident_bytes(),
            grid_l1_error: None,
            grid_l2_error: None,
            error_seconds: None,
            relative_l1_error: None,
            floor_l1_error: None,
        }
    }

    /// `stats.json`'s text.
    pub fn to_json(&self) -> String {
        sorted_json(self)
    }
}

fn on_off<S: serde::Serializer>(b: &bool, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(if *b { "on" } else { "off" })
}

/// Pretty JSON of `value` with its keys sorted (serde_json's map), and a
/// final newline.
fn sorted_json(value: &impl serde::Serialize) -> String {
    let v = serde_json::to_value(value).expect("stats serialise");
    serde_json::to_string_pretty(&v).expect("stats serialise") + "\n"
}

/// `stats.json` of `wavrad render`: the solve's (without the floor), the
/// view, and the PLY export if any.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RenderStats {
    #[serde(flatten)]
    pub solve: Stats,
    pub width: usize,
    pub height: usize,
    pub spp: usize,
    /// The camera, as `--camera` takes it.
    pub camera: String,
    pub exposure: f64,
    /// `given` or `auto`.
    pub exposure_mode: &'static str,
    pub render_seconds: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ply: Option<PlyStats>,
}

/// The PLY export of `wavrad render --export-ply`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PlyStats {
    pub path: String,
    pub vertices: usize,
    pub faces: usize,
    pub cells_per_leaf: usize,
}

impl RenderStats {
    /// `stats.json`'s text.
    pub fn to_json(&self) -> String {
        sorted_json(self)
    }
}

/// One row of `samples.csv`: a cell centre of a surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    pub surface: usize,
    /// The parameter point (u across, v up).
    pub uv: [f64; 2],
    /// The world point.
    pub x: [f64; 3],
    /// The radiosity per channel (the first `Samples::channels`).
    pub values: [f64; 3],
}

/// The radiosity at the N×N cell centres of every surface, surface by
/// surface, v rows, u across.
#[derive(Debug, Clone)]
pub struct Samples {
    /// N.
    pub per_axis: usize,
    /// Colour channels: 1 (grey) or 3.
    pub channels: usize,
    pub rows: Vec<Sample>,
}

impl Samples {
    /// The samples of the solutions `channels` (one per colour channel) of
    /// `world` at `per_axis` cell centres per axis.
    pub fn new(
        world: &QuadWorld,
        channels: &[Solution<crate::hierarchy::Square>],
        per_axis: usize,
    ) -> Samples {
        let n = per_axis;
        let centre = |i: usize| (i as f64 + 0.5) / n as f64;
        let surfaces = world.scene.quads.len();
        let mut rows = Vec::with_capacity(surfaces * n * n);
        for s in 0..surfaces {
            for j in 0..n {
                for i in 0..n {
                    let uv = [centre(i), centre(j)];
                    let mut values = [0.0; 3];
                    for (v, sol) in values.iter_mut().zip(channels) {
                        *v = sol.eval(s, uv);
                    }
                    rows.push(Sample {
                        surface: s,
                        uv,
                        x: world.point(s, uv),
                        values,
                    });
                }
            }
        }
        Samples {
            per_axis,
            channels: channels.len(),
            rows,
        }
    }

    /// The radiosity columns of a row: the value, or the Rec. 709 luminance
    /// then r, g, b.
    pub fn columns(&self, row: &Sample) -> Vec<f64> {
        radiosity_columns(&row.values[..self.channels])
    }

    /// Writes `samples.csv`: `surface,u,v,x,y,z,radiosity` (colour scenes
    /// add `r,g,b`), surfaces named as in `names`.
    pub fn write_csv(&self, path: &Path, names: &[String]) -> std::io::Result<()> {
        write_sample_rows(
            path,
            &["surface", "u", "v", "x", "y", "z"],
            self.channels,
            self.rows.iter().map(|r| {
                let [u, v] = r.uv;
                let place = vec![u, v, r.x[0], r.x[1], r.x[2]];
                (names[r.surface].as_str(), place, &r.values[..self.channels])
            }),
        )
    }
}

/// `render.png` of `wavrad solve`: one image panel per surface of
/// `scene` (the first [`MAX_PANELS`]), its radiosity at the sample points.
pub fn picture(stats: &Stats, samples: &Samples, scene: &Scene) -> ImagePlot {
    let n = samples.per_axis;
    let mut panels: Vec<ImagePanel> = scene
        .quads
        .iter()
        .zip(samples.rows.chunks(n * n))
        .map(|(q, rows)| {
            let mut values = vec![0.0; n * n];
            for (k, r) in rows.iter().enumerate() {
                let (j, i) = (k / n, k % n);
                // Image row 0 at the top: v = 1.
                values[(n - 1 - j) * n + i] = samples.columns(r)[0];
            }
            ImagePanel {
                label: format!("{} (ρ {}, E {})", q.name, q.reflectance, q.emission),
                width: n,
                height: n,
                values,
            }
        })
        .collect();
    let s = stats;
    let mut subtitle = format!(
        "{} basis, eps {}, L {}: {} links; u across, v up",
        s.basis,
        fmt_f64(s.eps),
        s.max_level,
        s.work.links
    );
    if let Some(e) = s.grid_l1_error {
        subtitle.push_str(&format!("; receiver relative L1 error {e:.3e} (251² grid)"));
    }
    if panels.len() > MAX_PANELS {
        subtitle.push_str(&format!(
            "; first {MAX_PANELS} of {} surfaces (see `wavrad render`)",
            panels.len()
        ));
        panels.truncate(MAX_PANELS);
    }
    ImagePlot {
        title: format!("wavrad solve: {}, radiosity per surface", s.scene),
        subtitle,
        panels,
    }
}

/// Writes `samples.csv`, `render.png` ([`picture`]) and `stats.json` into
/// `dir`: the files of `wavrad solve`.
pub fn write_outputs(
    dir: &Path,
    scene: &Scene,
    stats: &Stats,
    samples: &Samples,
) -> Result<(), WriteError> {
    let names: Vec<String> = scene.quads.iter().map(|q| q.name.clone()).collect();
    samples.write_csv(&dir.join("samples.csv"), &names)?;
    image_plot(&dir.join("render.png"), &picture(stats, samples, scene))?;
    write_atomic(&dir.join("stats.json"), stats.to_json().as_bytes())?;
    Ok(())
}
