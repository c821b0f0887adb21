//! Figures as PNG files: dot plots of matrices (Figs 5–7), basis shapes
//! (Figs 2–4) and line plots with optional log axes (Figs 9–11).
//!
//! Every figure is rendered into an in-memory RGB buffer with plotters'
//! [`BitMapBackend::with_buffer`], encoded as PNG with the `image` crate and
//! written with [`crate::io::write_atomic`], so no half-written PNG ever
//! exists. Text uses DejaVu Sans, embedded through the `dejavu` crate and
//! registered with plotters once per process, so the pictures do not depend
//! on the fonts installed on the machine.
//!
//! The submodules hold one plot family each:
//! - [`dots`]: [`dot_plot`], [`dot_plot_with`] — one dot per matrix entry, its area by
//!   a stated [`DotScale`] (log over six decades by default), its sign by colour;
//! - [`shapes`]: [`basis_plot`], [`haar_construction_plot`] — φ and ψ on the node;
//! - [`lines`]: [`line_plot`] — curves with legend, notes and log axes;
//! - [`links`]: [`links_plot`] — interaction patterns of links (Fig 8);
//! - [`squares`]: [`squares_plot`] — valued squares in the (s, t) square (links, supports);
//! - [`panels`]: [`panel_grid_plot`] — a grid of small styled line plots;
//! - [`picture`]: [`image_plot`] — grey images of scalar fields (Fig 12);
//! - [`heightfield`]: [`heightfield_plot`] — 3D surface plots (Fig 13).

mod axis;
mod boxes;
mod canvas;
pub mod dots;
mod dots_decor;
mod dots_layout;
mod dots_scale;
mod field;
pub mod heightfield;
mod line_spec;
pub mod lines;
pub mod links;
pub mod panels;
pub mod picture;
pub mod pyramid;
mod raster;
pub mod shapes;
pub mod squares;
mod stroke;

pub use canvas::{ensure_fonts, PlotError};
pub use dots::{
    dot_plot, dot_plot_png, dot_plot_size, dot_plot_size_for, dot_plot_with, dot_plot_with_blocks,
    DotLayout, DotPlot, DotPlotOptions, DotScale, PixelRect,
};
pub use heightfield::{heightfield_plot, heightfield_plot_size, HeightPanel, HeightfieldPlot};
pub use lines::{line_plot, Corner, LinePlot, Series};
pub use links::{links_plot, links_plot_size, LinkRect, LinksPlot};
pub use panels::{panel_grid_plot, panel_grid_size, Curve, Panel, PanelGrid, Stroke};
pub use picture::{image_plot, image_plot_size, ImagePanel, ImagePlot};
pub use shapes::{basis_plot, basis_plot_size, haar_construction_plot, haar_construction_size};
pub use squares::{squares_plot, squares_plot_size, Patch, SquarePanel, SquaresPlot};
