//! `wavrad scene generate`: a floor of furnished offices of a chosen size
//! ([`floor`]), for scaling studies (1 000, 10 000, 100 000 quads).
//!
//! # Layout
//!
//! Metres, z up, the compass of [`super::office`] (east = +x, north = +y).
//! A floor is a grid of closed rooms, row by row from the south-west; room
//! `k` (row-major) is `room{k}`. Each room is its own box, 3 m high, its
//! width (x) one of 4, 5, 6 m per grid column and its depth (y) one of 4, 5 m
//! per grid row; neighbouring rooms are [`WALL_GAP`] apart (the thickness of
//! the wall between them, left empty), so each room's walls face into it
//! only and no light passes between rooms. There are no doors and no
//! corridor.
//!
//! * **Shell** (normals into the room): floor, ceiling and four walls in
//!   1 m tiles on one grid, so the shell is a conforming mesh: every tile
//!   edge is the edge of exactly one other shell quad, which is what
//!   [`crate::enclosure::quads_closed`] checks (`tests/scene_generate.rs`).
//!   Names `room{k}.floor.t{i}_{j}`, `….ceiling.t…`, `….wall_south.t…`, ….
//! * **Lights**: two ceiling cells (one in a 4 m wide room, where they would
//!   be neighbours) are light panels `room{k}.light{n}`, facing down, with
//!   the office's [`LIGHT_EMISSION`] and reflectance [`LIGHT_REFLECTANCE`]
//!   (a diffuser; every reflectance of a generated floor is in (0, 1)).
//! * **Furniture**, the office's own pieces ([`super::office`]): desks with
//!   a chair in front (`desk{n}`, `chair{n}`; 38 quads with the desk against
//!   a wall, 39 free-standing), bookcases against a wall (`shelf{n}`, 38), and
//!   boxes (`box{n}`: 5 faces free-standing, 4 against a wall, 3 in a corner;
//!   the faces against the floor and walls are left out). Each piece stands
//!   on the floor, inside the room, at least 5 cm from every other piece
//!   (and from the walls it does not stand against).
//!
//! # Size
//!
//! Rooms average about [`NOMINAL_ROOM_QUADS`] quads; the floor has
//! `round(N / NOMINAL_ROOM_QUADS)` rooms (at least one), in a grid of
//! `ceil(√R)` columns. The shells' quads are fixed by the room sizes; what
//! remains of N is shared among the rooms as furniture budgets, filled with
//! desks and bookcases while they fit, then exactly with boxes (any budget of
//! 0 or ≥ 3 quads is a sum of 3, 4 and 5). A room that has no floor space
//! left passes what it could not place on to the next rooms, so the count is
//! N unless the last room runs out of space (the count is reported; the
//! tests find it exactly N at 1 000, 10 000 and 100 000 quads for several
//! seeds).
//!
//! # Determinism
//!
//! Every choice (room sizes, wall colours, furniture kinds, positions,
//! box sizes) comes from one `Pcg64` seeded with `--seed`, in a fixed order,
//! and positions are whole centimetres; no hash map is iterated. The same
//! (N, seed) gives the same scene, and so the same JSON and MGF bytes.

use std::ops::Range;

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

use super::scene::Quad;
use crate::colour::Colour;

use super::geom::V3;
use super::office::{
    bookcase, chair, desk, Builder, Frame, Side, CABINET, CEILING, FLOOR, LIGHT_EMISSION, RED_WALL,
    WALL,
};
use super::scene::Scene;

/// Smallest `--quads` (one 4 × 4 m room's shell is 80 quads).
pub const MIN_QUADS: usize = 100;
/// Largest `--quads`.
pub const MAX_QUADS: usize = 1_000_000;
/// Quads of an average room (shell about 100, furniture about 50).
pub const NOMINAL_ROOM_QUADS: usize = 150;
/// Room height.
pub const HEIGHT: f64 = 3.0;
/// Space between neighbouring rooms (their wall's thickness), metres.
pub const WALL_GAP: f64 = 0.2;
/// Reflectance of the light panels.
pub const LIGHT_REFLECTANCE: f64 = 0.2;

