//! The only module that owns raw Vulkan lifetimes.
//!
//! # Destruction rule
//! Every Vulkan object is owned by exactly one Rust value and destroyed in that value's `Drop`.
//! Each such value holds an `Arc<Device>`, so the device (and instance) outlive every child.
//! Owners whose objects may still be in use by the GPU (the renderer) wait for the device to be
//! idle in their own `Drop`, before their fields are dropped. Nothing is freed by a destroy list
//! at the end of `main`, so an early `?` return cannot leak or double-free.

pub mod barrier;
pub mod buffer;
pub mod commands;
pub mod descriptors;
pub mod device;
pub mod image;
pub mod instance;
pub mod pipeline;
pub mod probe;
pub mod readback;
pub mod shaders;
pub mod swapchain;
pub mod timer;

pub use buffer::Buffer;
pub use commands::CommandContext;
pub use device::{Device, DeviceInfo, DeviceOptions};
pub use image::Image;
pub use instance::{list_devices, DeviceSummary};
pub use swapchain::Swapchain;
pub use timer::{GpuTimer, PassTiming};
