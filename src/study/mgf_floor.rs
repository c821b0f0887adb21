//! A large MGF scene of wavrad's own: a generated floor of furnished
//! offices written as MGF, read back through the MGF reader, solved with
//! clustering and rendered from the basis functions
//! (`mgf_floor_m2.png`, `mgf_floor_m2.csv`).

use std::path::Path;
use std::time::Instant;

use super::notebook::Entry;
use super::office::render_png_from;
use crate::basis::Basis;
use crate::io::{fmt_f64, write_atomic, write_csv_atomic};
use crate::quad::{generate, mgf, Options};
use crate::render::Camera;

/// Quads of the floor: 5 000 (1 000 under `quick`).
pub fn floor_quads(quick: bool) -> usize {
    if quick {
        1000
    } else {
        5000
    }
}

/// The figure: generate, write MGF, read it back, solve (M2, eps = 1e-3,
/// L = 2, clusters on) and render 800×600 (400×300 under `quick`) from a
/// corner of the first room.
pub fn figure(out: &Path, quick: bool, progress: &mut dyn FnMut(String)) -> anyhow::Result<Entry> {
    let quads = floor_quads(quick);
    let (w, h, spp) = if quick { (400, 300, 4) } else { (800, 600, 4) };
    let (eps, level) = (1e-3, 2u8);
    progress(format!("a floor of {quads} quads, through MGF"));
    let t = Instant::now();
    let floor = generate::floor(quads, 0);
    let generate_seconds = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let text = mgf::to_mgf(&floor.scene);
    let write_seconds = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let name = format!("floor{quads}.mgf");
    let imported = mgf::parse(&text, &name, Path::new("."))?;
    let read_seconds = t.elapsed().as_secs_f64();
    let scene = imported.scene;
    anyhow::ensure!(
        scene.quads.len() >= floor.scene.quads.len(),
        "the MGF floor read back {} faces of {}",
        scene.quads.len(),
        floor.scene.quads.len()
    );
    progress(format!(
        "M2, eps = {}, L = {level}, clustered",
        fmt_f64(eps)
    ));
    let options = Options {
        eps,
        max_level: level,
        clusters: crate::hierarchy::ClusterMode::On,
        ..Options::new(name.clone(), Basis::from_name("m2")?)
    };
    let t = Instant::now();
    let solved = crate::quad::solve(&scene, &options)?;
    let solve_seconds = t.elapsed().as_secs_f64();
    // From the south-west corner of the first room, towards the far corner.
    let room = &floor.rooms[0];
    let (lo, hi) = (room.lo, room.hi);
    let camera = Camera::new(
        [lo[0] + 0.3, lo[1] + 0.3, 2.2],
        [hi[0] - 0.5, hi[1] - 0.5, 0.6],
        [0.0, 0.0, 1.0],
        65.0,
    )?;
    progress(format!("rendering {w}×{h}, {spp} samples per pixel"));
    let pic = render_png_from(&scene, &solved.result.channels, Some(camera), w, h, spp)?;
    write_atomic(&out.join("mgf_floor_m2.png"), &pic.png)?;
    let s = &solved.stats;
    let k = s.links_by_kind;
    let rows: Vec<(&str, String)> = vec![
        ("faces", scene.quads.len().to_string()),
        ("rooms", floor.rooms.len().to_string()),
        ("mgf_bytes", text.len().to_string()),
        ("generate_seconds", format!("{generate_seconds:.3}")),
        ("write_mgf_seconds", format!("{write_seconds:.3}")),
        ("read_mgf_seconds", format!("{read_seconds:.3}")),
        ("basis", "m2".into()),
        ("eps", fmt_f64(eps)),
        ("max_level", level.to_string()),
        ("clusters", "on".into()),
        ("links", s.work.links.to_string()),
        ("cluster_cluster", k.cluster_cluster.to_string()),
        ("cluster_surface", k.cluster_surface.to_string()),
        ("surface_cluster", k.surface_cluster.to_string()),
        ("surface_surface", k.surface_surface.to_string()),
        ("refine_seconds", format!("{:.3}", s.work.refine_seconds)),
        ("solve_seconds", format!("{:.3}", s.work.solve_seconds)),
        ("refine_solve_wall_seconds", format!("{solve_seconds:.3}")),
        ("converged", s.converged.to_string()),
        ("width", w.to_string()),
        ("height", h.to_string()),
        ("spp", spp.to_string()),
        ("render_seconds", format!("{:.3}", pic.seconds)),
        ("camera", pic.camera.clone()),
        ("threads", rayon::current_num_threads().to_string()),
    ];
    write_csv_atomic(
        &out.join("mgf_floor_m2.csv"),
        Some(&["key", "value"]),
        rows.iter().map(|(k, v)| vec![k.to_string(), v.clone()]),
    )?;
    Ok(Entry {
        image: "mgf_floor_m2.png".into(),
        csv: vec!["mgf_floor_m2.csv".into()],
        title: format!("A generated floor of {} faces, through MGF, clustered", scene.quads.len()),
        paper: "Not in the paper: a scene of thousands of surfaces, which needs clustering (issue #14). \
                wavrad generates a floor of furnished closed offices, writes it as MGF, reads the MGF back and \
                solves it with the cluster hierarchy; the picture is the first room."
            .into(),
        measured: format!(
            "{} faces in {} rooms ({} bytes of MGF; generated in {generate_seconds:.2} s, written in \
             {write_seconds:.2} s, read in {read_seconds:.2} s). M2 at eps = {}, L = {level}, clusters on: {} links \
             (cluster–cluster {}, cluster–surface {}, surface–cluster {}, surface–surface {}), refine {:.1} s + \
             solve {:.1} s ({solve_seconds:.1} s with the checks); rendered {w}×{h} with {spp} samples per pixel in \
             {:.2} s.",
            scene.quads.len(),
            floor.rooms.len(),
            text.len(),
            fmt_f64(eps),
            s.work.links,
            k.cluster_cluster,
            k.cluster_surface,
            k.surface_cluster,
            k.surface_surface,
            s.work.refine_seconds,
            s.work.solve_seconds,
            pic.seconds
        ),
        command: "wavrad figures --only large-scene".into(),
    })
}
