//! `wavrad render`: a picture of a solved quad scene, evaluated from the
//! basis functions. (Filled in by the renderer work of issue 5.)

use clap::Args as ClapArgs;

#[derive(Debug, ClapArgs)]
pub struct Args {}

pub fn run(_a: Args) -> anyhow::Result<()> {
    Err(super::input_error("render: not built yet"))
}
