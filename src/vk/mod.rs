//! The Vulkan layer: one module per concept. Only `vk/` and `passes/` call ash.
pub mod barrier;
pub mod device;
pub mod fault;
pub mod pipeline;
pub mod resources;
