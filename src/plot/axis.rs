//! Plot axes for [`super::line_plot`] and [`super::panel_grid_plot`]: one
//! small [`Axis`] type that maps values with plotters' own coordinates
//! (`RangedCoordf64`, or `LogCoord` for a base-10 logarithmic axis) and
//! chooses its own ticks and labels.
//!
//! On a log axis spanning three or more whole decades the major ticks are
//! the decades (every k-th when there are many), with light minor grid lines
//! at 2..9 × 10ⁿ. A shorter range labels the sparsest of 1–2–5, 1–2–3–5,
//! 1–2–3–4–5–6–8 and 1…9 × 10ⁿ that gives at least four labels (round linear
//! steps on a range too short for those), and its ends are widened to the
//! nearest k × 10ⁿ when that costs little: every log axis carries at least
//! three labels across its data. Labels read `10ⁿ` / `2×10ⁿ` when any tick
//! lies outside [0.01, 1000] and plain numbers otherwise. A linear axis gets
//! about seven round (1, 2, 2.5, 5 × 10ᵏ) steps. (plotters' own key points
//! for a log axis are the decades alone, and one label on a range under a
//! decade; hence the choice here.)

use std::ops::Range;

use plotters::coord::combinators::{IntoLogRange, LogCoord};
use plotters::coord::ranged1d::{
    KeyPointHint, KeyPointWeight, NoDefaultFormatting, Ranged, ValueFormatter,
};
use plotters::coord::types::RangedCoordf64;

use super::canvas::pow10;

/// How far outside its range a value may map, in axis lengths: far-off
/// points stay finite pixels for the backend.
const REACH: f64 = 10.0;

/// The resolution of [`Axis::frac`]: positions on a virtual axis of this
/// many pixels, so that strokes get sub-pixel positions from plotters' map.
const FINE: i32 = 1 << 20;

/// One plot axis: a linear or log10 map of [lo, hi] with chosen ticks.
pub(crate) struct Axis {
    lo: f64,
    hi: f64,
    log: bool,
    /// plotters' map of [lo, hi]: linear, or logarithmic when `log`.
    map: Map,
    major: Vec<f64>,
    minor: Vec<f64>,
    /// Log axis labels all as powers of ten (`10⁻⁴`, `10⁰`, `10³`) rather
    /// than plain numbers, because some tick lies outside [0.01, 1000].
    sci: bool,
}

enum Map {
    Linear(RangedCoordf64),
    Log(LogCoord<f64>),
}

impl Map {
    fn new(lo: f64, hi: f64, log: bool) -> Map {
        if log {
            Map::Log((lo..hi).log_scale().into())
        } else {
            Map::Linear((lo..hi).into())
        }
    }
}

impl Clone for Axis {
    fn clone(&self) -> Axis {
        Axis {
            map: Map::new(self.lo, self.hi, self.log),
            major: self.major.clone(),
            minor: self.minor.clone(),
            ..*self
        }
    }
}

impl std::fmt::Debug for Axis {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Axis")
            .field("lo", &self.lo)
            .field("hi", &self.hi)
            .field("log", &self.log)
            .field("major", &self.major)
            .field("minor", &self.minor)
            .field("sci", &self.sci)
            .finish()
    }
}

impl Axis {
    fn new(lo: f64, hi: f64, log: bool, (major, minor): (Vec<f64>, Vec<f64>), sci: bool) -> Axis {
        Axis {
            lo,
            hi,
            log,
            map: Map::new(lo, hi, log),
            major,
            minor,
            sci,
        }
    }

    /// Where `v` falls on the axis: 0 at `lo`, 1 at `hi` (linear in log v
    /// on a log axis), within [−10, 10]; plotters' map to a fine virtual
    /// axis (NaN and values a log axis cannot show go to an end).
    pub(crate) fn frac(&self, v: f64) -> f64 {
        self.map(&v, (0, FINE)) as f64 / FINE as f64
    }