/// Room widths (x) and depths (y), whole metres.
const WIDTHS: [u32; 3] = [4, 5, 6];
const DEPTHS: [u32; 2] = [4, 5];
/// Clearance between pieces of furniture and from free walls.
const CLEAR: f64 = 0.05;

const WALLS: [[f64; 3]; 4] = [
    WALL,
    [0.7, 0.72, 0.74],
    [0.62, 0.7, 0.76],
    [0.66, 0.74, 0.62],
];
const FLOORS: [[f64; 3]; 3] = [FLOOR, [0.5, 0.5, 0.52], [0.35, 0.3, 0.26]];
const BOX_COLOURS: [[f64; 3]; 3] = [CABINET, [0.55, 0.42, 0.28], [0.3, 0.35, 0.45]];

/// One generated room: its interior box and where its quads are in the
/// scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Room {
    /// `room{k}`, the prefix of its quads' names.
    pub name: String,
    /// Interior corners (x0, y0, 0) and (x1, y1, [`HEIGHT`]).
    pub lo: V3,
    pub hi: V3,
    /// The shell (floor, ceiling, lights, walls): a closed box.
    pub shell: Range<usize>,
    /// All of the room's quads (the shell, then the furniture).
    pub quads: Range<usize>,
    /// The light panels (indices into the scene).
    pub lights: Vec<usize>,
}

/// A generated floor: the scene and its rooms.
#[derive(Debug, Clone, PartialEq)]
pub struct Floor {
    pub scene: Scene,
    pub rooms: Vec<Room>,
    /// The asked size.
    pub asked: usize,
    pub seed: u64,
}

/// Quads of a shell of `w × d` m (1 m tiles, 3 m high).
fn shell_quads(w: u32, d: u32) -> usize {
    let h = HEIGHT as u32;
    (2 * w * d + 2 * w * h + 2 * d * h) as usize
}

/// The floor of furnished offices closest to `quads` quads (see the module
/// documentation); `quads` must be in [`MIN_QUADS`]`..=`[`MAX_QUADS`].
pub fn floor(quads: usize, seed: u64) -> Floor {
    assert!(
        (MIN_QUADS..=MAX_QUADS).contains(&quads),
        "--quads {quads} outside {MIN_QUADS}..={MAX_QUADS}"
    );
    let mut rng = Pcg64::seed_from_u64(seed);
    let mut count = (quads as f64 / NOMINAL_ROOM_QUADS as f64).round().max(1.0) as usize;
    let (cols, widths, depths) = loop {
        let cols = (count as f64).sqrt().ceil() as usize;
        let rows = count.div_ceil(cols);
        let mut widths: Vec<u32> = (0..cols)
            .map(|_| WIDTHS[rng.gen_range(0..WIDTHS.len())])
            .collect();
        let mut depths: Vec<u32> = (0..rows)
            .map(|_| DEPTHS[rng.gen_range(0..DEPTHS.len())])
            .collect();
        let shells: usize = (0..count)
            .map(|k| shell_quads(widths[k % cols], depths[k / cols]))
            .sum();
        if shells <= quads {
            break (cols, widths, depths);
        }
        if count == 1 {
            // The smallest room (80 quads) always fits.
            widths[0] = WIDTHS[0];
            depths[0] = DEPTHS[0];
            break (cols, widths, depths);
        }
        count -= 1;
    };
    // Interior origins in centimetres: whole numbers, so coordinates are
    // short decimals.
    let gap = (WALL_GAP * 100.0).round() as i64;
    let col_x: Vec<i64> = widths
        .iter()
        .scan(0i64, |x, &w| {
            let at = *x;
            *x += 100 * w as i64 + gap;
            Some(at)
        })
        .collect();
    let row_y: Vec<i64> = depths
        .iter()
        .scan(0i64, |y, &d| {
            let at = *y;
            *y += 100 * d as i64 + gap;
            Some(at)
        })
        .collect();
    let shells: usize = (0..count)
        .map(|k| shell_quads(widths[k % cols], depths[k / cols]))
        .sum();
    let mut left = quads - shells;
    let mut b = Builder::default();
    let mut rooms = Vec::with_capacity(count);
    for k in 0..count {
        let (c, r) = (k % cols, k / cols);
        let budget = if k + 1 == count {
            left
        } else {
            let share = left / (count - k);
            if share < 3 {
                0
            } else {
                share
            }
        };
        let room = RoomBuilder {
            name: format!("room{k}"),
            x0: col_x[c],
            y0: row_y[r],
            w: widths[c],
            d: depths[r],
        };
        let (info, used) = room.build(&mut b, &mut rng, budget);
        left -= used;
        rooms.push(info);
    }
    Floor {
        scene: Scene { quads: b.quads },
        rooms,
        asked: quads,
        seed,
    }
}

