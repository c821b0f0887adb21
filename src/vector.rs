//! Vector arithmetic on plain `[f64; N]` arrays, for the plane of flatland
//! ([`P2`]) and the space of the 3D scenes ([`V3`]) alike.
//!
//! Points are arrays rather than a vector type so that scenes, geometry and
//! output code share one representation without conversions. Every function
//! works component by component, and [`dot`] sums its products from the
//! first component to the last: the results are the same, to the bit, as
//! the expressions written out by hand (`a[0] * b[0] + a[1] * b[1] + …`).
//! Rust never fuses a multiply and an add on its own, so the order written
//! here is the order computed.
//!
//! [`cross`] is the 3D cross product on [`V3`] and, on [`P2`], the z
//! component of the cross product of the two vectors lifted into the plane
//! z = 0 (the "perp-dot" product).

/// A point or vector of the plane.
pub type P2 = [f64; 2];

/// A point or vector in world space.
pub type V3 = [f64; 3];

/// `a + b`.
#[inline]
pub fn add<const N: usize>(a: [f64; N], b: [f64; N]) -> [f64; N] {
    std::array::from_fn(|i| a[i] + b[i])
}

/// `a − b`.
#[inline]
pub fn sub<const N: usize>(a: [f64; N], b: [f64; N]) -> [f64; N] {
    std::array::from_fn(|i| a[i] - b[i])
}

/// `a · s`.
#[inline]
pub fn scale<const N: usize>(a: [f64; N], s: f64) -> [f64; N] {
    std::array::from_fn(|i| a[i] * s)
}

/// `a · b`, summed from the first component to the last.
#[inline]
pub fn dot<const N: usize>(a: [f64; N], b: [f64; N]) -> f64 {
    let mut s = a[0] * b[0];
    for i in 1..N {
        s += a[i] * b[i];
    }
    s
}

/// `|a|`, the square root of `a · a` (the scenes' coordinates are far from
/// overflow, so `hypot`'s care is not needed and its cost is avoided).
#[inline]
pub fn norm<const N: usize>(a: [f64; N]) -> f64 {
    dot(a, a).sqrt()
}

/// `|a − b|`.
#[inline]
pub fn dist<const N: usize>(a: [f64; N], b: [f64; N]) -> f64 {
    norm(sub(a, b))
}

/// `a / |a|`, or `a` itself when it is zero.
#[inline]
pub fn normalize<const N: usize>(a: [f64; N]) -> [f64; N] {
    let n = norm(a);
    if n > 0.0 {
        scale(a, 1.0 / n)
    } else {
        a
    }
}

/// `a + t (b − a)`: `a` at t = 0, `b` at t = 1.
#[inline]
pub fn lerp<const N: usize>(a: [f64; N], b: [f64; N], t: f64) -> [f64; N] {
    add(a, scale(sub(b, a), t))
}

/// The cross product of two vectors of the same dimension (see the module
/// documentation for the plane).
pub trait Cross: Copy {
    /// A vector in space, a number in the plane.
    type Output;
    fn cross(self, b: Self) -> Self::Output;
}

impl Cross for P2 {
    type Output = f64;
    #[inline]
    fn cross(self, b: P2) -> f64 {
        self[0] * b[1] - self[1] * b[0]
    }
}

impl Cross for V3 {
    type Output = V3;
    #[inline]
    fn cross(self, b: V3) -> V3 {
        [
            self[1] * b[2] - self[2] * b[1],
            self[2] * b[0] - self[0] * b[2],
            self[0] * b[1] - self[1] * b[0],
        ]
    }
}

/// `a × b` (see [`Cross`]).
#[inline]
pub fn cross<T: Cross>(a: T, b: T) -> T::Output {
    a.cross(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The generic functions give the bits of the expressions written out.
    #[test]
    fn same_bits_as_written_out() {
        let (a, b) = ([0.1, -2.7, 1e-3], [3.3, 0.7, -5.9]);
        assert_eq!(
            dot(a, b).to_bits(),
            (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]).to_bits()
        );
        let (p, q) = ([0.1, -2.7], [3.3, 0.7]);
        assert_eq!(
            norm(p).to_bits(),
            (p[0] * p[0] + p[1] * p[1]).sqrt().to_bits()
        );
        assert_eq!(cross(p, q), p[0] * q[1] - p[1] * q[0]);
        let t = 0.37;
        assert_eq!(
            lerp(p, q, t),
            [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]
        );
        assert_eq!(cross([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]), [0.0, 0.0, 1.0]);
        assert_eq!(normalize([0.0; 3]), [0.0; 3]);
        assert_eq!(dist([0.0, 0.0], [3.0, 4.0]), 5.0);
    }
}