    /// An axis covering `values` (already filtered to be valid for it).
    pub(crate) fn covering(values: &[f64], log: bool) -> Axis {
        let (mut a, mut b) = values
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        if !a.is_finite() {
            (a, b) = if log { (1.0, 10.0) } else { (0.0, 1.0) };
        }
        if log {
            let (la, lb) = (a.log10(), b.log10());
            let span = (lb - la).max(0.3);
            let mid = 0.5 * (la + lb);
            let (la, lb) = (mid - 0.5 * span, mid + 0.5 * span);
            let pad = 0.04 * span;
            let (la, lb) = snap_log(la - pad, lb + pad);
            let ticks = log_ticks(la, lb);
            let sci = ticks.0.iter().any(|&v| !(0.00999..=1000.1).contains(&v));
            Axis::new(10f64.powf(la), 10f64.powf(lb), true, ticks, sci)
        } else {
            if b - a < 1e-12 * a.abs().max(1e-300) || b == a {
                let d = if a == 0.0 { 1.0 } else { 0.1 * a.abs() };
                (a, b) = (a - d, b + d);
            }
            let pad = 0.04 * (b - a);
            let (lo, hi) = (a - pad, b + pad);
            let step = nice_step((hi - lo) / 7.0);
            let ticks = (multiples(lo, hi, step), multiples(lo, hi, step / 2.0));
            Axis::new(lo, hi, false, ticks, false)
        }
    }

    fn label(&self, v: f64) -> String {
        if self.log {
            log_label(v, self.sci)
        } else {
            let step = if self.major.len() > 1 {
                self.major[1] - self.major[0]
            } else {
                (self.hi - self.lo).abs()
            };
            linear_label(v, step)
        }
    }
}

impl Ranged for Axis {
    type FormatOption = NoDefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let p = match &self.map {
            Map::Linear(m) => m.map(v, limit),
            // ln of a value ≤ 0 is NaN or −∞: the low end.
            Map::Log(m) if v.is_nan() || *v <= 0.0 => m.map(&self.lo, limit),
            Map::Log(m) => m.map(v, limit),
        };
        let reach = (REACH * (limit.1 - limit.0).abs() as f64) as i32;
        let (a, b) = (limit.0.min(limit.1), limit.0.max(limit.1));
        p.clamp(a.saturating_sub(reach), b.saturating_add(reach))
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        match hint.weight() {
            KeyPointWeight::Bold => self.major.clone(),
            KeyPointWeight::Any => self.minor.clone(),
        }
    }

    fn range(&self) -> Range<f64> {
        self.lo..self.hi
    }
}

impl ValueFormatter<f64> for Axis {
    fn format(value: &f64) -> String {
        format!("{value}")
    }

    fn format_ext(&self, value: &f64) -> String {
        self.label(*value)
    }
}

/// A round step ≥ `raw`: 1, 2, 2.5 or 5 × 10^k (1 for a `raw` that is not
/// a positive number).
pub(crate) fn nice_step(raw: f64) -> f64 {
    if !(raw.is_finite() && raw > 0.0) {
        return 1.0;
    }
    let base = 10f64.powf(raw.log10().floor());
    for k in [1.0, 2.0, 2.5, 5.0] {
        if k * base >= raw * (1.0 - 1e-9) {
            return k * base;
        }
    }
    10.0 * base
}

/// The multiples of `step` in [lo, hi], computed without accumulating error.
fn multiples(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let k0 = (lo / step).ceil() as i64;
    let k1 = (hi / step).floor() as i64;
    (k0..=k1).map(|k| k as f64 * step).collect()
}

