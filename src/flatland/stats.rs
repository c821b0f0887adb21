//! What a flatland solve reports: `stats.json` ([`Stats`]), `solution.csv`
//! ([`Samples`]: the radiosity reconstructed from the basis functions at
//! [`POINTS_PER_LEAF`] points per leaf element), `solution.png`, and
//! `links.png` (every top-down link as a rectangle in the (s, t) square of
//! its surface pair, Fig 8).

use std::path::Path;

use super::solver::{FlatlandSolve, Options, Projection};
use super::Scene;
use crate::hierarchy::{Counters, NodeKey, Solution};
use crate::io::write_atomic;
use crate::pipeline::{write_sample_rows, WriteError};
use crate::plot::{line_plot, links_plot, LinePlot, LinkRect, LinksPlot, Series};

/// Points per leaf element in `solution.csv`.
pub const POINTS_PER_LEAF: usize = 64;

/// `stats.json` of a flatland solve: the scene, the options, the work
/// counters, in this order.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Stats {
    pub scene: String,
    #[serde(flatten)]
    pub options: Options,
    #[serde(flatten)]
    pub work: Counters,
    /// Retained coefficients of the bottom-up operator.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub coefficients: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub total_coefficients: Option<usize>,
    pub converged: bool,
}

impl Stats {
    /// The stats of `result`, solved with `options`.
    pub fn new(options: &Options, result: &FlatlandSolve) -> Stats {
        Stats {
            scene: options.name.clone(),
            options: options.clone(),
            work: result.counters,
            coefficients: result.coefficients.map(|x| x.0),
            total_coefficients: result.coefficients.map(|x| x.1),
            converged: result.converged,
        }
    }

    /// `stats.json`'s text.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("stats serialise") + "\n"
    }
}

/// The leaves of `surface`, ordered along the parameter.
pub fn leaves_in_order(sol: &Solution<crate::hierarchy::Interval>, surface: usize) -> Vec<NodeKey> {
    let t = &sol.tree;
    let mut keys: Vec<NodeKey> = t
        .surface_nodes(surface)
        .into_iter()
        .filter(|&id| t.nodes[id as usize].first_child.is_none())
        .map(|id| t.nodes[id as usize].key)
        .collect();
    keys.sort_by(|&a, &b| {
        <crate::hierarchy::Interval as crate::hierarchy::Domain>::param_box(a).0[0]
            .total_cmp(&<crate::hierarchy::Interval as crate::hierarchy::Domain>::param_box(b).0[0])
    });
    keys
}

/// One row of `solution.csv`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    pub segment: usize,
    /// The segment parameter.
    pub s: f64,
    /// The point in the plane.
    pub x: [f64; 2],
    /// The radiosity per channel (the first `Samples::channels`).
    pub values: [f64; 3],
}

/// The radiosity at [`POINTS_PER_LEAF`] points of every leaf element,
/// segment by segment, along the parameter.
#[derive(Debug, Clone)]
pub struct Samples {
    /// Colour channels: 1 (grey) or 3.
    pub channels: usize,
    pub rows: Vec<Sample>,
}

impl Samples {
    /// The samples of the solutions of every channel (they share one tree).
    pub fn new(scene: &Scene, channels: &[Solution<crate::hierarchy::Interval>]) -> Samples {
        let mut rows = Vec::new();
        for (i, seg) in scene.segments.iter().enumerate() {
            for key in leaves_in_order(&channels[0], i) {
                let (lo, w) =
                    <crate::hierarchy::Interval as crate::hierarchy::Domain>::param_box(key);
                for k in 0..POINTS_PER_LEAF {
                    let s = lo[0] + w * (k as f64 + 0.5) / POINTS_PER_LEAF as f64;
                    let mut values = [0.0; 3];
                    for (v, sol) in values.iter_mut().zip(channels) {
                        *v = sol.eval(i, [s, 0.0]);
                    }
                    rows.push(Sample {
                        segment: i,
                        s,
                        x: seg.point(s),
                        values,
                    });
                }
            }
        }
        Samples {
            channels: channels.len(),
            rows,
        }
    }

    /// Writes `segment,s,x,y,radiosity`, or for colour solves
    /// `segment,s,x,y,radiosity,r,g,b` with `radiosity` the Rec. 709 luminance.
    pub fn write_csv(&self, path: &Path, scene: &Scene) -> std::io::Result<()> {
        write_sample_rows(
            path,
            &["segment", "s", "x", "y"],
            self.channels,
            self.rows.iter().map(|r| {
                let name = scene.segments[r.segment].name.as_str();
                (name, vec![r.s, r.x[0], r.x[1]], &r.values[..self.channels])
            }),
        )
    }
}

