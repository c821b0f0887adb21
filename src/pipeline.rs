//! What the two solve pipelines ([`crate::flatland::solve`] and
//! [`crate::quad::solve`]) share: the memory a solve may take, the bytes a
//! link holds while refinement runs, the full matrix's bytes, and the link
//! cap in force.

use crate::colour::{radiosity_columns, radiosity_header};
use crate::hierarchy::World;
use crate::io::{fmt_f64, write_csv_atomic};
use crate::plot::PlotError;

/// Bytes of memory this machine may give one solve (or one dense matrix):
/// half the physical memory, read from /proc/meminfo, or 8 GiB where that
/// is unknown.
pub fn memory_budget() -> u128 {
    let total = std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("MemTotal:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|kb| kb.parse::<u128>().ok())
        })
        .map(|kb| kb * 1024);
    total.map(|t| t / 2).unwrap_or(8 << 30)
}

pub use crate::io::human_bytes;

/// Bytes a link holds while refinement runs beyond its coefficients (which
/// are stored once, in its receiver's chunk): its record in the pass's
/// links (56 bytes, shared with the cache's last links), its pair's entry
/// in the receiver's cache (72 bytes, and the entries of the pairs above
/// it) and the tables' spare room (measured: 210–250 bytes a link).
pub const LINK_OVERHEAD_BYTES: u128 = 250;

/// Bytes a link of the receiver being refined holds for a moment beyond
/// the rest, besides [`RECEIVER_COEFFICIENT_HALVES`] halves of a copy of its coefficients:
/// its entry in the table of the pass's new pairs, before it is merged into
/// the sorted ones.
pub const RECEIVER_OVERHEAD_BYTES: u128 = 288;

/// Copies of its coefficients a link of the receiver being refined holds
/// for a moment, in halves: the values computed and staged before they are
/// laid out in the receiver's chunk, and the world's results not yet
/// consumed (measured: up to 1.2 copies, perpendicular M4).
pub const RECEIVER_COEFFICIENT_HALVES: u128 = 3;

/// What refinement holds whatever its links: rules, tables of the basis,
/// per-thread buffers (measured on the smallest full matrices).
pub const FIXED_BYTES: u128 = 160 << 10;

/// Bytes one link of `coefficients` doubles (M^(2D): M⁴ in 3D, M² in
/// flatland) takes while refinement runs, for every link.
/// tests/full_matrix_bytes.rs measures the heap of full-matrix solves
/// against [`full_matrix_bytes`].
pub fn link_bytes(coefficients: usize) -> u128 {
    coefficients as u128 * 8 + LINK_OVERHEAD_BYTES
}

/// Bytes a link of the receiver being refined takes for a moment on top of
/// [`link_bytes`].
pub fn receiver_link_bytes(coefficients: usize) -> u128 {
    coefficients as u128 * 4 * RECEIVER_COEFFICIENT_HALVES + RECEIVER_OVERHEAD_BYTES
}

/// Surface pairs the full matrix (eps = 0) links: every receiver that
/// reflects, with every other surface it can see.
pub fn full_matrix_pairs<W: World + ?Sized>(world: &W) -> u128 {
    let n = world.surface_count();
    (0..n)
        .filter(|&r| world.reflectance(r) > 0.0)
        .map(|r| (0..n).filter(|&s| world.can_interact(r, s)).count() as u128)
        .sum()
}

/// [`full_matrix_pairs`], counted only until it passes `limit` (then some
/// count above `limit`): whether the full matrix fits is known after
/// `limit / k` receivers, not k² pairs.
pub fn full_matrix_pairs_up_to<W: World + ?Sized>(world: &W, limit: u128) -> u128 {
    let n = world.surface_count();
    let mut pairs = 0u128;
    for r in (0..n).filter(|&r| world.reflectance(r) > 0.0) {
        pairs += (0..n).filter(|&s| world.can_interact(r, s)).count() as u128;
        if pairs > limit {
            break;
        }
    }
    pairs
}

