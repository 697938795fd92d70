//! CPU ground truth and image metrics: the numbers every GPU pass is checked against.
//!
//! - [`render_reference`] ray-traces ambient occlusion of the same scene and camera as the GPU
//!   renderer (paper eq. 1, Monte-Carlo with cosine-weighted rays), through a BVH of our own
//!   (`bvh.rs`) over triangles and exact spheres; [`write_reference_outputs`] writes its files.
//! - [`compare`] / [`compare_files`] measure two AO images against each other over a mask
//!   (MAE, RMSE, PSNR, SSIM), and [`write_error_image`] shows where they differ.
//!
//! Conventions follow DESIGN §2: pixel centres at `(col + 0.5, row + 0.5)`, images hold
//! accessibility (1 = open), distances are world units.

mod bvh;
mod diff;
mod metrics;
mod outputs;
mod raytrace;
mod sampling;
mod spheres;
mod tracer;
mod triangles;

pub use diff::{compare_files, read_mask_png, write_error_image, Mask, DIFF_SCALE};
pub use metrics::{compare, erode_mask, Metrics};
pub use outputs::write_reference_outputs;
pub use raytrace::{render_reference, NormalMode, ReferenceImage, ReferenceSettings, MAX_RAYS};
pub use tracer::ReferenceGeometry;
