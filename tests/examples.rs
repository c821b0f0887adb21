//! The study in `examples/`, run two ways: its `study` function, compiled
//! into this test from the example's own source, and (when `cargo test` has
//! built the examples, as a whole `cargo test` run does) its binary.

#[allow(dead_code)]
#[path = "../examples/basis_comparison.rs"]
mod basis_comparison;

use std::path::PathBuf;

use wavrad::basis::Family;

const EPS: f64 = 1e-5;
const LEVEL: u8 = 2;

#[test]
fn basis_comparison_reaches_each_floor_and_orders_the_bases() {
    let rows = basis_comparison::study(EPS, LEVEL).unwrap();
    assert!(rows.len() >= 6);
    for r in &rows {
        let ratio = r.relative_l1_error / r.floor_l1_error;
        assert!(
            (0.99..1.5).contains(&ratio),
            "{}: error {} against its floor {}",
            r.basis.name(),
            r.relative_l1_error,
            r.floor_l1_error
        );
        assert!(r.links > 0);
    }
    // Within each family, more functions per node give a smaller error.
    for family in [Family::Multiwavelet, Family::Flatlet] {
        let mut of: Vec<_> = rows
            .iter()
            .filter(|r| r.basis.family() == family || r.basis.m() == 1)
            .collect();
        of.sort_by_key(|r| r.basis.m());
        for w in of.windows(2) {
            assert!(
                w[1].relative_l1_error < w[0].relative_l1_error,
                "{} ({}) is not below {} ({})",
                w[1].basis.name(),
                w[1].relative_l1_error,
                w[0].basis.name(),
                w[0].relative_l1_error
            );
        }
    }
}

/// `target/<profile>/examples/basis_comparison`, beside the `wavrad` binary.
fn example_binary() -> PathBuf {
    let bin = PathBuf::from(env!("CARGO_BIN_EXE_wavrad"));
    let dir = bin
        .parent()
        .expect("the binary's directory")
        .join("examples");
    dir.join(format!("basis_comparison{}", std::env::consts::EXE_SUFFIX))
}

#[test]
fn basis_comparison_binary_prints_one_row_per_basis() {
    let exe = example_binary();
    if !exe.exists() {
        eprintln!(
            "{} is not built (cargo test --test examples builds no examples); skipped",
            exe.display()
        );
        return;
    }
    let out = std::process::Command::new(&exe)
        .args([EPS.to_string(), LEVEL.to_string()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("basis,links,relative_l1_error,floor_l1_error,error_over_floor")
    );
    let bases = wavrad::basis::Basis::all();
    for (line, b) in lines.zip(&bases) {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), 5, "{line}");
        assert_eq!(cells[0], b.name(), "{line}");
        let ratio: f64 = cells[4].parse().unwrap();
        assert!((0.99..1.5).contains(&ratio), "{line}");
    }
    assert_eq!(text.lines().count(), 1 + bases.len());
}