/// Bytes refinement holds for the full matrix of `world` with the stored
/// links: `node_pairs` links (4^L × 4^L in 3D, 2^L × 2^L in flatland) per
/// linked surface pair ([`full_matrix_pairs`]), each of [`link_bytes`] with
/// `coefficients` doubles, and the moment's extra of the receiver being
/// refined ([`receiver_bytes`]).
pub fn full_matrix_bytes<W: World + ?Sized>(
    world: &W,
    node_pairs: u128,
    coefficients: usize,
) -> u128 {
    full_matrix_pairs(world) * node_pairs * link_bytes(coefficients)
        + receiver_bytes(world, node_pairs, coefficients)
}

/// What the receiver being refined holds for a moment beyond
/// [`link_bytes`] a link, at most: its links with every other surface
/// ([`receiver_link_bytes`] each), and [`FIXED_BYTES`].
pub fn receiver_bytes<W: World + ?Sized>(world: &W, node_pairs: u128, coefficients: usize) -> u128 {
    let others = world.surface_count().saturating_sub(1) as u128;
    others * node_pairs * receiver_link_bytes(coefficients) + FIXED_BYTES
}

/// The cap on the links of a top-down solve, and where it came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinkCap {
    /// No cap: every link refinement may make fits in memory.
    Unlimited,
    /// The caller's `max_links`.
    Given(usize),
    /// The links that fit in memory: the full matrix would not, so
    /// refinement stops there (with `budget_cut`) if it gets that far.
    Memory(usize),
}

impl LinkCap {
    /// The cap in force (`RefineParams::max_links`, stats.json's `max_links`).
    pub fn links(self) -> Option<usize> {
        match self {
            LinkCap::Unlimited => None,
            LinkCap::Given(n) | LinkCap::Memory(n) => Some(n),
        }
    }

    /// The links of `link_bytes` each that fit in `budget`.
    pub fn memory(budget: u128, link_bytes: u128) -> LinkCap {
        LinkCap::Memory((budget / link_bytes).min(usize::MAX as u128) as usize)
    }
}

/// A closed room that reflects all light (on colour channel `channel`, 0
/// for grey scenes or the red channel) and emits: `B = E + KB` has no
/// solution, its radiosity grows without bound.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error(
    "a closed room with reflectance 1 on every surface{} that emits light has no steady state \
     (its radiosity grows without bound); lower a reflectance below 1",
    channel_text(*channel)
)]
pub struct Lossless {
    pub channel: usize,
}

fn channel_text(channel: usize) -> String {
    if channel == 0 {
        String::new()
    } else {
        format!(" (channel {})", ["r", "g", "b"][channel.min(2)])
    }
}

/// Why the outputs of a solve (`Solved::write`) could not be written.
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    #[error(transparent)]
    Io(#[from] std::io::Error),
    #[error(transparent)]
    Plot(#[from] PlotError),
}

/// Writes sample rows as CSV (`samples.csv`, `solution.csv`): the `place`
/// columns (the surface's name, then its coordinates), then the radiosity
/// of the row's `channels` channel values ([`radiosity_columns`]: the value,
/// or the Rec. 709 luminance then r, g, b).
pub fn write_sample_rows<'a>(
    path: &std::path::Path,
    place: &[&str],
    channels: usize,
    rows: impl Iterator<Item = (&'a str, Vec<f64>, &'a [f64])>,
) -> std::io::Result<()> {
    let mut header = place.to_vec();
    header.extend(radiosity_header(channels));
    write_csv_atomic(
        path,
        Some(&header),
        rows.map(|(name, coordinates, values)| {
            let mut row = vec![name.to_string()];
            row.extend(coordinates.into_iter().map(fmt_f64));
            row.extend(radiosity_columns(values).into_iter().map(fmt_f64));
            row
        }),
    )
}
