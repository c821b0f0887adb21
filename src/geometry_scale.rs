//! The range of lengths wavrad computes with.
//!
//! Radiosity is invariant under scaling a scene, and wavrad gives the same
//! answer for a scaled scene as long as every derived quantity stays a finite,
//! normal double: the kernels divide by r² (3D: by r⁴ before the cosines are
//! normalised) and areas are squares of lengths. Lengths in
//! [`MIN_LENGTH`, `MAX_LENGTH`] keep the fourth powers within
//! [1e-240, 1e240], well inside the normal doubles (≈ 2.2e-308 … 1.8e308);
//! a scene outside the range is refused with a message that names its scale,
//! rather than failing later as "zero area" or "non-convex".

/// Smallest accepted length of a segment or across a quad.
pub const MIN_LENGTH: f64 = 1e-60;
/// Largest accepted coordinate magnitude.
pub const MAX_LENGTH: f64 = 1e60;

/// What kind of surface a scale is measured on: its noun and the word its
/// size is given with ("the segment is 1e-70 long", "the quad is 1e-70
/// across").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Surface {
    Segment,
    Quad,
}

impl Surface {
    fn noun(self) -> &'static str {
        match self {
            Surface::Segment => "segment",
            Surface::Quad => "quad",
        }
    }

    fn unit(self) -> &'static str {
        match self {
            Surface::Segment => "long",
            Surface::Quad => "across",
        }
    }
}

/// A surface outside the range of lengths wavrad computes with.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum ScaleError {
    #[error(
        "scale: coordinates reach {extent:e}, beyond the {MAX_LENGTH:e} wavrad computes with \
         (areas and kernels would overflow); scale the scene down",
        MAX_LENGTH = MAX_LENGTH
    )]
    TooLarge { extent: f64 },
    #[error(
        "scale: the {} is {size:e} {}, below the {MIN_LENGTH:e} wavrad computes with \
         (areas and kernels would underflow); scale the scene up",
        .surface.noun(),
        .surface.unit(),
        MIN_LENGTH = MIN_LENGTH
    )]
    TooSmall { surface: Surface, size: f64 },
}

/// Checks a surface whose coordinates reach `extent` in magnitude and whose
/// size (length of a segment, diameter of a quad) is `size`.
pub fn check(extent: f64, size: f64, surface: Surface) -> Result<(), ScaleError> {
    if extent.is_nan() || extent > MAX_LENGTH {
        return Err(ScaleError::TooLarge { extent });
    }
    if size != 0.0 && size < MIN_LENGTH {
        return Err(ScaleError::TooSmall { surface, size });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_range_is_accepted_and_beyond_it_is_named() {
        let quad = Surface::Quad;
        assert!(check(1.0, 1.0, quad).is_ok());
        assert!(check(MAX_LENGTH, MIN_LENGTH, quad).is_ok());
        let e = check(1e150, 1e150, quad).unwrap_err().to_string();
        assert!(e.starts_with("scale: coordinates reach 1e150"), "{e}");
        let e = check(1e-150, 1e-150, Surface::Segment)
            .unwrap_err()
            .to_string();
        assert!(e.contains("segment is 1e-150 long"), "{e}");
        assert!(check(f64::INFINITY, 1.0, quad).is_err());
        // Zero size is left to the zero-area / zero-length checks.
        assert!(check(1.0, 0.0, quad).is_ok());
    }
}
