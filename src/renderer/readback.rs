//! The last frame's targets on the host: whichever are requested, copied in one command buffer
//! with one wait ([`Renderer::read_back`]), then decoded (ND texels to depth and normals, half
//! floats to f32, the distant accumulator to accessibility).

use ash::vk;
use glam::Vec3;

use super::Renderer;
use crate::error::Result;
use crate::float_image::FloatImage;
use crate::gpu::barrier::Use;
use crate::gpu::Image;
use crate::params::LocalMethod;
use crate::passes::nd_buffer::decode_texel;
use crate::passes::NdLayer;

/// Which of the last frame's targets to read back.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TargetSet {
    /// Both ND layers (they share a texel).
    pub nd_layers: bool,
    pub ao_local: bool,
    /// The local term before denoising (the same as `ao_local` with denoising off).
    pub ao_local_raw: bool,
    /// The distant accumulator (`FrameImages::distant_accumulator`, and `ao_distant` from it).
    pub ao_distant: bool,
    /// The union of occluders' visibility bitmask (meaningful with `bitmask` accumulation).
    pub distant_mask: bool,
    pub ao_combined: bool,
    pub albedo: bool,
    pub final_color: bool,
}

impl TargetSet {
    /// Every target an output file is made from (`vkao render`); the union's mask, which no
    /// file holds, is read only when asked for by name.
    pub const OUTPUTS: TargetSet = TargetSet {
        nd_layers: true,
        ao_local: true,
        ao_local_raw: true,
        ao_distant: true,
        distant_mask: false,
        ao_combined: true,
        albedo: true,
        final_color: true,
    };
    pub const NONE: TargetSet = TargetSet {
        nd_layers: false,
        ao_local: false,
        ao_local_raw: false,
        ao_distant: false,
        distant_mask: false,
        ao_combined: false,
        albedo: false,
        final_color: false,
    };
}

/// The targets of the last frame that were asked for; `None` for the others.
#[derive(Debug, Clone, Default)]
pub struct FrameImages {
    pub nd_front: Option<NdLayerImage>,
    pub nd_back: Option<NdLayerImage>,
    /// Local (image-space) accessibility, denoised when the denoise pass ran.
    pub ao_local: Option<FloatImage>,
    /// The local term before denoising.
    pub ao_local_raw: Option<FloatImage>,
    /// Distant-occluder accessibility (from the accumulator, as `distant_accumulation` says).
    pub ao_distant: Option<FloatImage>,
    /// The distant pass's raw accumulator (summed occlusion or optical depth), unclamped.
    pub distant_accumulator: Option<FloatImage>,
    /// The visibility bitmask per pixel, rows top to bottom (`direction_mask` layout).
    pub distant_mask: Option<Vec<crate::direction_mask::Mask>>,
    /// Combined accessibility (what `--combine` made of both terms).
    pub ao_combined: Option<FloatImage>,
    /// Albedo, RGBA8 rows.
    pub albedo: Option<Vec<u8>>,
    /// The shaded frame, sRGB-encoded RGBA8 rows.
    pub final_color: Option<Vec<u8>>,
}

/// One ND layer read back to the host.
#[derive(Debug, Clone)]
pub struct NdLayerImage {
    pub width: u32,
    pub height: u32,
    /// Linear view depth; 0 where no surface was hit.
    pub depth: FloatImage,
    /// View-space unit normals (zero where no surface was hit).
    pub normals: Vec<Vec3>,
}

impl NdLayerImage {
    /// Fraction of pixels where this layer hit a surface.
    pub fn coverage(&self) -> f64 {
        let covered = self.depth.pixels.iter().filter(|d| **d > 0.0).count();
        covered as f64 / self.depth.pixels.len() as f64
    }

    pub fn covered(&self, col: u32, row: u32) -> bool {
        self.depth.at(col, row) > 0.0
    }
    pub fn normal(&self, col: u32, row: u32) -> Vec3 {
        self.normals[(row * self.width + col) as usize]
    }
}

fn half_image(size: vk::Extent2D, bytes: &[u8]) -> FloatImage {
    let halves: &[half::f16] = bytemuck::cast_slice(bytes);
    FloatImage::new(size.width, size.height, halves.iter().map(|h| h.to_f32()).collect())
}