/// Writes the [`Samples`] of `channels` as `solution.csv` does.
pub fn write_samples_csv(
    path: &Path,
    scene: &Scene,
    channels: &[Solution<crate::hierarchy::Interval>],
) -> std::io::Result<()> {
    Samples::new(scene, channels).write_csv(path, scene)
}

/// The radiosity of each segment as one plot series, named after it: every
/// leaf element's piece is sampled at [`POINTS_PER_LEAF`] points from just
/// inside its left end to just inside its right end, and the pieces are
/// separated by a NaN point, which breaks the drawn curve. The bases are
/// discontinuous between elements, so a jump there shows as a step between
/// two pieces, never as a line drawn across it.
pub fn solution_series(scene: &Scene, sol: &Solution<crate::hierarchy::Interval>) -> Vec<Series> {
    scene
        .segments
        .iter()
        .enumerate()
        .map(|(i, seg)| {
            let mut pts = Vec::new();
            for key in leaves_in_order(sol, i) {
                if !pts.is_empty() {
                    pts.push((f64::NAN, f64::NAN));
                }
                let (lo, w) =
                    <crate::hierarchy::Interval as crate::hierarchy::Domain>::param_box(key);
                let inset = 1e-9;
                for k in 0..POINTS_PER_LEAF {
                    let f = k as f64 / (POINTS_PER_LEAF - 1) as f64;
                    let s = lo[0] + w * (inset + (1.0 - 2.0 * inset) * f);
                    pts.push((s, sol.eval(i, [s, 0.0])));
                }
            }
            Series::new(seg.name.clone(), pts, false)
        })
        .collect()
}

/// Link rectangles of a top-down solve, and the surface pairs to show
/// (at most 16, those with the most links, in (receiver, source) order).
pub fn link_rects(r: &FlatlandSolve) -> (Vec<LinkRect>, Vec<(usize, usize)>) {
    let rects: Vec<LinkRect> = r
        .links
        .iter()
        .map(|l| {
            let (a, w) =
                <crate::hierarchy::Interval as crate::hierarchy::Domain>::param_box(l.recv);
            let (b, v) = <crate::hierarchy::Interval as crate::hierarchy::Domain>::param_box(l.src);
            LinkRect {
                recv: l.recv.surface(),
                src: l.src.surface(),
                s0: a[0],
                s1: a[0] + w,
                t0: b[0],
                t1: b[0] + v,
            }
        })
        .collect();
    let mut counts: std::collections::BTreeMap<(usize, usize), usize> = Default::default();
    for l in &rects {
        *counts.entry((l.recv, l.src)).or_default() += 1;
    }
    let mut pairs: Vec<((usize, usize), usize)> = counts.into_iter().collect();
    pairs.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    let mut chosen: Vec<(usize, usize)> = pairs.into_iter().take(16).map(|p| p.0).collect();
    chosen.sort();
    (rects, chosen)
}

/// Writes `solution.csv` (the [`Samples`] of `result`), `stats.json`,
/// `solution.png` and (top-down) `links.png` into `dir`: the files of
/// `wavrad flatland solve`.
pub fn write_outputs(
    dir: &Path,
    scene: &Scene,
    config: &Options,
    r: &FlatlandSolve,
    stats: &Stats,
) -> Result<(), WriteError> {
    Samples::new(scene, &r.channels).write_csv(&dir.join("solution.csv"), scene)?;
    write_atomic(&dir.join("stats.json"), stats.to_json().as_bytes())?;
    let c = &r.counters;
    line_plot(
        &dir.join("solution.png"),
        &LinePlot {
            title: format!(
                "Radiosity along each segment ({}, {}, eps = {:e}, L = {})",
                config.basis.name(),
                config.projection.name(),
                config.eps,
                config.max_level
            ),
            x_label: "segment parameter s".into(),
            y_label: "radiosity B".into(),
            series: solution_series(scene, &r.solution),
            notes: vec![format!("{} links, {} leaves", c.links, c.leaves)],
            ..LinePlot::default()
        },
    )?;
    if config.projection == Projection::TopDown && !r.links.is_empty() {
        let (links, pairs) = link_rects(r);
        links_plot(
            &dir.join("links.png"),
            &LinksPlot {
                title: format!(
                    "Top-down links ({}, eps = {:e})",
                    config.basis.name(),
                    config.eps
                ),
                subtitle:
                    "each link is a rectangle in the (s, t) square of its receiver ← source pair"
                        .into(),
                surfaces: scene.segments.iter().map(|s| s.name.clone()).collect(),
                pairs,
                links,
            },
        )?;
    }
    Ok(())
}
