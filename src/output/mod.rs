//! Edges (layer 6): plots ([`plot`]: PNG/SVG through plotters, CSV columns; [`heatmap`]: maps) and the drawing of
//! the paper's figures and the sweep maps from computed data ([`figures`]).

pub mod contract;
pub mod export;
pub mod figures;
pub mod heatmap;
pub mod plot;
mod supersample;
pub mod sweep_dir;
