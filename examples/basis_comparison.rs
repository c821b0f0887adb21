//! A basis comparison on `perpendicular`, written against the library: every
//! basis solved at one eps and level, with its receiver's relative L1 error
//! against the exact one-bounce radiosity, the basis's best-approximation
//! floor at that level, and the links the solve took.
//!
//! ```text
//! cargo run --release --example basis_comparison            # eps 1e-5, L 3
//! cargo run --release --example basis_comparison -- 1e-6 4  # eps, L
//! ```
//!
//! Prints CSV: `basis,links,relative_l1_error,floor_l1_error,error_over_floor`.
//! tests/examples.rs runs [`study`] and this binary.

use wavrad::basis::Basis;
use wavrad::quad::{self, Scene};

/// One basis's solve.
#[derive(Debug, Clone)]
pub struct Row {
    pub basis: Basis,
    pub links: u64,
    pub relative_l1_error: f64,
    pub floor_l1_error: f64,
}

/// `perpendicular` solved with every basis at `eps` and `level`.
pub fn study(eps: f64, level: u8) -> Result<Vec<Row>, Box<dyn std::error::Error>> {
    let scene = Scene::builtin("perpendicular")?;
    let mut rows = Vec::new();
    for basis in Basis::all() {
        let options = quad::Options {
            eps,
            max_level: level,
            // The composite rule and the floor, not only the 251² grid.
            error: quad::ErrorRule::Composite,
            ..quad::Options::new("perpendicular", basis.clone())
        };
        let stats = quad::solve(&scene, &options)?.stats;
        rows.push(Row {
            basis,
            links: stats.work.links,
            relative_l1_error: stats.relative_l1_error.ok_or("no exact solution")?,
            floor_l1_error: stats.floor_l1_error.ok_or("no exact solution")?,
        });
    }
    Ok(rows)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let eps: f64 = args.next().map(|s| s.parse()).transpose()?.unwrap_or(1e-5);
    let level: u8 = args.next().map(|s| s.parse()).transpose()?.unwrap_or(3);
    println!("basis,links,relative_l1_error,floor_l1_error,error_over_floor");
    for r in study(eps, level)? {
        println!(
            "{},{},{:.6e},{:.6e},{:.4}",
            r.basis.name(),
            r.links,
            r.relative_l1_error,
            r.floor_l1_error,
            r.relative_l1_error / r.floor_l1_error
        );
    }
    Ok(())
}