/// A rectangle of the floor plan.
#[derive(Debug, Clone, Copy)]
struct Rect {
    lo: [f64; 2],
    hi: [f64; 2],
}

impl Rect {
    fn overlaps(&self, o: &Rect, gap: f64) -> bool {
        (0..2).all(|i| self.lo[i] < o.hi[i] + gap && o.lo[i] < self.hi[i] + gap)
    }
}

/// Where a piece stands: with its back (local south) against a wall, also
/// with its local west side in the wall's starting corner, or free.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Place {
    Wall,
    Corner,
    Free,
}

struct RoomBuilder {
    name: String,
    /// Interior origin, centimetres.
    x0: i64,
    y0: i64,
    /// Size, metres.
    w: u32,
    d: u32,
}

/// The furniture of one room while it is placed.
struct Plan {
    lo: [f64; 2],
    hi: [f64; 2],
    /// Interior size in centimetres.
    size_cm: [i64; 2],
    used: Vec<Rect>,
}

impl Plan {
    /// Length of wall `wall` (0 south, 1 east, 2 north, 3 west), cm.
    fn wall_cm(&self, wall: usize) -> i64 {
        self.size_cm[wall % 2]
    }

    /// The frame whose back is against `wall`, `t` metres along it from
    /// its starting corner (south-west, south-east, north-east, north-west),
    /// local +a along the wall.
    fn wall_frame(&self, wall: usize, t: f64) -> Frame {
        let [x0, y0] = self.lo;
        let [x1, y1] = self.hi;
        match wall {
            0 => Frame::new(x0 + t, y0, 0),
            1 => Frame::new(x1, y0 + t, 1),
            2 => Frame::new(x1 - t, y1, 2),
            _ => Frame::new(x0, y1 - t, 3),
        }
    }

    fn footprint(frame: &Frame, size: [f64; 2]) -> Rect {
        let (lo, hi) = frame.aabb([0.0, 0.0, 0.0], [size[0], size[1], 0.0]);
        Rect {
            lo: [lo[0], lo[1]],
            hi: [hi[0], hi[1]],
        }
    }