fn float_image(size: vk::Extent2D, bytes: &[u8]) -> FloatImage {
    FloatImage::new(size.width, size.height, bytemuck::cast_slice(bytes).to_vec())
}

/// Both ND layers from their shared texels: [front, back].
fn nd_layers(size: vk::Extent2D, bytes: &[u8]) -> [NdLayerImage; 2] {
    let words: &[u32] = bytemuck::cast_slice(bytes);
    let (width, height) = (size.width, size.height);
    let decode = |half: usize| {
        let (depths, normals): (Vec<f32>, Vec<Vec3>) = words
            .chunks_exact(4)
            .map(|t| (t[half], t[half + 1]))
            .map(|(d, n)| if d == 0 { (0.0, Vec3::ZERO) } else { decode_texel(d, n) })
            .unzip();
        NdLayerImage { width, height, depth: FloatImage::new(width, height, depths), normals }
    };
    [decode(0), decode(2)]
}

impl Renderer {
    /// Whether frames draw the peeled layers (gtao with `--gtao-peel on`, the local term on).
    pub(super) fn peels(&self) -> bool {
        self.params.local && self.params.local_method == LocalMethod::Gtao && self.params.gtao_peel
    }

    /// Whether frames run the denoise pass (the local term on, and denoising asked for).
    pub(super) fn denoise_runs(&self) -> bool {
        self.params.local && self.params.denoise
    }

    /// Where the last frame's raw local term is: its own target when the denoise pass ran.
    pub(super) fn raw_local_target(&self) -> &Image {
        if self.denoise_runs() {
            &self.sized.targets.ao_local_raw
        } else {
            &self.sized.targets.ao_local
        }
    }

    /// Copies the requested targets of the last frame back, in one submission, and decodes them.
    /// The distant mask comes back only from frames that wrote it (`bitmask` accumulation).
    pub fn read_back(&self, wanted: TargetSet) -> Result<FrameImages> {
        let wanted =
            TargetSet { distant_mask: wanted.distant_mask && self.params.writes_distant_mask(), ..wanted };
        let targets = &self.sized.targets;
        let requested = [
            (wanted.nd_layers, &targets.nd_layers),
            (wanted.ao_local, &targets.ao_local),
            (wanted.ao_local_raw, self.raw_local_target()),
            (wanted.ao_distant, &targets.ao_distant),
            (wanted.distant_mask, &targets.ao_distant_mask),
            (wanted.ao_combined, &targets.ao_combined),
            (wanted.albedo, &targets.albedo),
            (wanted.final_color, &targets.final_color),
        ];
        // Each image is copied once, even when two requests name it (the raw local term is
        // ao_local itself when the denoise pass is off).
        let mut images: Vec<&Image> = Vec::new();
        for (_, image) in requested.iter().filter(|(want, _)| *want) {
            if !images.iter().any(|i| i.raw == image.raw) {
                images.push(image);
            }
        }
        // Every pass leaves the images it wrote ready for fragment sampling (passes/mod.rs).
        // Only the picture is read: the guard band around it is the passes' business.
        let requests: Vec<(&Image, Use, vk::Rect2D)> =
            images.iter().map(|i| (*i, Use::FRAGMENT_SAMPLED, targets.visible)).collect();
        let size = targets.visible.extent;
        let bytes = self.readback.borrow_mut().read(&requests)?;
        let of = |image: &Image| -> &[u8] {
            let index = images.iter().position(|i| i.raw == image.raw).expect("requested image was read");
            &bytes[index]
        };
        let mut frame = FrameImages::default();
        if wanted.nd_layers {
            let [front, back] = nd_layers(size, of(&targets.nd_layers));
            (frame.nd_front, frame.nd_back) = (Some(front), Some(back));
        }
        if wanted.ao_local {
            frame.ao_local = Some(half_image(size, of(&targets.ao_local)));
        }
        if wanted.ao_local_raw {
            let raw = self.raw_local_target();
            frame.ao_local_raw = Some(half_image(size, of(raw)));
        }
        if wanted.ao_distant {
            let accumulator = float_image(size, of(&targets.ao_distant));
            let accumulation = self.params.distant_accumulation;
            let pixels = accumulator.pixels.iter().map(|o| accumulation.accessibility(*o)).collect();
            frame.ao_distant = Some(FloatImage::new(accumulator.width, accumulator.height, pixels));
            frame.distant_accumulator = Some(accumulator);
        }
        if wanted.distant_mask {
            let words: &[u32] = bytemuck::cast_slice(of(&targets.ao_distant_mask));
            frame.distant_mask = Some(words.chunks_exact(4).map(|t| [t[0], t[1], t[2], t[3]]).collect());
        }
        if wanted.ao_combined {
            frame.ao_combined = Some(half_image(size, of(&targets.ao_combined)));
        }
        if wanted.albedo {
            frame.albedo = Some(of(&targets.albedo).to_vec());
        }
        if wanted.final_color {
            frame.final_color = Some(of(&targets.final_color).to_vec());
        }
        Ok(frame)
    }

