//! The render targets shared between passes, sized to the output resolution plus the guard
//! band (`--guard-band`): every target covers the wider frame, `visible` is the picture within
//! it. The ND-buffer and its pyramid fill the whole frame; every later pass shades `visible`
//! only (the rest of its targets is never written nor read), and readback copies `visible`.
//!
//! | target      | format        | B/px | written by        | read by                    |
//! |-------------|---------------|------|-------------------|----------------------------|
//! | nd_layers level 0 | R32G32B32A32_UINT | 16 | nd_front (.xy), nd_back (.zw) | image_space, gtao, distant, combine |
//! | nd_layers levels 1..4 | R32G32B32A32_UINT | 16/4ᵏ | nd_mips (one of 4 children per level) | image_space, gtao |
//! | albedo      | R8G8B8A8_UNORM| 4    | nd_front          | combine                    |
//! | depth_front | D32_SFLOAT    | 4    | nd_front          | gtao, distant (early depth tests) |
//! | depth_back  | D32_SFLOAT    | 4    | nd_back, then nd_peel (its back faces' test) | nd_peel (front faces behind it) |
//! | nd_peel     | R32G32_SFLOAT | 8    | nd_peel (linear depths of the next solid's front .x and back .y) | gtao (`--gtao-peel on`) |
//! | depth_peel  | D32_SFLOAT    | 4    | nd_peel (front faces) | nd_peel (back faces behind it) |
//! | depth_reduced | D32_SFLOAT  | 1 (¼ size) | distant (reduced resolution: each block's receiver, reverse depth) | distant (early depth test) |
//! | depth_reduced_beyond | D32_SFLOAT | 1 (¼ size) | distant (the same, background near) | distant (reversed depth test) |
//! | ao_local    | R16_SFLOAT    | 2    | denoise (or image_space, denoise off) | combine, readback |
//! | ao_local_raw | R16_SFLOAT   | 2    | image_space (denoise on) | denoise, readback   |
//! | ao_denoise_tmp | R16_SFLOAT | 2    | denoise (first direction) | denoise            |
//! | ao_distant  | R32_SFLOAT    | 4    | distant (additive blend), distant_resolve or distant_denoise (bitmask) | combine, readback |
//! | ao_distant_mask | R32G32B32A32_UINT | 16 | distant (logic OR, bitmask) | distant_resolve |
//! | ao_distant_raw | R32_SFLOAT | 4    | distant_resolve (bitmask, denoise on) | distant_denoise |
//! | ao_combined | R16_SFLOAT    | 2    | combine           | readback                   |
//! | final_color | R8G8B8A8_UNORM| 4    | combine           | readback (sRGB-encoded)    |
//!
//! Both ND layers live in one texel (front .xy, back .zw, see `glsl/include/nd_encoding.glsl`),
//! so a sample of both layers is one 16-byte fetch instead of two.
//! Each ND layer has its own depth test (the back layer's sees back faces only and keeps the
//! nearest one). The front layer's depth buffer is kept: the gtao pass tests against it so that
//! only pixels with a surface are shaded, and the distant pass's billboards do, so the
//! rasteriser drops background pixels and receivers behind a sphere of influence before any
//! fragment shading.

use ash::vk;
use std::sync::Arc;

use crate::error::Result;
use crate::gpu::{Device, Image};
use crate::shader_interface::ND_MIP_LEVELS;

pub const ND_FORMAT: vk::Format = vk::Format::R32G32B32A32_UINT;
pub const ND_PEEL_FORMAT: vk::Format = vk::Format::R32G32_SFLOAT;
pub const ALBEDO_FORMAT: vk::Format = vk::Format::R8G8B8A8_UNORM;
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;
/// Accessibility in [0, 1]: half floats resolve 2^-11 near 1, far below the method's error.
pub const AO_LOCAL_FORMAT: vk::Format = vk::Format::R16_SFLOAT;
/// Occlusion summed by the blend unit over many spheres: 32-bit floats, so thousands of tiny
/// contributions (each ≥ ε) do not vanish below half-float resolution.
pub const AO_DISTANT_FORMAT: vk::Format = vk::Format::R32_SFLOAT;
/// The union of occluders' visibility bitmask: 128 directions, one bit each.
pub const AO_DISTANT_MASK_FORMAT: vk::Format = vk::Format::R32G32B32A32_UINT;
pub const AO_COMBINED_FORMAT: vk::Format = vk::Format::R16_SFLOAT;
/// Shaded colour, already sRGB-encoded by the shader (a plain UNORM target keeps the bytes as
/// they will be written to final.png).
pub const FINAL_FORMAT: vk::Format = vk::Format::R8G8B8A8_UNORM;

