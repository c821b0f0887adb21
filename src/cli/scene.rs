//! `wavrad scene export NAME --out FILE`: a built-in scene as JSON, in the
//! format `--scene FILE.json` reads back (the same quads, exactly).

use std::path::PathBuf;

use clap::{Args as ClapArgs, Subcommand};
use wavrad::io::write_atomic;
use wavrad::quad::Scene;

use super::input_error;

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Writes a built-in scene (parallel, perpendicular, cube, office) as JSON.
    #[command(after_help = "Examples:\n  \
        wavrad scene export office --out office.json\n  \
        wavrad solve --scene office.json --basis m2 --out out/office")]
    Export(ExportArgs),
}

#[derive(Debug, ClapArgs)]
pub struct ExportArgs {
    /// Built-in scene: parallel, perpendicular, cube or office.
    pub name: String,
    /// Output JSON file (written atomically).
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(c: Command) -> anyhow::Result<()> {
    match c {
        Command::Export(a) => export(a),
    }
}

fn export(a: ExportArgs) -> anyhow::Result<()> {
    let scene = Scene::builtin(&a.name).map_err(|_| {
        input_error(format!(
            "unknown built-in scene `{}` (expected parallel, perpendicular, cube or office)",
            a.name
        ))
    })?;
    if a.out.is_dir() {
        return Err(input_error(format!(
            "--out {}: is a directory; give the scene file's name (for example {}/{}.json)",
            a.out.display(),
            a.out.display(),
            a.name
        )));
    }
    let text = scene.to_json() + "\n";
    write_atomic(&a.out, text.as_bytes()).map_err(|e| input_error(format!("--out: {e}")))?;
    eprintln!(
        "wrote {}: scene `{}`, {} quads",
        a.out.display(),
        a.name,
        scene.quads.len()
    );
    Ok(())
}
