//! One file per pass: its resources, its pipeline, its `record`.
pub mod hdao;
pub mod output;
