//! Small helpers shared by the panel plots ([`super::links`],
//! [`super::picture`], [`super::heightfield`], [`super::squares`]): grid
//! layouts, round tick values (with [`super::axis::nice_step`]), the sRGB
//! grey map and the colour maps.

use plotters::prelude::*;

use super::axis::nice_step;

/// (columns, rows) of a grid holding `n` panels: one row for up to three,
/// otherwise as square as possible (2×2 for four, 3×3 for nine, …).
pub(crate) fn grid_shape(n: usize) -> (usize, usize) {
    if n <= 3 {
        return (n.max(1), 1);
    }
    let cols = (n as f64).sqrt().ceil() as usize;
    (cols, n.div_ceil(cols))
}

/// About `n` round tick values covering [lo, hi] (only those inside).
pub(crate) fn ticks(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
        return vec![lo];
    }
    let step = nice_step((hi - lo) / n.max(1) as f64);
    let k0 = (lo / step - 1e-9).ceil() as i64;
    let k1 = (hi / step + 1e-9).floor() as i64;
    (k0..=k1)
        .map(|k| {
            let v = k as f64 * step;
            if v.abs() < 1e-12 * step {
                0.0
            } else {
                v
            }
        })
        .collect()
}

/// A tick label for `v` on an axis with ticks `step` apart: plain digits
/// when the numbers are moderate, `1.5e-3` form otherwise.
pub(crate) fn tick_label(v: f64, step: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let mag = v.abs().max(step.abs());
    if (1e-3..1e5).contains(&mag) && step >= 1e-4 {
        let decimals = (-step.log10().floor()).max(0.0) as usize + 1;
        let s = format!("{:.*}", decimals, v);
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        };
        if s == "-0" {
            "0".into()
        } else {
            s
        }
    } else {
        let s = format!("{:.2e}", v);
        // 1.50e-3 → 1.5e-3
        match s.split_once('e') {
            Some((m, e)) => {
                let m = if m.contains('.') {
                    m.trim_end_matches('0').trim_end_matches('.')
                } else {
                    m
                };
                format!("{m}e{e}")
            }
            None => s,
        }
    }
}

/// A number with four significant digits, exponent form when far from 1.
pub(crate) fn short(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if (1e-3..1e4).contains(&x.abs()) {
        let digits = (3 - x.abs().log10().floor() as i32).max(0) as usize;
        let s = format!("{:.*}", digits, x);
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{:.3e}", x)
    }
}

/// The sRGB encoding of a linear intensity in [0, 1], as a byte: the
/// count of [`SRGB_THRESHOLDS`] at or below it (a binary search, the same
/// byte as [`srgb_byte_exact`] for every input, without a `powf` per pixel).
pub(crate) fn srgb_byte(linear: f64) -> u8 {
    if !(linear > 0.0 && linear.is_finite()) {
        return srgb_byte_exact(linear);
    }
    SRGB_THRESHOLDS.partition_point(|&t| t <= linear) as u8
}

