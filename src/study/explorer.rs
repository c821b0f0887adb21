//! The interactive matrix explorer of the notebook: `explorer.html` (plain
//! JS and canvas, no network), its data `explorer_data.js` (a script that
//! sets `window.WAVRAD_EXPLORER`: `fetch()` of file:// is blocked in
//! browsers) and `explorer.csv` (basis, pair, n, eps, count, relative_error).
//!
//! For each basis, pair and n, the non-standard transform of the pair's
//! finest-level kernel (study::sparsity::pair_matrices) is thresholded at
//! every slider step: a coefficient survives when |c| > eps·max|c| (the
//! bottom-up eps of DESIGN.md), and the survivors are transformed back
//! (PyramidDown) to the n·M × n·M kernel K̂, whose relative Frobenius error
//! ‖K − K̂‖_F / ‖K‖_F is written beside the count.
//!
//! The data file holds each tableau's values as little-endian f32 in base64
//! (for display and hover) and, per coefficient, how many slider steps it
//! survives (one character, `'0' + k`), decided here in f64 with the same
//! comparison as [`significant_count`]: the page draws exactly the
//! coefficients wavrad counted, and says so if it does not.

use std::path::Path;

use ndarray::Array2;

use super::notebook::PageLink;
use super::scenes::PARALLEL_JSON;
use super::sparsity::pair_matrices;
use crate::basis::Basis;
use crate::flatland::{Scene, Visibility};
use crate::io::{fmt_f64, write_atomic, write_csv_atomic};
use crate::transform::{nonstandard_down, significant_count, CoeffKind};

/// The room of the corner pair (also `flatland_scenes/room.json`).
pub use super::scenes::ROOM_JSON;

/// The page, copied verbatim beside its data.
pub const EXPLORER_HTML: &str = include_str!("explorer.html");

/// The bases the explorer offers.
pub const EXPLORER_BASES: [&str; 5] = ["haar", "m2", "m3", "f2", "f3"];

/// The slider's eps values, ascending: 1e-6, 2e-6, 5e-6, 1e-5, …, 0.5, 1.
pub fn explorer_eps() -> Vec<f64> {
    let mut v = Vec::new();
    for d in (1..=6).rev() {
        for m in [1, 2, 5] {
            v.push(format!("{m}e-{d}").parse().expect("a decimal literal"));
        }
    }
    v.push(1.0);
    v
}

/// A segment pair of the explorer: its name, a description and the scene.
#[derive(Debug, Clone)]
pub struct ExplorerPair {
    pub name: &'static str,
    pub description: String,
    pub scene: Scene,
    pub receiver: usize,
    pub source: usize,
}

/// `parallel` (parallel.json 0 × 1) and `corner` (room.json's bottom wall ×
/// right wall, which meet at a corner).
pub fn explorer_pairs() -> anyhow::Result<Vec<ExplorerPair>> {
    let parallel = Scene::from_json_str(PARALLEL_JSON, "flatland_scenes/parallel.json")?;
    let room = Scene::from_json_str(ROOM_JSON, "flatland_scenes/room.json")?;
    let (bottom, right) = corner_pair(&room)?;
    Ok(vec![
        ExplorerPair {
            name: "parallel",
            description:
                "flatland_scenes/parallel.json: receiver (0) × emitter (1), facing at distance 1"
                    .into(),
            scene: parallel,
            receiver: 0,
            source: 1,
        },
        ExplorerPair {
            name: "corner",
            description: format!(
                "flatland_scenes/room.json: {} ({bottom}) × {} ({right}), meeting at a corner",
                room.segments[bottom].name, room.segments[right].name
            ),
            scene: room,
            receiver: bottom,
            source: right,
        },
    ])
}

/// The room's bottom wall (`bottom`, or `floor` as room.json calls it) and
/// its `right` wall.
pub fn corner_pair(room: &Scene) -> anyhow::Result<(usize, usize)> {
    let bottom = room
        .index_of("bottom")
        .or_else(|| room.index_of("floor"))
        .ok_or_else(|| anyhow::anyhow!("room.json has no segment `bottom` or `floor`"))?;
    let right = room
        .index_of("right")
        .ok_or_else(|| anyhow::anyhow!("room.json has no segment `right`"))?;
    Ok((bottom, right))
}

/// One basis × pair × n of the explorer.
#[derive(Debug, Clone)]
pub struct ExplorerDataset {
    pub basis: String,
    pub pair: String,
    pub n: usize,
    pub m: usize,
    /// The non-standard tableau, (n·M)².
    pub tableau: Array2<f64>,
    pub max: f64,
    /// Per slider step (ascending eps): survivors and relative kernel error.
    pub count: Vec<usize>,
    pub error: Vec<f64>,
}

