//! The bandwidth model: an analytic count of the bytes each pass reads and writes, so a pass's
//! time can be read as achieved GB/s and compared with the device's copy bandwidth.
//!
//! It counts what a straightforward implementation moves, per pass:
//! - attachments: clears as full writes, every depth test as a 4-byte read plus a 4-byte write,
//!   colour writes at their (write-masked) size, additive blending as read + write;
//! - texture taps: texel size × taps, the image-space taps from each pixel's own sample count
//!   (the same rule as the shader, from the front layer's depth);
//! - buffers: vertex and index data once per draw, spheres once per instance.
//!
//! Caches make real traffic lower (the sampling pattern and neighbouring ND texels are shared
//! between pixels), so the achieved "GB/s" can exceed DRAM bandwidth: it is a model, stated as such.

use serde::Serialize;

use crate::float_image::FloatImage;
use crate::params::{guard_band_pixels, AoParams, DistantAccumulation, DistantMode};
use crate::pass_id::PassId;
use crate::passes::denoise::DENOISE_RADIUS;
use crate::passes::gtao::{gtao_max_slices, gtao_pixel_slices, gtao_slices, GTAO_STEPS};
use crate::scene::camera::Camera;
use crate::shader_interface::ND_MIP_LEVELS;

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct Traffic {
    pub bytes_read: u64,
    pub bytes_written: u64,
}

/// What the model needs to know about one frame.
#[derive(Clone, Copy)]
pub struct FrameShape<'a> {
    pub camera: &'a Camera,
    pub params: &'a AoParams,
    /// Linear depth of the front layer (0 = background), from the frame's readback.
    pub front_depth: &'a FloatImage,
    pub vertex_bytes: u64,
    pub index_bytes: u64,
    pub spheres: u64,
}

const ND_TEXEL: u64 = 16; // both layers
const ND_HALF: u64 = 8; // one layer, write-masked
const PEEL_TEXEL: u64 = 8; // the peeled layers' two depths
const PATTERN_TEXEL: u64 = 8;
const DEPTH: u64 = 4;
const ALBEDO: u64 = 4;
const AO_LOCAL: u64 = 2;
const AO_DISTANT: u64 = 4;
const MASK_TEXEL: u64 = 16; // 128 directions, one bit each
const AO_COMBINED: u64 = 2;
const FINAL: u64 = 4;
const SPHERE: u64 = 16;

