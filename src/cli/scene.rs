//! `wavrad scene export NAME --out FILE`: a built-in scene as JSON, in the
//! format `--scene FILE.json` reads back (the same quads, exactly).
//! `wavrad scene convert --scene IN --out OUT.mgf|OUT.json`: any scene
//! (built-in, JSON, OBJ or MGF) as MGF or JSON.
//! `wavrad scene generate --quads N --out FILE.json|FILE.mgf [--seed S]`: a
//! floor of furnished offices of about N quads ([`wavrad::quad::generate`]).

use std::path::PathBuf;

use clap::{Args as ClapArgs, Subcommand};
use wavrad::io::write_atomic;
use wavrad::quad::{generate, Scene};

use super::input_error;

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Writes a built-in scene (parallel, perpendicular, cube, office) as JSON.
    #[command(after_help = "Examples:\n  \
        wavrad scene export office --out office.json\n  \
        wavrad solve --scene office.json --basis m2 --out out/office")]
    Export(ExportArgs),
    /// Converts any scene (built-in, .json, .obj, .mgf) to MGF or JSON, by --out's suffix.
    #[command(after_help = "Examples:\n  \
        wavrad scene convert --scene office --out office.mgf\n  \
        wavrad scene convert --scene room.mgf --out room.json")]
    Convert(ConvertArgs),
    /// Generates a floor of furnished offices of about --quads quads, as JSON or MGF by --out's suffix.
    #[command(
        after_help = "The floor is a grid of closed rooms (4-6 m x 4-5 m x 3 m, 1 m tiles, one or two \
        ceiling lights each) with desks, chairs, bookcases and boxes; the same --quads and --seed \
        give the same file, byte for byte. It prints the rooms and the exact quad count.\n\n\
        Examples:\n  \
        wavrad scene generate --quads 1000 --out floor1k.json\n  \
        wavrad scene generate --quads 100000 --seed 3 --out floor100k.mgf\n  \
        wavrad scene generate --quads 300 --out floor300.json\n  \
        wavrad scene generate --quads 1000 --furnace --out furnace1k.json\n  \
        wavrad solve --scene floor300.json --basis haar --eps 1e-3 --max-level 1 --out out/floor300"
    )]
    Generate(GenerateArgs),
}

#[derive(Debug, ClapArgs)]
pub struct GenerateArgs {
    /// Quads to aim for, 100 to 1000000 (the count made is reported; see docs/DESIGN.md).
    #[arg(long, value_parser = parse_quads)]
    pub quads: usize,
    /// Seed of the layout (room sizes, colours, furniture and its places).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Output file, .json or .mgf (written atomically).
    #[arg(long)]
    pub out: PathBuf,
    /// Instead of offices, one closed empty room of 1 m tiles (the count
    /// nearest --quads), every tile emitting 1 and reflecting 0.5: the
    /// furnace, whose exact radiosity is 2 everywhere.
    #[arg(long)]
    pub furnace: bool,
}

/// clap value parser for `--quads`.
fn parse_quads(s: &str) -> Result<usize, String> {
    let (lo, hi) = (generate::MIN_QUADS, generate::MAX_QUADS);
    match s.parse::<usize>() {
        Ok(n) if (lo..=hi).contains(&n) => Ok(n),
        _ => Err(format!("`{s}`: expected a whole number from {lo} to {hi}")),
    }
}

#[derive(Debug, ClapArgs)]
pub struct ConvertArgs {
    /// Built-in scene (parallel, perpendicular, cube, office) or a scene file (.json, .obj or .mgf).
    #[arg(long)]
    pub scene: String,
    /// Output file, .mgf or .json (written atomically).
    #[arg(long)]
    pub out: PathBuf,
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
        Command::Convert(a) => convert(a),
        Command::Generate(a) => generate(a),
    }
}

/// Whether `out` names an MGF file (else JSON); refuses other suffixes and directories.
fn scene_file_kind(out: &std::path::Path) -> anyhow::Result<bool> {
    let lower = out.to_string_lossy().to_ascii_lowercase();
    let mgf = lower.ends_with(".mgf");
    if !mgf && !lower.ends_with(".json") {
        return Err(input_error(format!(
            "--out {}: expected a .mgf or .json file name",
            out.display()
        )));
    }
    if out.is_dir() {
        return Err(input_error(format!(
            "--out {}: is a directory; give the scene file's name",
            out.display()
        )));
    }
    Ok(mgf)
}

fn scene_text(scene: &Scene, mgf: bool) -> String {
    if mgf {
        wavrad::quad::mgf::to_mgf(scene)
    } else {
        scene.to_json() + "\n"
    }
}

fn generate(a: GenerateArgs) -> anyhow::Result<()> {
    let mgf = scene_file_kind(&a.out)?;
    let start = std::time::Instant::now();
    if a.furnace {
        let scene = generate::furnace(a.quads, 1.0, 0.5);
        let text = scene_text(&scene, mgf);
        write_atomic(&a.out, text.as_bytes()).map_err(|e| input_error(format!("--out: {e}")))?;
        super::progress::say(format!(
            "wrote {}: a furnace room of {} quads (asked {}; E = 1, rho = 0.5, exact B = 2)",
            a.out.display(),
            scene.quads.len(),
            a.quads
        ));
        return Ok(());
    }
    let floor = generate::floor(a.quads, a.seed);
    let made = start.elapsed().as_secs_f64();
    let text = scene_text(&floor.scene, mgf);
    write_atomic(&a.out, text.as_bytes()).map_err(|e| input_error(format!("--out: {e}")))?;
    let n = floor.scene.quads.len();
    super::progress::say(format!(
        "wrote {}: {} room{}, {n} quads (asked {}, seed {}); generated in {made:.3} s, written in {:.3} s",
        a.out.display(),
        floor.rooms.len(),
        if floor.rooms.len() == 1 { "" } else { "s" },
        a.quads,
        a.seed,
        start.elapsed().as_secs_f64() - made
    ));
    Ok(())
}

fn convert(a: ConvertArgs) -> anyhow::Result<()> {
    let mgf = scene_file_kind(&a.out)?;
    let scene =
        Scene::by_name_or_path(&a.scene).map_err(|e| input_error(format!("--scene: {e}")))?;
    let text = scene_text(&scene, mgf);
    write_atomic(&a.out, text.as_bytes()).map_err(|e| input_error(format!("--out: {e}")))?;
    eprintln!(
        "wrote {}: scene `{}`, {} quads",
        a.out.display(),
        a.scene,
        scene.quads.len()
    );
    Ok(())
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