/// ‖a − b‖_F / ‖a‖_F.
fn relative_frobenius(a: &Array2<f64>, b: &Array2<f64>) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for (x, y) in a.iter().zip(b.iter()) {
        num += (x - y) * (x - y);
        den += x * x;
    }
    if den == 0.0 {
        0.0
    } else {
        (num / den).sqrt()
    }
}

/// The explorer's numbers for one basis, pair and n.
pub fn explorer_dataset(
    pair: &ExplorerPair,
    basis: &Basis,
    n: usize,
    eps: &[f64],
) -> ExplorerDataset {
    let pm = pair_matrices(
        &pair.scene,
        basis,
        pair.receiver,
        pair.source,
        n,
        &Visibility::default(),
    );
    let coeffs = pm.wavelet.as_slice().expect("standard layout");
    let max = coeffs.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let mut count = Vec::with_capacity(eps.len());
    let mut error = Vec::with_capacity(eps.len());
    for &e in eps {
        count.push(significant_count(coeffs, e));
        let cut = e * max;
        let mut kept = pm.wavelet.clone();
        kept.mapv_inplace(|x| if x.abs() > cut { x } else { 0.0 });
        nonstandard_down(basis, CoeffKind::Dual, &mut kept);
        error.push(relative_frobenius(&pm.kernel, &kept));
    }
    ExplorerDataset {
        basis: basis.name().to_string(),
        pair: pair.name.to_string(),
        n,
        m: basis.m(),
        tableau: pm.wavelet,
        max,
        count,
        error,
    }
}

