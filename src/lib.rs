//! amd_ao: AMD's High Definition Ambient Occlusion (HDAO) on Vulkan, as a C-ABI drop-in for
//! AMD's AMD_AO library.
//!
//! The flow: `AO_DESC` (C, `ffi/desc.rs`) → `ffi/` checks pointers and catches panics →
//! `settings.rs` validates the value fields into `Settings` → `context.rs` owns the Vulkan side
//! (Initialize / Resize / Render) → `passes/` records each pass → `vk/` wraps ash.
//! `hdao.rs` holds the kernel's constants shared with the CPU reference in `testkit/`.

pub mod capture;
pub mod context;
pub mod error;
pub mod ffi;
pub mod hdao;
pub mod log;
pub mod patterns;
pub mod host;
pub mod passes;
pub mod plan;
pub mod presets;
pub mod settings;
pub mod shaders;
pub mod vk;

#[cfg(feature = "testkit")]
pub mod testkit;

pub use error::{AoError, AoResult};
pub use ffi::desc::*;
