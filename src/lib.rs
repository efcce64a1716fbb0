//! amd_ao: AMD's High Definition Ambient Occlusion (HDAO) on Vulkan, as a C-ABI drop-in for
//! AMD's AMD_AO library.
//!
//! The flow: `AO_DESC` (C, `ffi/desc.rs`) → `ffi/` checks pointers and catches panics →
//! `settings.rs` validates the value fields into `Settings` → `plan/` decides from them what
//! runs (pure data: passes, kernels, specializations, sizes) → `context/` owns the Vulkan side
//! (Initialize / Resize / Render, and the host-memory path) → `passes/` build their sets and
//! record → `vk/` wraps ash. The core never calls the C boundary; `ffi/` calls the core.
//! `hdao.rs` holds the kernel's constants shared with the CPU reference in `testkit/`.

pub mod capture;
pub mod context;
pub mod error;
pub mod ffi;
pub mod hdao;
pub mod log;
pub mod patterns;
pub mod passes;
pub mod plan;
pub mod presets;
pub mod projection;
pub mod settings;
pub mod shaders;
pub mod vk;

#[cfg(feature = "testkit")]
pub mod testkit;

pub use error::{AoError, AoResult};
pub use ffi::desc::*;
