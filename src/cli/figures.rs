//! `wavrad figures`: every figure, with CSVs and an index.html.

use std::path::PathBuf;

use clap::Args as ClapArgs;

#[derive(Debug, ClapArgs)]
pub struct Args {
    /// Output directory.
    #[arg(long, default_value = "notebooks_out")]
    pub out: PathBuf,
    /// Reduced sizes, for CI.
    #[arg(long)]
    pub quick: bool,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    wavrad::study::figures::run(&a.out, a.quick)
}
