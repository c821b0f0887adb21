//! Studies: one file per figure family. Each returns numbers; the binary and
//! `figures` write them as CSV and plots.

pub mod basis;
pub mod basis_figures;
pub mod bench_suite;
pub mod bench_table;
pub mod convergence;
pub mod explorer;
pub mod figures;
pub mod flatland_figures;
pub mod flatland_solve;
pub mod heightfield;
pub mod mgf_floor;
pub mod notebook;
pub mod office;
pub mod on_growth;
pub mod on_growth_figures;
pub mod projection;
pub mod projection_figures;
pub mod pyramid_figures;
pub mod pyramid_steps;
pub mod quad_bench;
pub mod quad_figures;
pub mod scenes;
pub mod sparsity;
pub mod sparsity_figures;
pub mod time_to_accuracy;
