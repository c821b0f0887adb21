//! Basis shapes and filters (§4, §7.1, Figs 2–4).

use crate::basis::Basis;
use crate::io::fmt_f64;

/// One caption line: the family and each detail's vanishing moments
/// ([`Basis::caption`]).
pub fn basis_caption(basis: &Basis) -> String {
    basis.caption()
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
