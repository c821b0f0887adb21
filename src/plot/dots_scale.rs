//! How a coefficient becomes a dot in [`super::dots`]: the size scale
//! ([`DotScale`]) and the colours of the two signs.

use plotters::prelude::*;

use super::canvas::pow10;

/// How a dot's size encodes |c| / max|c|.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DotScale {
    /// Area ∝ |c| / max|c| (the paper's figures).
    Area,
    /// Diameter ∝ decades + log₁₀(|c| / max|c|); nothing below 10^−decades·max.
    Log { decades: u32 },
}

impl Default for DotScale {
    fn default() -> Self {
        DotScale::Log { decades: 6 }
    }
}

impl DotScale {
    /// The dot's area as a fraction of the largest dot's, for r = |c| / max|c|
    /// in (0, 1]; 0 when it is not drawn.
    pub fn area_fraction(self, r: f64) -> f64 {
        if r <= 0.0 || r.is_nan() {
            return 0.0;
        }
        let r = r.min(1.0);
        match self {
            DotScale::Area => r,
            DotScale::Log { decades } => (1.0 + r.log10() / decades.max(1) as f64).max(0.0).powi(2),
        }
    }

    /// The smallest r that gets a dot of positive area.
    pub fn floor(self) -> f64 {
        match self {
            DotScale::Area => 0.0,
            DotScale::Log { decades } => 10f64.powi(-(decades as i32)),
        }
    }

    /// One phrase stating the mapping, for captions.
    pub fn describe(self) -> String {
        match self {
            DotScale::Area => "dot area ∝ |c|/max|c| (the paper's mapping)".into(),
            DotScale::Log { decades } => format!(
                "dot diameter ∝ {decades} + log₁₀(|c|/max|c|): each decade down takes 1/{decades} off the diameter, no dot below {}·max",
                pow10(-(decades as i32))
            ),
        }
    }

    /// The reference values r of the legend.
    pub(crate) fn legend_values(self) -> Vec<f64> {
        match self {
            DotScale::Area => vec![1.0, 0.5, 0.25, 0.1, 1e-2, 1e-3],
            DotScale::Log { decades } => {
                let step = decades.div_ceil(6).max(1);
                (0..decades)
                    .step_by(step as usize)
                    .map(|k| 10f64.powi(-(k as i32)))
                    .collect()
            }
        }
    }
}

/// Dot colours: dark for c > 0 and c < 0, light for the faint ones under
/// `strong`. Rec. 709 luminances 41, 41 (ink: under half of white) and
/// 174, 177 (not ink).
pub const POSITIVE: RGBColor = RGBColor(10, 40, 140);
pub const NEGATIVE: RGBColor = RGBColor(150, 12, 12);
pub const POSITIVE_FAINT: RGBColor = RGBColor(150, 175, 235);
pub const NEGATIVE_FAINT: RGBColor = RGBColor(240, 160, 160);
