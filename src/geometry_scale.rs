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

/// Checks a surface whose coordinates reach `extent` in magnitude and whose
/// size is `size` (`what` is "segment" or "quad", `unit` "long" or "across").
pub fn check(extent: f64, size: f64, what: &str, unit: &str) -> Result<(), String> {
    if extent.is_nan() || extent > MAX_LENGTH {
        return Err(format!(
            "scale: coordinates reach {extent:e}, beyond the {MAX_LENGTH:e} wavrad computes with \
             (areas and kernels would overflow); scale the scene down"
        ));
    }
    if size != 0.0 && size < MIN_LENGTH {
        return Err(format!(
            "scale: the {what} is {size:e} {unit}, below the {MIN_LENGTH:e} wavrad computes with \
             (areas and kernels would underflow); scale the scene up"
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_range_is_accepted_and_beyond_it_is_named() {
        assert!(check(1.0, 1.0, "quad", "across").is_ok());
        assert!(check(MAX_LENGTH, MIN_LENGTH, "quad", "across").is_ok());
        let e = check(1e150, 1e150, "quad", "across").unwrap_err();
        assert!(e.starts_with("scale: coordinates reach 1e150"), "{e}");
        let e = check(1e-150, 1e-150, "segment", "long").unwrap_err();
        assert!(e.contains("segment is 1e-150 long"), "{e}");
        assert!(check(f64::INFINITY, 1.0, "quad", "across").is_err());
        // Zero size is left to the zero-area / zero-length checks.
        assert!(check(1.0, 0.0, "quad", "across").is_ok());
    }
}
