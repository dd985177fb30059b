//! The outputs, above everything they write: the export formats (JSON, CSV, table, the IMU
//! noise files of Kalibr, VINS-Fusion and OpenVINS), every file written atomically without
//! following links or replacing an input, and the reader of saved outputs (what `plot`
//! redraws).

pub mod budget;
pub mod export;
pub mod kalibr;
pub mod report;
pub mod saved;

pub use export::{write_atomic, Format};
pub use saved::{parse_output, read_output, Output};