pub struct FrameTargets {
    /// The whole frame: the picture and the guard band around it.
    pub extent: vk::Extent2D,
    /// The picture: what the passes after the ND-buffer shade and the outputs hold.
    pub visible: vk::Rect2D,
    /// Front layer in .xy, back layer in .zw. Its mip levels 1..=ND_MIP_LEVELS are the
    /// ND-buffer pyramid (each half the size of the one below), in one image so that a shader
    /// fetches any level with one per-pixel lod (separate images took a branch per level, and
    /// a SIMD rasteriser runs every branch: five fetches per tap).
    pub nd_layers: Image,
    pub albedo: Image,
    pub depth_front: Image,
    pub depth_back: Image,
    /// `--gtao-peel on`: the peeled pair of layers (depth peeling), the linear depths of the
    /// nearest front face behind the back layer (.x) and of the nearest back face behind that
    /// (.y); 0: none. Depths are all a GTAO tap takes from them.
    pub nd_peel: Image,
    /// The peeled front layer's depth test (sampled by the peeled back layer).
    pub depth_peel: Image,
    /// The distant pass at reduced resolution: the depth of the receiver each block evaluates,
    /// for its billboards' depth test. Half the frame's size on each side (enough for a factor
    /// of 2 or 4: the pass rasterises into the top-left of its targets).
    pub depth_reduced: Image,
    /// The same depths with background at the near plane rather than infinitely far, for the
    /// billboards whose test keeps receivers beyond their depth (surfels seen from behind).
    pub depth_reduced_beyond: Image,
    /// The local term as combined: denoised, or the raw term when denoising is off.
    pub ao_local: Image,
    /// The image-space pass's own output when the denoise pass runs after it.
    pub ao_local_raw: Image,
    /// Between the two directions of the denoise pass.
    pub ao_denoise_tmp: Image,
    /// Occlusion (not accessibility): the distant pass accumulates it additively (or, for the
    /// union of occluders, its resolve writes it).
    pub ao_distant: Image,
    /// The union of occluders' per-pixel visibility bitmask (`--distant-accumulation bitmask`).
    pub ao_distant_mask: Image,
    /// The bitmask's occlusion before the distant term's denoise.
    pub ao_distant_raw: Image,
    pub ao_combined: Image,
    pub final_color: Image,
}

impl FrameTargets {
    /// Targets for a `picture`-sized image with `border` pixels of guard band on every side.
    pub fn new(device: &Arc<Device>, picture: vk::Extent2D, border: u32) -> Result<Self> {
        let extent = vk::Extent2D { width: picture.width + 2 * border, height: picture.height + 2 * border };
        let visible =
            vk::Rect2D { offset: vk::Offset2D { x: border as i32, y: border as i32 }, extent: picture };
        let sampled = vk::ImageUsageFlags::COLOR_ATTACHMENT
            | vk::ImageUsageFlags::SAMPLED
            | vk::ImageUsageFlags::TRANSFER_SRC;
        let depth = |name, size| {
            Image::new_2d(device, name, DEPTH_FORMAT, size, vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT)
        };
        // Depths the peeled layers compare their fragments against.
        let sampled_depth = |name, size| {
            let usage = vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT | vk::ImageUsageFlags::SAMPLED;
            Image::new_2d(device, name, DEPTH_FORMAT, size, usage)
        };
        // Half the frame on each side: enough for a distant pass at ½ or ¼ resolution.
        let reduced = vk::Extent2D { width: extent.width.div_ceil(2), height: extent.height.div_ceil(2) };
        Ok(FrameTargets {
            extent,
            visible,
            nd_layers: Image::new_2d_levels(
                device,
                "nd_layers",
                ND_FORMAT,
                extent,
                sampled,
                1 + ND_MIP_LEVELS,
            )?,
            albedo: Image::new_2d(device, "albedo", ALBEDO_FORMAT, extent, sampled)?,
            depth_front: depth("depth_front", extent)?,
            depth_back: sampled_depth("depth_back", extent)?,
            nd_peel: Image::new_2d(device, "nd_peel", ND_PEEL_FORMAT, extent, sampled)?,
            depth_peel: sampled_depth("depth_peel", extent)?,
            depth_reduced: depth("depth_reduced", reduced)?,
            depth_reduced_beyond: depth("depth_reduced_beyond", reduced)?,
            ao_local: Image::new_2d(device, "ao_local", AO_LOCAL_FORMAT, extent, sampled)?,
            ao_local_raw: Image::new_2d(device, "ao_local_raw", AO_LOCAL_FORMAT, extent, sampled)?,
            ao_denoise_tmp: Image::new_2d(device, "ao_denoise_tmp", AO_LOCAL_FORMAT, extent, sampled)?,
            ao_distant: Image::new_2d(device, "ao_distant", AO_DISTANT_FORMAT, extent, sampled)?,
            ao_distant_mask: Image::new_2d(
                device,
                "ao_distant_mask",
                AO_DISTANT_MASK_FORMAT,
                extent,
                sampled,
            )?,
            ao_distant_raw: Image::new_2d(device, "ao_distant_raw", AO_DISTANT_FORMAT, extent, sampled)?,
            ao_combined: Image::new_2d(device, "ao_combined", AO_COMBINED_FORMAT, extent, sampled)?,
            final_color: Image::new_2d(device, "final_color", FINAL_FORMAT, extent, sampled)?,
        })
    }

    /// The whole frame as a rectangle (what the ND-buffer and its pyramid cover).
    pub fn whole(&self) -> vk::Rect2D {
        vk::Rect2D { offset: vk::Offset2D::default(), extent: self.extent }
    }

    /// Pixels of guard band on each side of the picture.
    pub fn border(&self) -> u32 {
        self.visible.offset.x as u32
    }

    pub fn all(&self) -> Vec<&Image> {
        vec![
            &self.nd_layers,
            &self.albedo,
            &self.depth_front,
            &self.depth_back,
            &self.nd_peel,
            &self.depth_peel,
            &self.depth_reduced,
            &self.depth_reduced_beyond,
            &self.ao_local,
            &self.ao_local_raw,
            &self.ao_denoise_tmp,
            &self.ao_distant,
            &self.ao_distant_mask,
            &self.ao_distant_raw,
            &self.ao_combined,
            &self.final_color,
        ]
    }

    /// Device memory of all targets, as the driver sized them (includes its padding).
    pub fn memory_bytes(&self) -> u64 {
        self.all().iter().map(|i| i.memory_bytes).sum()
    }
}