/// The sRGB encoding by its formula.
fn srgb_byte_exact(linear: f64) -> u8 {
    let l = if linear.is_finite() {
        linear.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let e = if l <= 0.003_130_8 {
        12.92 * l
    } else {
        1.055 * l.powf(1.0 / 2.4) - 0.055
    };
    (255.0 * e).round().clamp(0.0, 255.0) as u8
}

/// `SRGB_THRESHOLDS[b − 1]`: the smallest positive double whose sRGB byte
/// is at least b (b = 1…255), by bisection on the bit patterns (positive
/// doubles order as their bits, and the encoding is monotone).
static SRGB_THRESHOLDS: std::sync::LazyLock<[f64; 255]> = std::sync::LazyLock::new(|| {
    let mut t = [0.0; 255];
    for (i, ti) in t.iter_mut().enumerate() {
        let b = i as u8 + 1;
        // srgb_byte_exact(lo) < b <= srgb_byte_exact(hi)
        let (mut lo, mut hi) = (0u64, 1.0f64.to_bits());
        while hi - lo > 1 {
            let mid = lo + (hi - lo) / 2;
            if srgb_byte_exact(f64::from_bits(mid)) >= b {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        *ti = f64::from_bits(hi);
    }
    t
});

/// Linear interpolation between colour stops spaced evenly over [0, 1].
fn ramp(stops: &[(u8, u8, u8)], t: f64) -> RGBColor {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (stops.len() - 1) as f64;
    let i = (x.floor() as usize).min(stops.len() - 2);
    let f = x - i as f64;
    let (a, b) = (stops[i], stops[i + 1]);
    let mix = |p: u8, q: u8| (p as f64 + f * (q as f64 - p as f64)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Viridis, sampled at nine points: dark blue (0) → green → yellow (1).
pub(crate) fn viridis(t: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (71, 44, 122),
        (59, 81, 139),
        (44, 113, 142),
        (33, 144, 141),
        (39, 173, 129),
        (92, 200, 99),
        (170, 220, 50),
        (253, 231, 37),
    ];
    ramp(&STOPS, t)
}

/// A diverging map: blue (0) → near-white (½) → red (1).
pub(crate) fn diverging(t: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 7] = [
        (33, 102, 172),
        (67, 147, 195),
        (146, 197, 222),
        (236, 236, 236),
        (244, 165, 130),
        (214, 96, 77),
        (178, 24, 43),
    ];
    ramp(&STOPS, t)
}

/// `c` mixed towards white: `keep` = 1 keeps it, 0 gives white.
pub(crate) fn lighten(c: RGBColor, keep: f64) -> RGBColor {
    let m = |v: u8| (255.0 - keep * (255.0 - v as f64)).round() as u8;
    RGBColor(m(c.0), m(c.1), m(c.2))
}

/// `c` scaled by `f` ∈ [0, 1] (shading).
pub(crate) fn shade(c: RGBColor, f: f64) -> RGBColor {
    let f = f.clamp(0.0, 1.0);
    let m = |v: u8| (v as f64 * f).round() as u8;
    RGBColor(m(c.0), m(c.1), m(c.2))
}

#[cfg(test)]
mod srgb_tests {
    use super::*;

    #[test]
    fn the_table_gives_the_formulas_byte() {
        // Both sides of every threshold, a dense sweep, and the edges.
        for &t in SRGB_THRESHOLDS.iter() {
            for x in [
                t,
                f64::from_bits(t.to_bits() - 1),
                f64::from_bits(t.to_bits() + 1),
            ] {
                assert_eq!(srgb_byte(x), srgb_byte_exact(x), "{x:e}");
            }
        }
        for i in 0..=200_000 {
            let x = i as f64 / 100_000.0 - 0.5;
            assert_eq!(srgb_byte(x), srgb_byte_exact(x), "{x:e}");
        }
        for x in [0.0, -0.0, 1e-300, f64::NAN, f64::INFINITY, -1.0, 1.0, 7.0] {
            assert_eq!(srgb_byte(x), srgb_byte_exact(x), "{x:e}");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_shapes() {
        assert_eq!(grid_shape(1), (1, 1));
        assert_eq!(grid_shape(3), (3, 1));
        assert_eq!(grid_shape(4), (2, 2));
        assert_eq!(grid_shape(5), (3, 2));
        assert_eq!(grid_shape(16), (4, 4));
    }

    #[test]
    fn tick_values_and_labels() {
        assert_eq!(ticks(0.0, 1.0, 4), vec![0.0, 0.25, 0.5, 0.75, 1.0]);
        assert_eq!(tick_label(0.25, 0.25), "0.25");
        assert_eq!(tick_label(2.0, 1.0), "2");
        assert_eq!(tick_label(-0.004, 0.002), "-0.004");
        assert_eq!(tick_label(1.5e-5, 5e-6), "1.5e-5");
        assert_eq!(short(0.123456), "0.1235");
    }

    #[test]
    fn srgb_endpoints() {
        assert_eq!(srgb_byte(0.0), 0);
        assert_eq!(srgb_byte(1.0), 255);
        assert_eq!(srgb_byte(0.5), 188);
        assert_eq!(srgb_byte(f64::NAN), 0);
    }
}
