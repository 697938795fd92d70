//! vkao: an explicit-Vulkan reference implementation of hybrid ambient occlusion
//! (Shanmugam & Arikan, "Hardware Accelerated Ambient Occlusion Techniques on GPUs", i3D 2007).
//!
//! - [`gpu`] owns every raw Vulkan lifetime (device, memory, commands, pipelines, timing).
//! - [`scene`] holds the data: meshes, the embedded default scene, the camera.
//! - [`passes`] has one struct per render pass.
//! - [`renderer`] records the passes of a frame in order.
//! - [`output`] writes the files of the output contract; [`app`] runs the CLI's commands.

pub mod animate;
pub mod app;
pub mod bench;
pub mod cli;
pub mod direction_mask;
pub mod error;
pub mod float_image;
pub mod gpu;
pub mod occlusion;
pub mod output;
pub mod params;
pub mod pass_id;
pub mod passes;
pub mod reference;
pub mod renderer;
pub mod scene;
pub mod shader_interface;
pub mod stats;

pub use error::{Error, Result};
pub use pass_id::PassId;
