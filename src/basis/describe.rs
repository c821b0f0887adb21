//! How a basis is named and described on figures and captions.

use super::{Basis, Family};

impl Basis {
    /// True for Haar (= M1 = F1), whose construction from boxes has a figure
    /// of its own (Fig 2).
    pub fn is_haar(&self) -> bool {
        self.m == 1
    }

    /// The display name: `Haar`, `M2`, `F3`, …
    pub fn display_name(&self) -> String {
        if self.is_haar() {
            "Haar".to_string()
        } else {
            self.name.to_ascii_uppercase()
        }
    }

    /// What the smooth functions are, for figure titles.
    pub fn family_description(&self) -> &'static str {
        match self.family {
            _ if self.is_haar() => "piecewise constant, Haar",
            Family::Multiwavelet => "multiwavelet: Legendre polynomials",
            Family::Flatlet => "flatlet: piecewise constant boxes",
        }
    }

    /// One caption line: the family and each detail's vanishing moments.
    pub fn caption(&self) -> String {
        let m = self.m;
        match self.family {
            _ if self.is_haar() => {
                "Haar (= M1 = F1): box φ, ψ with 1 vanishing moment".to_string()
            }
            Family::Multiwavelet => format!(
                "M{m}: Legendre φ of degree < {m}; ψ_j has {} vanishing moments (Alpert)",
                (0..m)
                    .map(|j| self.vanishing_moments(j).to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            Family::Flatlet => format!(
                "F{m}: {m} boxes per node; every ψ has {m} vanishing moments (Gram polynomials of degree {}..{})",
                m,
                2 * m - 1
            ),
        }
    }
}
