//! Basis shapes and filters (§4, §7.1, Figs 2–4).

use crate::basis::{Basis, Family};
use crate::io::fmt_f64;

/// One caption line: the family and each detail's vanishing moments.
pub fn basis_caption(basis: &Basis) -> String {
    let m = basis.m();
    match basis.family() {
        Family::Multiwavelet if m == 1 => {
            "Haar (= M1 = F1): box φ, ψ with 1 vanishing moment".to_string()
        }
        Family::Multiwavelet => format!(
            "M{m}: Legendre φ of degree < {m}; ψ_j has {} vanishing moments (Alpert)",
            (0..m).map(|j| (m + j).to_string()).collect::<Vec<_>>().join(", ")
        ),
        Family::Flatlet => format!(
            "F{m}: {m} boxes per node; every ψ has {m} vanishing moments (Gram polynomials of degree {}..{})",
            m,
            2 * m - 1
        ),
    }
}

/// `matrix,row,col,value` rows for S and D = S^-T.
pub fn filter_rows(basis: &Basis) -> Vec<Vec<String>> {
    let mut rows = Vec::new();
    for (name, mat) in [("S", basis.synthesis()), ("D", basis.dual())] {
        for ((r, c), v) in mat.indexed_iter() {
            rows.push(vec![
                name.to_string(),
                r.to_string(),
                c.to_string(),
                fmt_f64(*v),
            ]);
        }
    }
    rows
}
