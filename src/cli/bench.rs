//! `wavrad bench CASE`: median wall-clock seconds of one phase, no I/O.
//!
//! Prints CSV with a header; each case names its own columns before `seconds`.

use std::time::Instant;

use clap::{Args as ClapArgs, Subcommand};
use ndarray::Array2;
use wavrad::basis::Basis;
use wavrad::transform::{nonstandard_up, CoeffKind};

use super::{input_error, parse_basis, parse_pow2};

#[derive(Debug, Subcommand)]
pub enum Command {
    /// The non-standard 2D transform of an (n·M)² kernel matrix alone.
    Transform(TransformArgs),
}

#[derive(Debug, ClapArgs)]
pub struct TransformArgs {
    /// Elements per segment (a power of two).
    #[arg(long, value_parser = parse_pow2, default_value = "2048")]
    pub n: usize,
    /// Basis: haar, m2, m3, m4, f2, f3.
    #[arg(long, value_parser = parse_basis, default_value = "haar")]
    pub basis: Basis,
    /// Timed repetitions (the median is reported).
    #[arg(long, default_value_t = 11)]
    pub repeat: usize,
}

/// Median of `repeat` timings of `f` (after one warm-up run).
pub fn median_seconds(repeat: usize, mut f: impl FnMut()) -> f64 {
    f();
    let mut t: Vec<f64> = (0..repeat.max(1))
        .map(|_| {
            let t0 = Instant::now();
            f();
            t0.elapsed().as_secs_f64()
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

pub fn run(cmd: Command) -> anyhow::Result<()> {
    match cmd {
        Command::Transform(a) => {
            let size = a.n * a.basis.m();
            let bytes = (size as u128).pow(2) * 8 * 2;
            if bytes > super::memory_budget() {
                return Err(input_error(format!(
                    "--n {}: the {size}×{size} matrix and its scratch copy need {}, more than this machine allows",
                    a.n,
                    super::human_bytes(bytes)
                )));
            }
            // A smooth kernel-like matrix; the transform's cost does not depend on values.
            let base = Array2::from_shape_fn((size, size), |(i, j)| {
                1.0 / (1.0 + (i as f64 - j as f64).abs() / size as f64)
            });
            let secs = median_seconds(a.repeat, || {
                let mut m = base.clone();
                nonstandard_up(&a.basis, CoeffKind::Dual, &mut m);
                std::hint::black_box(&m);
            });
            // The clone is part of each timing; measure it alone and subtract.
            let clone = median_seconds(a.repeat, || {
                std::hint::black_box(base.clone());
            });
            println!("name,n,basis,seconds");
            println!(
                "transform,{},{},{:.6}",
                a.n,
                a.basis.name(),
                (secs - clone).max(0.0)
            );
            Ok(())
        }
    }
}
