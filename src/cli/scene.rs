//! `wavrad scene export NAME --out FILE`: a built-in scene as JSON.
//! (Filled in by the office/OBJ work of issue 5.)

use clap::Subcommand;

#[derive(Debug, Subcommand)]
pub enum Command {}

pub fn run(c: Command) -> anyhow::Result<()> {
    match c {}
}
