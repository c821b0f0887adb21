//! `wavrad basis`: basis shapes (Figs 2–4) and the filter matrices as CSV.

use std::path::PathBuf;

use clap::Args as ClapArgs;
use wavrad::basis::Basis;
use wavrad::study::basis::{basis_caption, filter_rows};

use super::{commit, parse_basis, stage};

#[derive(Debug, ClapArgs)]
#[command(after_help = "Example:\n  wavrad basis --basis m2 --out out/m2")]
pub struct Args {
    /// Basis (one of the names below).
    #[arg(long, value_parser = parse_basis, help = format!("Basis: {}.", wavrad::basis::names_help()))]
    pub basis: Basis,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let staged = stage(&a.out)?;
    let out = staged.path().to_path_buf();
    let name = a.basis.name();
    let png = out.join(format!("basis_{name}.png"));
    wavrad::plot::basis_plot(&png, &a.basis, &basis_caption(&a.basis))?;
    let csv = out.join(format!("filters_{name}.csv"));
    wavrad::io::write_csv_atomic(
        &csv,
        Some(&["matrix", "row", "col", "value"]),
        filter_rows(&a.basis),
    )?;
    if a.basis.is_haar() {
        wavrad::plot::haar_construction_plot(&out.join("haar_construction.png"), 8)?;
    }
    commit(staged)?;
    eprintln!(
        "wrote {} and {}",
        a.out.join(png.file_name().unwrap_or_default()).display(),
        a.out.join(csv.file_name().unwrap_or_default()).display()
    );
    Ok(())
}
