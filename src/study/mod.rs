//! Studies: one file per figure family. Each returns numbers; the binary and
//! `figures` write them as CSV and plots.

pub mod basis;
pub mod figures;
pub mod flatland_figures;
pub mod flatland_solve;
pub mod notebook;
pub mod sparsity;
pub mod convergence;
pub mod quad_bench;
pub mod heightfield;
pub mod quad_figures;
