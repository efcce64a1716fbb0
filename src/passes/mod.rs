//! The passes: the compute kernels' shared machinery (`kernel`), their push constants
//! (`hdao`, `layers`) and the graphics output pass (`output`).
pub mod hdao;
pub mod kernel;
pub mod layers;
pub mod output;