    /// A free frame for a piece of local footprint `[0, a] × [0, b]`
    /// (`size`, whole centimetres), or None after a few tries.
    fn find(&mut self, rng: &mut Pcg64, size: [f64; 2], place: Place) -> Option<Frame> {
        let cm = |x: f64| (x * 100.0).round() as i64;
        let clear = cm(CLEAR);
        for _ in 0..24 {
            let frame = match place {
                Place::Wall | Place::Corner => {
                    let wall = rng.gen_range(0..4);
                    let room = self.wall_cm(wall);
                    let t = if place == Place::Corner {
                        0
                    } else {
                        let max = room - cm(size[0]) - clear;
                        if max < clear {
                            continue;
                        }
                        rng.gen_range(clear..=max)
                    };
                    self.wall_frame(wall, t as f64 / 100.0)
                }
                Place::Free => {
                    let turns = rng.gen_range(0..4u8);
                    let reach = cm(size[0].max(size[1]));
                    let mx = self.size_cm[0] - reach - clear;
                    let my = self.size_cm[1] - reach - clear;
                    if mx < clear || my < clear {
                        continue;
                    }
                    // A corner of the footprint's bounding square, then the
                    // frame's origin so that the footprint lies within it.
                    let (ax, ay) = (rng.gen_range(clear..=mx), rng.gen_range(clear..=my));
                    let f = Frame::new(0.0, 0.0, turns);
                    let r = Self::footprint(&f, size);
                    Frame::new(
                        self.lo[0] + ax as f64 / 100.0 - r.lo[0],
                        self.lo[1] + ay as f64 / 100.0 - r.lo[1],
                        turns,
                    )
                }
            };
            let r = Self::footprint(&frame, size);
            let inside =
                (0..2).all(|i| r.lo[i] >= self.lo[i] - 1e-9 && r.hi[i] <= self.hi[i] + 1e-9);
            if inside && !self.used.iter().any(|u| u.overlaps(&r, CLEAR)) {
                self.used.push(r);
                return Some(frame);
            }
        }
        None
    }
}

/// Furniture other than boxes, with its quads.
#[derive(Debug, Clone, Copy)]
enum Piece {
    WallDesk,
    FreeDesk,
    Bookcase,
}

impl Piece {
    const ALL: [Piece; 3] = [Piece::WallDesk, Piece::FreeDesk, Piece::Bookcase];

    fn quads(self) -> usize {
        match self {
            Piece::WallDesk | Piece::Bookcase => 38,
            Piece::FreeDesk => 39,
        }
    }
}

/// `budget` as box sizes of 3, 4 and 5 faces (none for a budget of 1 or 2).
fn box_sizes(mut budget: usize) -> Vec<usize> {
    let mut out = Vec::new();
    while budget >= 8 {
        out.push(5);
        budget -= 5;
    }
    match budget {
        // 1 and 2 are no sum of boxes: left to the next room.
        0..=2 => {}
        6 => out.extend([3, 3]),
        7 => out.extend([3, 4]),
        n => out.push(n),
    }
    out
}