/// Major and minor ticks of a log axis spanning [10^la, 10^lb].
///
/// Three or more whole decades: the decades are the labelled ticks (every
/// k-th when there are many). Fewer: the sparsest of the mantissa sets
/// 1–2–5, 1–2–3–5, 1–2–3–4–5–6–8 and 1…9 giving at least [`MIN_LABELS`]
/// labelled ticks (or, on a range too short even for 1…9, round linear
/// steps), so that every log axis has at least three labels across its data.
fn log_ticks(la: f64, lb: f64) -> (Vec<f64>, Vec<f64>) {
    let (d0, d1) = (la.ceil() as i32, lb.floor() as i32);
    let decades = d1 - d0 + 1;
    let inside = |v: f64| v.log10() >= la - 1e-12 && v.log10() <= lb + 1e-12;
    // Every integer multiple k × 10^e in the range.
    let multiples_in = |keep: &dyn Fn(u32) -> bool| -> Vec<f64> {
        ((la.floor() as i32)..=(lb.ceil() as i32))
            .flat_map(|e| (1..10u32).filter(|&k| keep(k)).map(move |k| tick(k, e)))
            .filter(|&v| inside(v))
            .collect()
    };
    if decades < 3 {
        let minor = multiples_in(&|_| true);
        const SETS: [&[u32]; 4] = [&[1, 2, 5], &[1, 2, 3, 5], &[1, 2, 3, 4, 5, 6, 8], &[]];
        for set in SETS {
            let major = multiples_in(&|k| set.is_empty() || set.contains(&k));
            if major.len() >= MIN_LABELS {
                return (major, minor);
            }
        }
        // Under about a fifth of a decade: round linear steps.
        let (lo, hi) = (10f64.powf(la), 10f64.powf(lb));
        let mut step = nice_step((hi - lo) / 5.0);
        for _ in 0..10 {
            if multiples(lo, hi, step).len() >= 3 {
                break;
            }
            step = nice_step(0.45 * step);
        }
        let major = multiples(lo, hi, step).into_iter().map(round_sig).collect();
        let minor = multiples(lo, hi, step / 2.0)
            .into_iter()
            .map(round_sig)
            .collect();
        return (major, minor);
    }
    let every = ((decades as f64) / 8.0).ceil().max(1.0) as i32;
    let major: Vec<f64> = (d0..=d1)
        .filter(|e| e.rem_euclid(every) == 0)
        .map(|e| 10f64.powi(e))
        .collect();
    let minor: Vec<f64> = if decades <= 9 {
        multiples_in(&|_| true)
    } else {
        (d0..=d1).map(|e| 10f64.powi(e)).collect()
    };
    (major, minor)
}

/// The fewest labelled ticks a log axis of under three decades gets.
const MIN_LABELS: usize = 4;

/// `k × 10^e` as the f64 nearest the decimal (so it prints short).
fn tick(k: u32, e: i32) -> f64 {
    format!("{k}e{e}")
        .parse()
        .unwrap_or(k as f64 * 10f64.powi(e))
}

/// `v` rounded to 12 significant digits (drops the noise of `k × step`).
fn round_sig(v: f64) -> f64 {
    format!("{v:.11e}").parse().unwrap_or(v)
}

/// Widens the log range [la, lb] (log10 units) to the integer multiples
/// k × 10^e just outside it when that costs little (at most 8% of the span
/// and 0.05 decade), so the data sit between labelled or gridded values.
fn snap_log(la: f64, lb: f64) -> (f64, f64) {
    let span = lb - la;
    let budget = (0.08 * span).min(0.05);
    let below = {
        let e = la.floor() as i32;
        let k = (10f64.powf(la - e as f64) + 1e-9).floor().clamp(1.0, 9.0) as u32;
        tick(k, e).log10()
    };
    let above = {
        let e = lb.floor() as i32;
        let k = (10f64.powf(lb - e as f64) - 1e-9).ceil().clamp(1.0, 10.0) as u32;
        tick(k, e).log10()
    };
    (
        if la - below <= budget { below } else { la },
        if above - lb <= budget { above } else { lb },
    )
}

/// The shortest plain decimal of `v` that reads back within 1e-9 of it.
fn shortest(v: f64) -> String {
    for d in 0..=15 {
        let s = format!("{v:.d$}");
        if s.parse::<f64>()
            .is_ok_and(|x| (x - v).abs() <= 1e-9 * v.abs())
        {
            return s;
        }
    }
    format!("{v}")
}

/// A log-axis tick label: plain (`0.01`, `1`, `200`, `0.06`) unless `sci`,
/// then a power of ten (`10⁻³`, `10⁰`, `2×10⁻³`).
fn log_label(v: f64, sci: bool) -> String {
    if !sci {
        // Plain numbers read better near 1.
        return shortest(v);
    }
    let e = v.log10().floor();
    let mant = v / 10f64.powf(e);
    let (mant, e) = if (mant - 10.0).abs() < 1e-9 {
        (1.0, e + 1.0)
    } else {
        (mant, e)
    };
    let e = e as i32;
    let mut s = String::new();
    if (mant - 1.0).abs() > 1e-9 {
        s.push_str(&shortest((mant * 1e6).round() / 1e6));
        s.push('×');
    }
    s.push_str(&pow10(e));
    s
}

