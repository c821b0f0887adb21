//! Per-channel scene quantities: emission and reflectance are either one grey
//! number or an `[r, g, b]` triple, in flatland and 3D scenes alike.
//!
//! The links and kernel coefficients do not depend on colour; only gather,
//! push and pull run per channel. A scene whose every quantity is grey is
//! solved with one channel; a scene with any triple is solved with three,
//! each channel with the same links.

use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::{Deserialize, Serialize, Serializer};
use std::fmt;

/// Names of the colour channels, in order.
pub const CHANNEL_NAMES: [&str; 3] = ["r", "g", "b"];

/// A grey value or an RGB triple.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Colour {
    Grey(f64),
    Rgb([f64; 3]),
}

impl Default for Colour {
    fn default() -> Self {
        Colour::Grey(0.0)
    }
}

impl From<f64> for Colour {
    fn from(v: f64) -> Colour {
        Colour::Grey(v)
    }
}

impl From<[f64; 3]> for Colour {
    fn from(v: [f64; 3]) -> Colour {
        Colour::Rgb(v)
    }
}

impl Colour {
    /// The value in channel `c` of a `channels`-channel solve: a grey value
    /// is the same in every channel.
    pub fn channel(self, c: usize) -> f64 {
        match self {
            Colour::Grey(v) => v,
            Colour::Rgb(v) => v[c.min(2)],
        }
    }

    /// The three channels (a grey value repeated).
    pub fn rgb(self) -> [f64; 3] {
        [self.channel(0), self.channel(1), self.channel(2)]
    }

    /// The largest channel: what the oracle weights brightness by.
    pub fn max(self) -> f64 {
        match self {
            Colour::Grey(v) => v,
            Colour::Rgb(v) => v[0].max(v[1]).max(v[2]),
        }
    }

    /// `channel(c) / max()`: what a solve in channel `c` scales the grey
    /// (largest-channel) quantity by; 1 for grey values, 0 where all are 0.
    pub fn ratio(self, c: usize) -> f64 {
        match self {
            Colour::Grey(_) => 1.0,
            Colour::Rgb(_) => {
                let m = self.max();
                if m == 0.0 {
                    0.0
                } else {
                    self.channel(c) / m
                }
            }
        }
    }

    pub fn is_grey(self) -> bool {
        matches!(self, Colour::Grey(_))
    }

    /// Every component, for validation.
    pub fn components(self) -> Vec<f64> {
        match self {
            Colour::Grey(v) => vec![v],
            Colour::Rgb(v) => v.to_vec(),
        }
    }

    /// An error unless every component is finite and lies in `lo..=hi`.
    pub fn check(self, lo: f64, hi: f64) -> Result<(), RangeError> {
        if self
            .components()
            .into_iter()
            .all(|v| v.is_finite() && v >= lo && v <= hi)
        {
            Ok(())
        } else {
            Err(RangeError {
                value: self,
                lo,
                hi,
            })
        }
    }
}

/// A colour with a component outside its range (or not finite):
/// "must lie in [0, 1], got 1.5"; the range is "finite and ≥ lo" when `hi`
/// is infinite.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("must {}, got {value}", range_text(*.lo, *.hi))]
pub struct RangeError {
    pub value: Colour,
    pub lo: f64,
    pub hi: f64,
}

fn range_text(lo: f64, hi: f64) -> String {
    if hi.is_infinite() {
        format!("be finite and ≥ {lo}")
    } else {
        format!("lie in [{lo}, {hi}]")
    }
}

/// Rec. 709 luminance of linear RGB.
pub fn luminance(rgb: [f64; 3]) -> f64 {
    0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2]
}

/// The columns a sample file gets for `values` (one per channel): the grey
/// radiosity, or the Rec. 709 luminance followed by r, g, b (DESIGN.md).
pub fn radiosity_columns(values: &[f64]) -> Vec<f64> {
    match values {
        [v] => vec![*v],
        [r, g, b] => vec![luminance([*r, *g, *b]), *r, *g, *b],
        _ => values.to_vec(),
    }
}

/// The header names that go with [`radiosity_columns`].
pub fn radiosity_header(channels: usize) -> Vec<&'static str> {
    if channels == 1 {
        vec!["radiosity"]
    } else {
        vec!["radiosity", "r", "g", "b"]
    }
}

/// How many channels a solve of these quantities needs: 1 when all are grey,
/// else 3.
pub fn channel_count<I: IntoIterator<Item = Colour>>(values: I) -> usize {
    if values.into_iter().all(Colour::is_grey) {
        1
    } else {
        3
    }
}

impl fmt::Display for Colour {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Colour::Grey(v) => write!(f, "{v}"),
            Colour::Rgb([r, g, b]) => write!(f, "[{r}, {g}, {b}]"),
        }
    }
}

impl Serialize for Colour {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Colour::Grey(v) => s.serialize_f64(*v),
            Colour::Rgb(v) => v.serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for Colour {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Colour;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number or an [r, g, b] triple of numbers")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Colour, E> {
                Ok(Colour::Grey(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Colour, E> {
                Ok(Colour::Grey(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Colour, E> {
                Ok(Colour::Grey(v as f64))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Colour, A::Error> {
                let mut v = [0.0; 3];
                for (i, slot) in v.iter_mut().enumerate() {
                    *slot = seq
                        .next_element::<f64>()?
                        .ok_or_else(|| de::Error::invalid_length(i, &self))?;
                }
                if seq.next_element::<f64>()?.is_some() {
                    return Err(de::Error::invalid_length(4, &self));
                }
                Ok(Colour::Rgb(v))
            }
        }
        d.deserialize_any(V)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_numbers_and_triples() {
        let g: Colour = serde_json::from_str("0.5").unwrap();
        assert_eq!(g, Colour::Grey(0.5));
        let c: Colour = serde_json::from_str("[0.1, 0.2, 0.3]").unwrap();
        assert_eq!(c, Colour::Rgb([0.1, 0.2, 0.3]));
        assert_eq!(c.max(), 0.3);
        assert!(serde_json::from_str::<Colour>("[0.1, 0.2]").is_err());
        assert!(serde_json::from_str::<Colour>("[0.1, 0.2, 0.3, 0.4]").is_err());
        assert!(serde_json::from_str::<Colour>("\"red\"").is_err());
        assert_eq!(serde_json::to_string(&c).unwrap(), "[0.1,0.2,0.3]");
        assert_eq!(serde_json::to_string(&g).unwrap(), "0.5");
        assert_eq!(channel_count([g, g]), 1);
        assert_eq!(channel_count([g, c]), 3);
        let e = Colour::Rgb([0.1, 1.2, 0.0]).check(0.0, 1.0).unwrap_err();
        assert_eq!(e.to_string(), "must lie in [0, 1], got [0.1, 1.2, 0]");
        let e = Colour::Grey(-1.0).check(0.0, f64::INFINITY).unwrap_err();
        assert_eq!(e.to_string(), "must be finite and ≥ 0, got -1");
    }
}