impl RoomBuilder {
    /// Pushes the room's quads: its shell and up to `budget` quads of
    /// furniture. Returns the room and the furniture quads used.
    fn build(&self, b: &mut Builder, rng: &mut Pcg64, budget: usize) -> (Room, usize) {
        let m = |cm: i64| cm as f64 / 100.0;
        let (w, d) = (self.w as i64, self.d as i64);
        let h = HEIGHT as i64;
        let xs: Vec<f64> = (0..=w).map(|i| m(self.x0 + 100 * i)).collect();
        let ys: Vec<f64> = (0..=d).map(|j| m(self.y0 + 100 * j)).collect();
        let zs: Vec<f64> = (0..=h).map(|k| m(100 * k)).collect();
        let (x0, x1, y0, y1, top) = (xs[0], xs[w as usize], ys[0], ys[d as usize], HEIGHT);
        let wall = WALLS[rng.gen_range(0..WALLS.len())];
        let floor = FLOORS[rng.gen_range(0..FLOORS.len())];
        // One wall in four rooms is the office's red.
        let accent = (rng.gen_range(0..4) == 0).then(|| rng.gen_range(0..4usize));
        let colour = |k: usize| -> Colour {
            if accent == Some(k) {
                RED_WALL.into()
            } else {
                wall.into()
            }
        };
        let start = b.quads.len();
        let n = &self.name;
        let none = |_: f64, _: f64| false;
        b.tiles(
            &format!("{n}.floor"),
            &xs,
            &ys,
            |x, y| [x, y, 0.0],
            none,
            floor.into(),
        );
        // Light cells: (i, j) of the ceiling grid.
        let j = (d as usize - 1) / 2;
        let cells: Vec<(usize, usize)> = if w <= 4 {
            vec![(1, j)]
        } else {
            vec![(1, j), (w as usize - 2, j)]
        };
        let lit = |y: f64, x: f64| {
            cells
                .iter()
                .any(|&(i, j)| x > xs[i] && x < xs[i + 1] && y > ys[j] && y < ys[j + 1])
        };
        b.tiles(
            &format!("{n}.ceiling"),
            &ys,
            &xs,
            |y, x| [x, y, top],
            lit,
            CEILING.into(),
        );
        let mut lights = Vec::new();
        for (k, &(i, j)) in cells.iter().enumerate() {
            let (a0, a1, b0, b1) = (xs[i], xs[i + 1], ys[j], ys[j + 1]);
            lights.push(b.quads.len());
            b.push(
                format!("{n}.light{}", k + 1),
                [[a0, b0, top], [a0, b1, top], [a1, b1, top], [a1, b0, top]],
                LIGHT_EMISSION,
                LIGHT_REFLECTANCE,
            );
        }
        b.tiles(
            &format!("{n}.wall_south"),
            &zs,
            &xs,
            |z, x| [x, y0, z],
            none,
            colour(0),
        );
        b.tiles(
            &format!("{n}.wall_east"),
            &zs,
            &ys,
            |z, y| [x1, y, z],
            none,
            colour(1),
        );
        b.tiles(
            &format!("{n}.wall_north"),
            &xs,
            &zs,
            |x, z| [x, y1, z],
            none,
            colour(2),
        );
        b.tiles(
            &format!("{n}.wall_west"),
            &ys,
            &zs,
            |y, z| [x0, y, z],
            none,
            colour(3),
        );
        let shell = start..b.quads.len();
        debug_assert_eq!(shell.len(), shell_quads(self.w, self.d));

        let mut plan = Plan {
            lo: [x0, y0],
            hi: [x1, y1],
            size_cm: [100 * w, 100 * d],
            used: Vec::new(),
        };
        let mut left = budget;
        let (mut desks, mut shelves, mut boxes) = (0, 0, 0);
        let mut failures = 0;
        while failures < 3 {
            // A piece fits if what remains is none or at least one box.
            let fits: Vec<Piece> = Piece::ALL
                .into_iter()
                .filter(|p| p.quads() == left || p.quads() + 3 <= left)
                .collect();
            if fits.is_empty() {
                break;
            }
            let piece = fits[rng.gen_range(0..fits.len())];
            let before = b.quads.len();
            let placed = match piece {
                Piece::WallDesk | Piece::FreeDesk => {
                    let place = match piece {
                        Piece::WallDesk => Place::Wall,
                        _ => Place::Free,
                    };
                    // The desk (1.4 × 0.7 m) and its chair in front.
                    plan.find(rng, [1.4, 1.3], place).map(|f| {
                        desks += 1;
                        let omit: &[Side] = match piece {
                            Piece::WallDesk => &[Side::South],
                            _ => &[],
                        };
                        desk(b, &f, &format!("{n}.desk{desks}"), omit);
                        let p = f.point(0.7, 1.05);
                        let seat = Frame::new(p[0], p[1], f.turns + 2);
                        chair(b, &seat, &format!("{n}.chair{desks}"));
                    })
                }
                Piece::Bookcase => plan.find(rng, [1.0, 0.32], Place::Wall).map(|f| {
                    shelves += 1;
                    bookcase(b, &f, &format!("{n}.shelf{shelves}"));
                }),
            };
            if placed.is_some() {
                let added = b.quads.len() - before;
                assert_eq!(added, piece.quads(), "{piece:?}");
                left -= added;
            } else {
                failures += 1;
            }
        }
        for faces in box_sizes(left) {
            let cm =
                |lo: i64, hi: i64, rng: &mut Pcg64| rng.gen_range(lo / 5..=hi / 5) as f64 * 0.05;
            let size = [cm(40, 100, rng), cm(30, 60, rng)];
            let height = cm(30, 110, rng);
            let (place, omit): (Place, &[Side]) = match faces {
                5 => (Place::Free, &[Side::Bottom]),
                4 => (Place::Wall, &[Side::Bottom, Side::South]),
                _ => (Place::Corner, &[Side::Bottom, Side::South, Side::West]),
            };
            let Some(f) = plan.find(rng, size, place) else {
                continue;
            };
            boxes += 1;
            let r = BOX_COLOURS[rng.gen_range(0..BOX_COLOURS.len())];
            b.solid(
                &f,
                &format!("{n}.box{boxes}"),
                [0.0, 0.0, 0.0],
                [size[0], size[1], height],
                omit,
                r.into(),
            );
            left -= faces;
        }
        let info = Room {
            name: n.clone(),
            lo: [x0, y0, 0.0],
            hi: [x1, y1, top],
            quads: start..b.quads.len(),
            shell,
            lights,
        };
        (info, budget - left)
    }
}