    /// One ND layer of the last frame.
    pub fn read_nd_layer(&self, layer: NdLayer) -> Result<NdLayerImage> {
        let [front, back] = self.read_nd_layers()?;
        Ok(match layer {
            NdLayer::Front => front,
            NdLayer::Back => back,
        })
    }

    /// Both ND layers of the last frame, [front, back].
    pub fn read_nd_layers(&self) -> Result<[NdLayerImage; 2]> {
        let frame = self.read_back(TargetSet { nd_layers: true, ..TargetSet::NONE })?;
        Ok([frame.nd_front.expect("requested"), frame.nd_back.expect("requested")])
    }

    /// The linear depths of the peeled pair of layers of the last frame, [front, back], 0
    /// where none (`--gtao-peel on` frames; otherwise what the last such frame left, or 0).
    pub fn read_nd_peel(&self) -> Result<[FloatImage; 2]> {
        let targets = &self.sized.targets;
        let request = [(&targets.nd_peel, Use::FRAGMENT_SAMPLED, targets.visible)];
        let bytes = self.readback.borrow_mut().read(&request)?;
        let depths: &[f32] = bytemuck::cast_slice(&bytes[0]);
        let (width, height) = (targets.visible.extent.width, targets.visible.extent.height);
        let layer =
            |k: usize| FloatImage::new(width, height, depths.iter().skip(k).step_by(2).copied().collect());
        Ok([layer(0), layer(1)])
    }

    /// Local (image-space) accessibility of the last frame.
    pub fn read_ao_local(&self) -> Result<FloatImage> {
        Ok(self.read_back(TargetSet { ao_local: true, ..TargetSet::NONE })?.ao_local.expect("requested"))
    }

    /// Distant-occluder accessibility of the last frame.
    pub fn read_ao_distant(&self) -> Result<FloatImage> {
        Ok(self.read_back(TargetSet { ao_distant: true, ..TargetSet::NONE })?.ao_distant.expect("requested"))
    }

    /// The distant pass's raw accumulator of the last frame, unclamped (scatter vs gather tests).
    pub fn read_distant_occlusion(&self) -> Result<FloatImage> {
        let frame = self.read_back(TargetSet { ao_distant: true, ..TargetSet::NONE })?;
        Ok(frame.distant_accumulator.expect("requested"))
    }

    /// The union of occluders' visibility bitmask of the last frame (an error unless it ran
    /// with `bitmask` accumulation).
    pub fn read_distant_mask(&self) -> Result<Vec<crate::direction_mask::Mask>> {
        let frame = self.read_back(TargetSet { distant_mask: true, ..TargetSet::NONE })?;
        frame.distant_mask.ok_or_else(|| {
            crate::error::Error::invalid(
                "distant mask",
                "the last frame did not use --distant-accumulation bitmask",
            )
        })
    }

    /// Combined accessibility of the last frame.
    pub fn read_ao_combined(&self) -> Result<FloatImage> {
        Ok(self
            .read_back(TargetSet { ao_combined: true, ..TargetSet::NONE })?
            .ao_combined
            .expect("requested"))
    }

    /// The shaded frame, sRGB-encoded RGBA8 rows.
    pub fn read_final(&self) -> Result<Vec<u8>> {
        Ok(self
            .read_back(TargetSet { final_color: true, ..TargetSet::NONE })?
            .final_color
            .expect("requested"))
    }

    /// Albedo of the last frame as RGBA8 rows.
    pub fn read_albedo(&self) -> Result<Vec<u8>> {
        Ok(self.read_back(TargetSet { albedo: true, ..TargetSet::NONE })?.albedo.expect("requested"))
    }
}
