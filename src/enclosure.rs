//! Closed rooms that lose no light: `B = E + ρKB` has no solution there.
//!
//! In a closed room every point sees the room's surfaces with form factors
//! summing to 1, so with ρ = 1 on every surface the operator ρK has spectral
//! radius 1 and the iteration `B ← E + ρKB` grows without bound whenever
//! something emits (with no emission, B = 0 is the answer). Both worlds refuse
//! such a scene before solving; [`lossless_channel`] finds the channel.

use std::collections::HashMap;

use crate::colour::Colour;

/// The first colour channel in which every surface reflects all light and
/// something emits, if the surfaces (their reflectance and emission, in
/// order) have one.
pub fn lossless_channel(surfaces: &[(Colour, Colour)], channels: usize) -> Option<usize> {
    (0..channels).find(|&c| {
        surfaces.iter().all(|(rho, _)| rho.channel(c) == 1.0)
            && surfaces.iter().any(|(_, e)| e.channel(c) > 0.0)
    })
}

/// A point snapped to a grid of `1e-9 · scale`, as a hashable key.
fn key<const N: usize>(p: [f64; N], scale: f64) -> [i64; N] {
    let g = 1e-9 * scale.max(f64::MIN_POSITIVE);
    p.map(|x| (x / g).round() as i64)
}

fn scale<const N: usize>(points: impl Iterator<Item = [f64; N]>) -> f64 {
    points.fold(0.0f64, |m, p| p.iter().fold(m, |m, x| m.max(x.abs())))
}

/// True when the polylines' endpoints pair up: every endpoint of a segment
/// is the endpoint of exactly one other segment (a closed flatland room).
pub fn segments_closed(segments: &[[[f64; 2]; 2]]) -> bool {
    if segments.len() < 2 {
        return false;
    }
    let s = scale(segments.iter().flatten().copied());
    let mut count: HashMap<[i64; 2], usize> = HashMap::new();
    for seg in segments {
        for p in seg {
            *count.entry(key(*p, s)).or_default() += 1;
        }
    }
    count.values().all(|&n| n == 2)
}

/// True when every edge of every quad is an edge of exactly one other quad
/// (a closed, watertight room).
pub fn quads_closed(quads: &[[[f64; 3]; 4]]) -> bool {
    if quads.len() < 2 {
        return false;
    }
    let s = scale(quads.iter().flatten().copied());
    let mut count: HashMap<([i64; 3], [i64; 3]), usize> = HashMap::new();
    for q in quads {
        for i in 0..4 {
            let (a, b) = (key(q[i], s), key(q[(i + 1) % 4], s));
            let e = if a <= b { (a, b) } else { (b, a) };
            *count.entry(e).or_default() += 1;
        }
    }
    count.values().all(|&n| n == 2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_unit_square_room_is_closed_and_an_open_one_is_not() {
        let sq = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let room: Vec<[[f64; 2]; 2]> = (0..4).map(|i| [sq[i], sq[(i + 1) % 4]]).collect();
        assert!(segments_closed(&room));
        assert!(!segments_closed(&room[..3]));
    }

    #[test]
    fn the_cube_is_closed_and_five_faces_are_not() {
        let c = |x: f64, y: f64, z: f64| [x, y, z];
        let faces = vec![
            [c(0., 0., 0.), c(1., 0., 0.), c(1., 1., 0.), c(0., 1., 0.)],
            [c(0., 0., 1.), c(0., 1., 1.), c(1., 1., 1.), c(1., 0., 1.)],
            [c(0., 0., 0.), c(0., 1., 0.), c(0., 1., 1.), c(0., 0., 1.)],
            [c(1., 0., 0.), c(1., 0., 1.), c(1., 1., 1.), c(1., 1., 0.)],
            [c(0., 0., 0.), c(0., 0., 1.), c(1., 0., 1.), c(1., 0., 0.)],
            [c(0., 1., 0.), c(1., 1., 0.), c(1., 1., 1.), c(0., 1., 1.)],
        ];
        assert!(quads_closed(&faces));
        assert!(!quads_closed(&faces[..5]));
    }

    #[test]
    fn lossless_needs_every_reflectance_one_and_some_emission() {
        let one = Colour::Grey(1.0);
        let half = Colour::Grey(0.5);
        let zero = Colour::Grey(0.0);
        assert_eq!(lossless_channel(&[(one, one), (one, zero)], 1), Some(0));
        assert_eq!(lossless_channel(&[(one, zero), (one, zero)], 1), None);
        assert_eq!(lossless_channel(&[(one, one), (half, zero)], 1), None);
        let red = Colour::Rgb([1.0, 0.5, 0.5]);
        assert_eq!(lossless_channel(&[(red, one), (red, zero)], 3), Some(0));
    }
}