/// The furnace room of about `quads` quads: one closed box of 1 m tiles
/// facing inwards, `w × d × h` tiles with `2(wd + wh + dh)` the count
/// nearest `quads` (ties: the most cube-like), every tile emitting `e` and
/// reflecting `rho`. Its exact radiosity is `e / (1 − rho)` everywhere.
pub fn furnace(quads: usize, e: f64, rho: f64) -> Scene {
    let target = quads as i64;
    let mut best = (i64::MAX, i64::MAX, (1u32, 1u32, 1u32));
    let side = ((quads as f64 / 2.0).sqrt() as u32 + 2).max(2);
    for w in 1..=side {
        for d in 1..=w {
            for h in 1..=d {
                let n = 2 * (w * d + w * h + d * h) as i64;
                let key = ((n - target).abs(), (w - h) as i64);
                if key < (best.0, best.1) {
                    best = (key.0, key.1, (w, d, h));
                }
            }
        }
    }
    let (w, d, h) = best.2;
    let mut quads = Vec::new();
    // A tile of the face through `origin` spanned by unit steps `a`, `b`
    // (front normal a × b, inwards).
    let mut face = |name: &str, origin: V3, a: V3, b: V3, na: u32, nb: u32| {
        for i in 0..na {
            for j in 0..nb {
                let at = |s: f64, t: f64| -> V3 {
                    std::array::from_fn(|k| origin[k] + a[k] * s + b[k] * t)
                };
                let (s, t) = (i as f64, j as f64);
                let corners = [
                    at(s, t),
                    at(s + 1.0, t),
                    at(s + 1.0, t + 1.0),
                    at(s, t + 1.0),
                ];
                quads.push(
                    Quad::new(&format!("{name}.t{i}_{j}"), corners, e, rho)
                        .expect("furnace tiles are valid"),
                );
            }
        }
    };
    let (wf, df, hf) = (w as f64, d as f64, h as f64);
    let (x, y, z) = ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
    let (my, mz) = ([0.0, -1.0, 0.0], [0.0, 0.0, -1.0]);
    face("floor", [0.0, 0.0, 0.0], x, y, w, d);
    face("ceiling", [0.0, df, hf], x, my, w, d);
    face("south", [0.0, 0.0, hf], x, mz, w, h);
    face("north", [0.0, df, 0.0], x, z, w, h);
    face("west", [0.0, 0.0, 0.0], y, z, d, h);
    face("east", [wf, 0.0, hf], y, mz, d, h);
    Scene { quads }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_sizes_sum_to_the_budget() {
        for n in 0..200 {
            let s = box_sizes(n);
            let want = if n < 3 { 0 } else { n };
            assert_eq!(s.iter().sum::<usize>(), want, "{n}");
            assert!(s.iter().all(|&k| (3..=5).contains(&k)));
        }
    }
}