impl FrameShape<'_> {
    /// Pixels of the picture: what every pass after the ND-buffer shades.
    fn pixels(&self) -> u64 {
        self.front_depth.pixels.len() as u64
    }

    /// The whole frame's size, guard band included: what the ND-buffer and its pyramid cover.
    fn frame_size(&self) -> (u32, u32) {
        let border = guard_band_pixels(self.params.guard_band, self.camera.height);
        (self.camera.width + 2 * border, self.camera.height + 2 * border)
    }

    fn frame_pixels(&self) -> u64 {
        let (w, h) = self.frame_size();
        u64::from(w) * u64::from(h)
    }

    /// Receivers of the distant pass: one per pixel, or per block at reduced resolution (the
    /// guard band is a whole number of blocks, so the picture's blocks are its own).
    fn distant_pixels(&self) -> u64 {
        let factor = self.params.distant_resolution.factor();
        u64::from(self.camera.width.div_ceil(factor)) * u64::from(self.camera.height.div_ceil(factor))
    }

    fn distant_accumulator_bytes(&self) -> u64 {
        match self.params.distant_accumulation {
            DistantAccumulation::Bitmask => MASK_TEXEL,
            DistantAccumulation::Add | DistantAccumulation::Multiply => AO_DISTANT,
        }
    }

    fn covered(&self) -> u64 {
        self.front_depth.pixels.iter().filter(|d| **d > 0.0).count() as u64
    }

    /// Σ over covered pixels of `per_pixel(R)`, R the pixel's r_far disc radius in pixels (from
    /// the front layer's depth, as the local passes compute it).
    fn sum_over_discs(&self, per_pixel: impl Fn(f32) -> u64) -> u64 {
        let disc_px_at_unit_depth = self.params.r_far * self.camera.pixel_focal();
        self.front_depth
            .pixels
            .iter()
            .filter(|d| **d > 0.0)
            .map(|depth| per_pixel(disc_px_at_unit_depth / depth))
            .sum()
    }

    /// Σ over covered pixels of the image-space sample count m (same rule as
    /// `glsl/include/image_space_taps.glsl`).
    pub fn image_space_samples(&self) -> u64 {
        let max_samples = self.params.max_samples as f32;
        self.sum_over_discs(|radius_px| {
            (std::f32::consts::PI * radius_px * radius_px).ceil().min(max_samples) as u64
        })
    }

    /// Σ over covered pixels of GTAO's taps, 2 · steps per slice, each pixel's slices from its
    /// r_far disc (the same rule as `glsl/gtao.frag`).
    pub fn gtao_taps(&self) -> u64 {
        let slices = gtao_slices(self.params.max_samples);
        let max_slices = gtao_max_slices(self.params);
        self.sum_over_discs(|disc_px| {
            u64::from(2 * GTAO_STEPS * gtao_pixel_slices(slices, max_slices, disc_px))
        })
    }

    /// ND-buffer taps of the frame's local pass (Σ over covered pixels), the budget that
    /// `max_samples` sets for both local methods; `None` for other passes.
    pub fn taps(&self, pass: PassId) -> Option<u64> {
        match pass {
            PassId::ImageSpace | PassId::FetchProbe => Some(self.image_space_samples()),
            PassId::Gtao => Some(self.gtao_taps()),
            PassId::VertexUpdate
            | PassId::NdFront
            | PassId::NdBack
            | PassId::NdPeel
            | PassId::NdMips
            | PassId::Denoise
            | PassId::Distant
            | PassId::DistantResolve
            | PassId::DistantUpsample
            | PassId::DistantDenoise
            | PassId::Combine
            | PassId::Display
            | PassId::CopyProbe => None,
        }
    }

    /// Modelled traffic of pass `name` given its fragment-shader invocation count (when the
    /// device reports one; without it, one invocation per pixel is assumed for geometry).
    pub fn traffic(&self, pass: PassId, fragments: Option<u64>) -> Traffic {
        let pixels = self.pixels();
        let fragments = fragments.unwrap_or(pixels);
        let geometry = self.vertex_bytes + self.index_bytes;
        match pass {
            PassId::VertexUpdate => {
                Traffic { bytes_read: self.vertex_bytes, bytes_written: self.vertex_bytes }
            }
            // The ND-buffer covers the whole frame, guard band included.
            PassId::NdFront => Traffic {
                bytes_read: geometry + fragments * DEPTH,
                bytes_written: self.frame_pixels() * (ND_TEXEL + ALBEDO + DEPTH)
                    + fragments * (DEPTH + ND_HALF + ALBEDO),
            },
            PassId::NdBack => Traffic {
                bytes_read: geometry + fragments * DEPTH + self.frame_pixels() * ND_TEXEL,
                bytes_written: self.frame_pixels() * (ND_TEXEL + DEPTH) + fragments * (DEPTH + ND_HALF),
            },
            // Two more geometry passes (front and back faces), each reading the depth its
            // fragments must lie behind and its depth test, writing a depth to both.
            PassId::NdPeel => Traffic {
                bytes_read: 2 * geometry + fragments * 2 * DEPTH,
                bytes_written: self.frame_pixels() * (PEEL_TEXEL + 2 * DEPTH) + fragments * 2 * DEPTH,
            },
            // GTAO makes the same kind of taps (one 16-byte ND texel each, no pattern texel),
            // 2 · slices · steps per covered pixel; with the peeled layers, at most each tap
            // also reads their two depths (the shader reads them only for the taps that may
            // have a hidden solid in reach: an upper bound, as the narrow test's extra fetches
            // of the candidates are left out).
            PassId::Gtao => {
                let per_tap = ND_TEXEL + if self.params.gtao_peel { PEEL_TEXEL } else { 0 };
                Traffic {
                    bytes_read: pixels * ND_TEXEL + self.taps(pass).unwrap_or(0) * per_tap,
                    bytes_written: pixels * AO_LOCAL,
                }
            }
            PassId::ImageSpace | PassId::FetchProbe => Traffic {
                bytes_read: pixels * ND_TEXEL + self.image_space_samples() * (PATTERN_TEXEL + ND_TEXEL),
                bytes_written: pixels * AO_LOCAL,
            },
            // Each level reads one texel below per texel (more at silhouettes) and writes one.
            PassId::NdMips => {
                let texels: u64 = (1..=ND_MIP_LEVELS)
                    .map(|k| {
                        let (w, h) = self.frame_size();
                        let (w, h) = (w >> k, h >> k);
                        u64::from(w.max(1)) * u64::from(h.max(1))
                    })
                    .sum();
                Traffic { bytes_read: texels * ND_TEXEL, bytes_written: texels * ND_TEXEL }
            }
            // The filter's two directions shade only pixels with a surface (a depth test), each
            // reading its own and its taps' ND texels and values; the clears write every pixel.
            PassId::Denoise => {
                let taps = 2 * DENOISE_RADIUS as u64;
                Traffic {
                    bytes_read: 2 * self.covered() * (1 + taps) * (ND_TEXEL + AO_LOCAL),
                    bytes_written: 2 * pixels * AO_LOCAL,
                }
            }
            // The accumulator is the R32 sum, or for the union of occluders the 16-byte mask
            // (a logic-op fragment reads and writes it like a blended one).
            PassId::Distant => {
                let accumulator = self.distant_accumulator_bytes();
                // At reduced resolution one receiver stands for a block of pixels.
                let pixels = self.distant_pixels();
                match self.params.distant {
                    DistantMode::Gather => Traffic {
                        bytes_read: pixels * ND_TEXEL
                            + self.covered() / u64::from(self.params.distant_resolution.factor().pow(2))
                                * self.spheres
                                * SPHERE,
                        bytes_written: pixels * accumulator,
                    },
                    // At reduced resolution the billboards' depth test reads each block's
                    // receiver depth, which a full-screen step writes first.
                    DistantMode::Scatter | DistantMode::Off => {
                        let reduced = if self.params.distant_resolution.factor() > 1 { pixels } else { 0 };
                        Traffic {
                            bytes_read: self.spheres * 4 * SPHERE
                                + fragments * (ND_TEXEL + accumulator)
                                + reduced * ND_TEXEL,
                            bytes_written: pixels * accumulator + fragments * accumulator + reduced * DEPTH,
                        }
                    }
                }
            }
            PassId::DistantResolve => {
                let pixels = self.distant_pixels();
                Traffic { bytes_read: pixels * MASK_TEXEL, bytes_written: pixels * AO_DISTANT }
            }
            // Per pixel with a surface (a depth test) its ND texel and 4×4 low-resolution taps,
            // each an ND texel (the tap's receiver) and a value; the clear writes every pixel.
            PassId::DistantUpsample => Traffic {
                bytes_read: self.covered() * (ND_TEXEL + 16 * (ND_TEXEL + AO_DISTANT)),
                bytes_written: pixels * AO_DISTANT,
            },
            // The denoise filter's two directions, on the R32 occlusion, as for the local term.
            PassId::DistantDenoise => {
                let taps = 2 * DENOISE_RADIUS as u64;
                Traffic {
                    bytes_read: 2 * self.covered() * (1 + taps) * (ND_TEXEL + AO_DISTANT),
                    bytes_written: pixels * (AO_LOCAL + AO_DISTANT),
                }
            }
            PassId::Combine => Traffic {
                bytes_read: pixels * ND_TEXEL + self.covered() * (AO_LOCAL + AO_DISTANT + ALBEDO),
                bytes_written: pixels * (AO_COMBINED + FINAL),
            },
            // The viewer's: one target texel (at most 16 B, the ND texel) and the panel's cells
            // read, the view written, then copied (read and written again) to the swapchain.
            PassId::Display => {
                Traffic { bytes_read: pixels * (ND_TEXEL + FINAL), bytes_written: 2 * pixels * FINAL }
            }
            // Not a frame pass: the copy probe reports its own bandwidth.
            PassId::CopyProbe => Traffic::default(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    /// A 4 × 2 picture looking down −z from 5 units away, 60° field of view: f = P11 · h/2 =
    /// (1/tan 30°) · 1 = 1.732 pixels per unit at depth 1.
    fn four_by_two_camera() -> Camera {
        Camera::look_at(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, Vec3::Y, 60.0, 0.1, 10.0, 4, 2).unwrap()
    }

    #[test]
    fn byte_counts_for_a_known_configuration() {
        let camera = four_by_two_camera();
        let scene = crate::scene::builtin_scene("sphere").unwrap();
        let params =
            AoParams { r_far: 0.05, max_samples: 36, guard_band: 0.0, ..AoParams::defaults_for(&scene) };
        // Two covered pixels at depth 5 (the others background).
        let depth = FloatImage::new(4, 2, vec![0.0, 5.0, 5.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let shape = FrameShape {
            camera: &camera,
            params: &params,
            front_depth: &depth,
            vertex_bytes: 240,
            index_bytes: 120,
            spheres: 3,
        };
        // R = r_far · f / depth, f = P11 · h/2 = (1/tan 30°) · 1 = 1.732: R = 0.0173 px, m = ⌈πR²⌉ = 1.
        assert_eq!(shape.image_space_samples(), 2);
        let image_space = shape.traffic(PassId::ImageSpace, None);
        assert_eq!(image_space.bytes_read, 8 * 16 + 2 * (8 + 16));
        assert_eq!(image_space.bytes_written, 8 * 2);
        let front = shape.traffic(PassId::NdFront, Some(5));
        assert_eq!(front.bytes_read, 360 + 5 * 4);
        assert_eq!(front.bytes_written, 8 * 24 + 5 * 16);
        // A guard band: the ND-buffer covers the wider frame (8 px on each side: 20 × 18),
        // the passes after it the picture only.
        let banded = AoParams { guard_band: 0.2, ..params.clone() };
        let banded_shape = FrameShape { params: &banded, ..shape };
        assert_eq!(banded_shape.traffic(PassId::NdFront, Some(5)).bytes_written, 20 * 18 * 24 + 5 * 16);
        assert_eq!(banded_shape.traffic(PassId::ImageSpace, None), image_space);
        // The union of occluders (default): 16-byte mask texels; the resolve reads them once.
        let distant = shape.traffic(PassId::Distant, Some(10));
        assert_eq!(distant.bytes_read, 3 * 64 + 10 * (16 + 16));
        assert_eq!(distant.bytes_written, 8 * 16 + 10 * 16);
        let resolve = shape.traffic(PassId::DistantResolve, None);
        assert_eq!(resolve, Traffic { bytes_read: 8 * 16, bytes_written: 8 * 4 });
        let combine = shape.traffic(PassId::Combine, None);
        assert_eq!(combine, Traffic { bytes_read: 8 * 16 + 2 * 10, bytes_written: 8 * 6 });
        assert_eq!(shape.traffic(PassId::CopyProbe, None), Traffic::default());
        // A sum or product: a 4-byte accumulator.
        let multiply = AoParams { distant_accumulation: DistantAccumulation::Multiply, ..params.clone() };
        let distant = FrameShape { params: &multiply, ..shape }.traffic(PassId::Distant, Some(10));
        assert_eq!(distant.bytes_read, 3 * 64 + 10 * 20);
        assert_eq!(distant.bytes_written, 8 * 4 + 10 * 4);
    }

    #[test]
    fn gtao_taps_count_each_pixels_slices() {
        let camera = four_by_two_camera();
        let scene = crate::scene::builtin_scene("sphere").unwrap();
        // f = 1.732 px per unit at depth 1: r_far 100 gives a disc of 34.6 px at depth 5 (wider
        // than the denoise's full width: the budget's 3 slices) and of 17.3 px at depth 10
        // (3 · (24 / 17.3)² = 5.8: 6 slices).
        let params = AoParams { r_far: 100.0, max_samples: 36, ..AoParams::defaults_for(&scene) };
        let depth = FloatImage::new(4, 2, vec![0.0, 5.0, 10.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let shape = FrameShape {
            camera: &camera,
            params: &params,
            front_depth: &depth,
            vertex_bytes: 0,
            index_bytes: 0,
            spheres: 0,
        };
        let per_slice = 2 * u64::from(GTAO_STEPS);
        assert_eq!(shape.taps(PassId::Gtao), Some(3 * per_slice + 6 * per_slice));
        let budget = AoParams { gtao_slice_boost: 1, ..params.clone() };
        assert_eq!(FrameShape { params: &budget, ..shape }.taps(PassId::Gtao), Some(2 * 3 * per_slice));
    }
}
