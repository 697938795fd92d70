//! One struct per pass. Each owns its pipelines and descriptor state and records itself with
//! `record(&self, cmd, &Inputs)`. Convention: a pass leaves every image it wrote ready to be
//! sampled by fragment shaders (`Use::FRAGMENT_SAMPLED`).

pub mod combine;
pub mod denoise;
pub mod display;
pub mod distant;
pub mod fullscreen;
pub mod geometry;
pub mod gtao;
pub mod image_space;
pub mod nd_buffer;
pub mod nd_mips;
pub mod nd_peel;
pub mod sampling_pattern;
pub mod targets;

pub use combine::{CombineConstants, CombinePass};
pub use denoise::DenoisePass;
pub use display::{DisplayInputs, DisplayPass, Panel, ViewBuffer};
pub use distant::{DistantInputs, DistantPass};
pub use gtao::{GtaoConstants, GtaoPass, GtaoVariant};
pub use image_space::{ImageSpaceInputs, ImageSpacePass};
pub use nd_buffer::{NdBufferPass, NdInputs, NdLayer};
pub use nd_mips::NdMipsPass;
pub use nd_peel::NdPeelPass;
