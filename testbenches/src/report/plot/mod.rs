//! The report's plots, one file each, drawn with the pieces in `chart`.

mod chart;
mod error_vs_speed;
mod labels;
mod speed_vs_timing;

pub use error_vs_speed::plot_error_vs_speed;
pub use labels::place_labels;
pub use speed_vs_timing::plot_speed_vs_timing_error;