const B64: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/// Standard base64 with padding.
pub fn base64(bytes: &[u8]) -> String {
    let mut s = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let v = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        for k in 0..4 {
            if k <= chunk.len() {
                s.push(B64[(v >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

/// How many of the ascending `eps` keep `x`: `|x| > eps·max`.
fn keep_code(x: f64, max: f64, eps: &[f64]) -> u8 {
    eps.iter().take_while(|&&e| x.abs() > e * max).count() as u8
}

impl ExplorerDataset {
    /// The dataset as the page reads it.
    fn to_json(&self, eps: &[f64]) -> serde_json::Value {
        let mut bytes = Vec::with_capacity(4 * self.tableau.len());
        let mut keep = String::with_capacity(self.tableau.len());
        for &x in self.tableau.iter() {
            bytes.extend_from_slice(&(x as f32).to_le_bytes());
            keep.push((b'0' + keep_code(x, self.max, eps)) as char);
        }
        serde_json::json!({
            "basis": self.basis,
            "pair": self.pair,
            "n": self.n,
            "m": self.m,
            "size": self.tableau.nrows(),
            "max": self.max,
            "count": self.count,
            "error": self.error,
            "values": base64(&bytes),
            "keep": keep,
        })
    }
}

/// What [`write_explorer`] wrote.
#[derive(Debug, Clone)]
pub struct ExplorerSummary {
    pub datasets: usize,
    pub rows: usize,
    /// (basis, pair, n, count, error) at eps = 1e-3, for the caption.
    pub at_1e3: Vec<(String, String, usize, usize, f64)>,
}

/// Writes explorer.html, explorer_data.js and explorer.csv into `out` for
/// every explorer basis, both pairs and each n in `ns`.
pub fn write_explorer(out: &Path, ns: &[usize]) -> anyhow::Result<ExplorerSummary> {
    let eps = explorer_eps();
    let pairs = explorer_pairs()?;
    let mut json = Vec::new();
    let mut rows = Vec::new();
    let mut at_1e3 = Vec::new();
    for &n in ns {
        for pair in &pairs {
            for name in EXPLORER_BASES {
                let basis = Basis::from_name(name)?;
                let ds = explorer_dataset(pair, &basis, n, &eps);
                for (k, &e) in eps.iter().enumerate() {
                    rows.push(vec![
                        ds.basis.clone(),
                        ds.pair.clone(),
                        n.to_string(),
                        fmt_f64(e),
                        ds.count[k].to_string(),
                        fmt_f64(ds.error[k]),
                    ]);
                    if e == 1e-3 {
                        at_1e3.push((
                            ds.basis.clone(),
                            ds.pair.clone(),
                            n,
                            ds.count[k],
                            ds.error[k],
                        ));
                    }
                }
                json.push(ds.to_json(&eps));
            }
        }
    }
    let data = serde_json::json!({
        "eps": eps,
        "pairs": pairs.iter().map(|p| (p.name, p.description.clone())).collect::<std::collections::BTreeMap<_, _>>(),
        "about": "Data: explorer.csv (basis, pair, n, eps, count, relative_error), written by `wavrad figures` beside this page.",
        "datasets": json,
    });
    let js = format!(
        "// Written by `wavrad figures` for explorer.html: the non-standard tableaux, their survivors per eps step and the kernel errors.\nwindow.WAVRAD_EXPLORER = {};\n",
        serde_json::to_string(&data)?
    );
    write_atomic(&out.join("explorer_data.js"), js.as_bytes())?;
    write_csv_atomic(
        &out.join("explorer.csv"),
        Some(&["basis", "pair", "n", "eps", "count", "relative_error"]),
        rows.clone(),
    )?;
    write_atomic(&out.join("explorer.html"), EXPLORER_HTML.as_bytes())?;
    Ok(ExplorerSummary {
        datasets: ns.len() * pairs.len() * EXPLORER_BASES.len(),
        rows: rows.len(),
        at_1e3,
    })
}

/// The link near the top of index.html.
pub fn notebook_link(s: &ExplorerSummary) -> PageLink {
    let mut ns: Vec<usize> = s.at_1e3.iter().map(|r| r.2).collect();
    ns.dedup();
    let ns: Vec<String> = ns.iter().map(|n| n.to_string()).collect();
    PageLink {
        href: "explorer.html".into(),
        text: "Interactive matrix explorer".into(),
        note: format!(
            "the non-standard tableaux of {} bases (haar, m2, m3, f2, f3) for the parallel and the corner pair \
             at n = {}; an eps slider shows the surviving coefficients, their count and the error of the kernel \
             rebuilt from them (explorer.csv, {} rows); hover over a dot to name it",
            EXPLORER_BASES.len(),
            ns.join(" and "),
            s.rows
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc_4648_examples() {
        for (i, o) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(i.as_bytes()), o);
        }
    }

    #[test]
    fn eps_steps_and_keep_codes() {
        let eps = explorer_eps();
        assert_eq!(eps.len(), 19);
        assert_eq!(eps[0], 1e-6);
        assert_eq!(eps[9], 1e-3);
        assert_eq!(eps[18], 1.0);
        assert!(eps.windows(2).all(|w| w[0] < w[1]));
        // Kept at step k iff code > k, the same comparison as significant_count.
        let xs = [1.0, -0.5, 0.2, 1e-3, 1.0000001e-3, 0.0, -3e-7];
        for (k, &e) in eps.iter().enumerate() {
            let by_code = xs
                .iter()
                .filter(|&&x| keep_code(x, 1.0, &eps) as usize > k)
                .count();
            assert_eq!(by_code, significant_count(&xs, e), "eps {e}");
        }
    }

    #[test]
    fn corner_pair_is_bottom_and_right_of_the_room() {
        let pairs = explorer_pairs().unwrap();
        let c = &pairs[1];
        assert_eq!(c.name, "corner");
        let (r, s) = (&c.scene.segments[c.receiver], &c.scene.segments[c.source]);
        // They share an end point: the corner.
        assert!(r.to == s.from || r.from == s.to || r.to == s.to || r.from == s.from);
    }

    #[test]
    fn counts_and_errors_at_the_ends_of_the_slider() {
        let pairs = explorer_pairs().unwrap();
        let eps = explorer_eps();
        for name in ["haar", "f2"] {
            let basis = Basis::from_name(name).unwrap();
            let ds = explorer_dataset(&pairs[1], &basis, 8, &eps);
            assert_eq!(ds.count[18], 0, "{name}: nothing survives eps = 1");
            assert!((ds.error[18] - 1.0).abs() < 1e-12);
            assert!(ds.count.windows(2).all(|w| w[0] >= w[1]));
            assert!(
                ds.error[0] < 1e-4,
                "{name}: error at eps = 1e-6: {}",
                ds.error[0]
            );
            // Haar is orthonormal: the error is the dropped coefficients' norm.
            if name == "haar" {
                let total: f64 = ds.tableau.iter().map(|x| x * x).sum();
                let cut = 1e-3 * ds.max;
                let dropped: f64 = ds
                    .tableau
                    .iter()
                    .filter(|x| x.abs() <= cut)
                    .map(|x| x * x)
                    .sum();
                assert!((ds.error[9] - (dropped / total).sqrt()).abs() < 1e-12);
            }
        }
    }
}