/// A linear tick label with as many decimals as the step needs.
fn linear_label(v: f64, step: f64) -> String {
    if v.abs() < step * 1e-9 {
        return "0".into();
    }
    let mag = v.abs().max(step.abs());
    if !(1e-4..1e6).contains(&mag) {
        return trim_exp(&format!("{:.2e}", v));
    }
    let decimals = (-(step.abs().log10().floor())).max(0.0) as usize + 1;
    trim(&format!("{:.*}", decimals, v))
}

fn trim(s: &str) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s.to_string()
    }
}

fn trim_exp(s: &str) -> String {
    match s.split_once('e') {
        Some((m, e)) => format!("{}e{}", trim(m), e),
        None => s.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_ticks_are_decades() {
        let (major, _) = log_ticks(-6.2, 0.3);
        assert_eq!(major.len(), 7);
        assert!((major[0] - 1e-6).abs() < 1e-18);
        let (major, _) = log_ticks(-20.0, 20.0);
        assert!(major.len() <= 9, "{major:?}");
        let (major, minor) = log_ticks(0.1, 0.9);
        assert!(!major.is_empty() && minor.len() >= major.len());
        assert_eq!(log_label(1e-6, true), "10⁻⁶");
        assert_eq!(log_label(1e5, true), "10⁵");
        assert_eq!(log_label(1.0, true), "10⁰");
        assert_eq!(log_label(0.01, false), "0.01");
        assert_eq!(log_label(200.0, false), "200");
        assert_eq!(log_label(2e-7, true), "2×10⁻⁷");
        assert_eq!(log_label(0.06, false), "0.06");
        assert_eq!(log_label(3e-4, true), "3×10⁻⁴");
        assert_eq!(linear_label(0.5, 0.5), "0.5");
        assert_eq!(linear_label(1500.0, 500.0), "1500");
    }

    /// Fig 9's y data (the h = 1/32 curve at 0.055, the h = 1/4 one at
    /// 0.36): four labels from 0.05 to 0.3, the axis ends snapped to 0.05
    /// and 0.4, rather than only the 0.1 and 0.2 inside the data.
    #[test]
    fn short_log_range_has_labels_below_the_data() {
        let a = Axis::covering(&[0.055, 0.06, 0.2, 0.36], true);
        let labels: Vec<String> = a.major.iter().map(|&v| a.label(v)).collect();
        assert_eq!(labels, ["0.05", "0.1", "0.2", "0.3"], "{a:?}");
        assert!(a.lo <= 0.055 && a.hi >= 0.36);
        assert!(
            (a.lo - 0.05).abs() < 1e-12 && (a.hi - 0.4).abs() < 1e-12,
            "{a:?}"
        );
    }

    /// Any data range: at least three distinct labels inside the axis, not
    /// too many, and the data inside the axis.
    #[test]
    fn every_log_range_has_three_labels() {
        for i in 0..400 {
            let lo = 10f64.powf(-9.0 + 0.047 * i as f64);
            for span in [
                0.0, 0.01, 0.1, 0.2, 0.35, 0.5, 0.8, 1.0, 1.3, 1.6, 2.0, 2.4, 3.0, 5.0, 12.0,
            ] {
                let hi = lo * 10f64.powf(span);
                let a = Axis::covering(&[lo, hi], true);
                assert!(a.lo <= lo && a.hi >= hi, "{lo} {hi}: {a:?}");
                assert!((3..=12).contains(&a.major.len()), "{lo} {hi}: {a:?}");
                let labels: Vec<String> = a.major.iter().map(|&v| a.label(v)).collect();
                let mut dedup = labels.clone();
                dedup.dedup();
                assert_eq!(dedup, labels, "{lo} {hi}");
                for &v in &a.major {
                    assert!(
                        v >= a.lo * (1.0 - 1e-9) && v <= a.hi * (1.0 + 1e-9),
                        "{v}: {a:?}"
                    );
                }
                assert!(a.major.windows(2).all(|w| w[0] < w[1]));
            }
        }
    }
}
