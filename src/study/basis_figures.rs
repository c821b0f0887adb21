//! Figs 2–4: the Haar construction and the shapes of the bases, with
//! their CSVs.

use std::path::Path;

use super::basis::basis_caption;
use super::notebook::Entry;
use crate::basis::Basis;
use crate::io::{fmt_f64, write_csv_atomic};
use crate::plot::{basis_plot, haar_construction_plot};

/// Samples of φ and ψ on the unit node: `s, phi_1.., psi_1..`.
fn shape_rows(basis: &Basis, samples: usize) -> (Vec<String>, Vec<Vec<String>>) {
    let m = basis.m();
    let mut header = vec!["s".to_string()];
    header.extend((1..=m).map(|j| format!("phi_{j}")));
    header.extend((1..=m).map(|j| format!("psi_{j}")));
    let (mut p, mut q) = (vec![0.0; m], vec![0.0; m]);
    let rows = (0..samples)
        .map(|i| {
            let s = (i as f64 + 0.5) / samples as f64;
            basis.eval_phi(s, &mut p);
            basis.eval_psi(s, &mut q);
            let mut r = vec![fmt_f64(s)];
            r.extend(p.iter().chain(&q).map(|&x| fmt_f64(x)));
            r
        })
        .collect();
    (header, rows)
}

fn write_table(path: &Path, header: &[String], rows: Vec<Vec<String>>) -> anyhow::Result<()> {
    let h: Vec<&str> = header.iter().map(String::as_str).collect();
    write_csv_atomic(path, Some(&h), rows)?;
    Ok(())
}

/// Writes Fig 2 (the Haar construction) and Figs 3–4 with the extra M3 and
/// F3 (the basis shapes), each PNG with its CSV; returns their entries in
/// page order.
pub fn figures(out: &Path) -> anyhow::Result<Vec<Entry>> {
    let mut entries = Vec::new();
    // Fig 2: the Haar construction from 8 boxes.
    haar_construction_plot(&out.join("fig02_haar_construction.png"), 8)?;
    let haar = Basis::from_name("haar")?;
    let mut rows = Vec::new();
    for level in 0..=3u32 {
        for j in 0..(1u32 << level) {
            let w = 0.5f64.powi(level as i32);
            let h = 2f64.powf(level as f64 / 2.0);
            rows.push(vec![
                level.to_string(),
                j.to_string(),
                fmt_f64(j as f64 * w),
                fmt_f64((j + 1) as f64 * w),
                fmt_f64(h),
            ]);
        }
    }
    write_table(
        &out.join("fig02_haar_construction.csv"),
        &["level", "index", "from", "to", "height"].map(String::from),
        rows,
    )?;
    entries.push(Entry {
        image: "fig02_haar_construction.png".into(),
        csv: vec!["fig02_haar_construction.csv".into()],
        title: "Fig 2: the Haar construction".into(),
        paper: "Eight boxes at resolution 8 are turned, by pairwise averaging (h) and differencing (g), \
                into the overall average φ0 and the differences ψ of every level."
            .into(),
        measured: format!(
            "Boxes φ(i,j) = 2^(i/2) on [j/2^i, (j+1)/2^i) for levels 0–3 (heights in the CSV). {}",
            basis_caption(&haar)
        ),
        command: "wavrad basis --basis haar --out out/basis_haar".into(),
    });
    // Figs 3–4 and extras: basis shapes.
    // Page order: Fig 3 (M2) with its extra M3, then Fig 4 (F2) with its extra F3.
    for (fig, name) in [
        ("fig03", "m2"),
        ("fig03", "m3"),
        ("fig04", "f2"),
        ("fig04", "f3"),
    ] {
        let basis = Basis::from_name(name)?;
        let stem = format!("{fig}_{name}_basis");
        basis_plot(
            &out.join(format!("{stem}.png")),
            &basis,
            &basis_caption(&basis),
        )?;
        let (header, rows) = shape_rows(&basis, 400);
        write_table(&out.join(format!("{stem}.csv")), &header, rows)?;
        let paper = match name {
            "m2" => {
                "Fig 3: the M2 construction; the smooth shapes are the first two Legendre \
                     polynomials, and both detail shapes have two vanishing moments."
            }
            "f2" => {
                "Fig 4: the F2 construction; two boxes per node, and two piecewise-constant \
                     detail shapes, both with two vanishing moments."
            }
            "m3" => "(extra) M3: three Legendre polynomials and three details (not in the paper).",
            _ => "(extra) F3: three boxes and three details (not in the paper).",
        };
        entries.push(Entry {
            image: format!("{stem}.png"),
            csv: vec![format!("{stem}.csv")],
            title: match name {
                "m2" => "Fig 3: the M2 basis".to_string(),
                "f2" => "Fig 4: the F2 basis".to_string(),
                _ => format!(
                    "(extra, beside {}) the {} basis",
                    if fig == "fig03" { "Fig 3" } else { "Fig 4" },
                    name.to_uppercase()
                ),
            },
            paper: paper.into(),
            measured: format!(
                "{} Tests check orthonormality (M_M), vanishing moments and S·Dᵀ = I to 1e-12.",
                basis_caption(&basis)
            ),
            command: format!("wavrad basis --basis {name} --out out/basis_{name}"),
        });
    }
    Ok(entries)
}
