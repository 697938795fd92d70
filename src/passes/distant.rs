//! Distant-occluder AO pass (paper §5): the occlusion of a set of spheres at every receiver of
//! the front ND layer, accumulated in `ao_distant` (as occlusion; readback converts it to
//! accessibility).
//!
//! - **Scatter** (the paper's method): one instanced draw of a unit quad per sphere; the vertex
//!   shader bounds the sphere of influence `S(C, d_far)`, `d_far = r/√ε`, on screen, the fragment
//!   shader evaluates the sphere at the receiver and the blend unit adds the spheres up.
//! - **Gather** (baseline): one full-screen pass looping over all spheres per pixel, with the
//!   same function (`glsl/include/distant_occlusion.glsl`), to measure scatter against.
//!
//! With `--distant-accumulation bitmask` (the union of occluders, paper §8.2) both write a
//! per-pixel visibility bitmask (`ao_distant_mask`) instead: scatter through the blend unit's
//! logic OR, gather in registers, with the same functions (`glsl/include/distant_mask.glsl`),
//! so both set the same bits. [`DistantPass::record_resolve`] then turns the mask into
//! occlusion (pass `distant_resolve`).

use ash::vk;
use bytemuck::{Pod, Zeroable};
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

use super::denoise::DENOISE_PLANE_TOLERANCE;
use super::fullscreen::{
    fullscreen_pipeline, fullscreen_pipeline_specialized, record_fullscreen, FullscreenTarget, COVERAGE_TEST,
    NO_OCCLUSION,
};
use crate::error::Result;
use crate::gpu::barrier::{image_barrier, transition, Use};
use crate::gpu::descriptors::{
    write_sampled_image, write_storage_buffer, DescriptorBindings, DescriptorSetLayout, Sampler,
};
use crate::gpu::pipeline::{
    reduced_region, set_scaled_viewport, Blend, DepthState, GraphicsPipeline, GraphicsPipelineDesc,
};
use crate::gpu::{shaders, Buffer, Device, Image};
use crate::params::{DistantAccumulation, DistantMode};
use crate::passes::targets::{FrameTargets, AO_DISTANT_FORMAT, AO_DISTANT_MASK_FORMAT, DEPTH_FORMAT};
use crate::scene::surfels::SurfelPatch;
use crate::scene::Sphere;
use crate::shader_interface::{
    BILLBOARD_BOUNDS_BEYOND, BILLBOARD_BOUNDS_FAR_SIDE, BILLBOARD_BOUNDS_NEARER, BINDING_DISTANT_FACING,
    BINDING_DISTANT_ND_LAYERS, BINDING_DISTANT_PATCHES, BINDING_DISTANT_RESOLVE_MASK,
    BINDING_DISTANT_SPHERES, BINDING_DISTANT_UPSAMPLE_ND_LAYERS, BINDING_DISTANT_UPSAMPLE_SOURCE,
};

/// Mirrors `glsl/include/distant_constants.glsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct DistantConstants {
    pub inv_sqrt_epsilon: f32,
    pub sphere_count: u32,
    pub near_distance: f32,
    pub accumulate: u32,
    pub near_band: f32,
    pub falloff: u32,
    /// 1, or 2 / 4 at reduced resolution (`glsl/include/distant_receiver.glsl`).
    pub downsample: u32,
    /// A surfel's reach under the union of occluders, as a fraction of its d_far
    /// ([`crate::scene::occluders::SURFEL_MASK_REACH`]).
    pub surfel_mask_reach: f32,
    /// `BILLBOARD_BOUNDS_*`: what this draw's billboards bound in depth.
    pub billboard_bounds: u32,
    /// `--sphere-skin`: a sphere's weight rises over this fraction of its radius off its surface.
    pub sphere_skin: f32,
}

/// Mirrors the push constants of `glsl/distant_upsample.frag`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct UpsampleConstants {
    downsample: i32,
    plane_tolerance: f32,
}

pub struct DistantInputs<'a> {
    pub targets: &'a FrameTargets,
    pub frame_set: vk::DescriptorSet,
    pub epsilon: f32,
    pub mode: DistantMode,
    pub near_distance: f32,
    /// Width of the near split's hand-over (0: hard split).
    pub near_band: f32,
    /// Scale each sphere's occlusion to zero at d_far (paper §8).
    pub falloff: bool,
    /// `--sphere-skin` (see `AoParams::sphere_skin`).
    pub sphere_skin: f32,
    pub accumulation: DistantAccumulation,
    /// `--combine union`: the image-space pass already wrote its samples into the mask, so
    /// the distant spheres are ORed into it instead of into a cleared one.
    pub extend_mask: bool,
    /// `--distant-resolution`: 1, or one receiver per 2×2 / 4×4 block. Reduced, the pass
    /// rasterises into the top-left of its target (the sum goes to `ao_distant_raw`), and
    /// [`DistantPass::record_upsample`] brings it back.
    pub downsample: u32,
}

pub struct DistantPass {
    device: Arc<Device>,
    scatter: GraphicsPipeline,
    gather: GraphicsPipeline,
    /// The union of occluders: scatter with a logic OR (`None` where the device has no logic
    /// ops), gather, and the resolve of the mask to occlusion.
    scatter_mask: Option<GraphicsPipeline>,
    gather_mask: GraphicsPipeline,
    /// Gather ORing into a mask that already holds the image-space samples (`--combine union`).
    gather_mask_or: Option<GraphicsPipeline>,
    resolve: GraphicsPipeline,
    resolve_bindings: DescriptorBindings,
    /// Reduced resolution: each block's receiver depth into `depth_reduced` (what the
    /// billboards test against there), and the upsample with one set per source
    /// (`ao_distant`, `_raw`).
    reduced_depth: GraphicsPipeline,
    upsample: GraphicsPipeline,
    upsample_from_distant: DescriptorBindings,
    upsample_from_raw: DescriptorBindings,
    bindings: DescriptorBindings,
    _sampler: Sampler,
    /// World-space spheres; host-visible so deforming models can move them every frame
    /// without a reallocation (it grows only when the count exceeds its capacity).
    spheres: Buffer,
    /// Per sphere a vec4: a surfel's unit normal, zero for a sphere (same capacity).
    facing: Buffer,
    /// Per sphere a `SurfelPatch` (32 bytes), zero for a sphere (same capacity).
    patches: Buffer,
    sphere_count: u32,
    /// Host copies of what `spheres`, `facing` and `patches` hold, as `set_spheres` took
    /// them (for debug output, tests, and a renderer that remakes its passes at a new size).
    host_spheres: Vec<Sphere>,
    host_facing: Vec<glam::Vec4>,
    host_patches: Vec<SurfelPatch>,
}

const SPHERE_BYTES: u64 = std::mem::size_of::<Sphere>() as u64;
const PATCH_BYTES: u64 = std::mem::size_of::<SurfelPatch>() as u64;

fn sphere_buffer(device: &Arc<Device>, capacity: u64) -> Result<Buffer> {
    storage_buffer(device, "distant spheres", capacity * SPHERE_BYTES)
}

fn patch_buffer(device: &Arc<Device>, capacity: u64) -> Result<Buffer> {
    storage_buffer(device, "distant surfel patches", capacity * PATCH_BYTES)
}

/// `values` padded with zeros (a sphere's entry) to one per sphere: empty means all spheres.
fn per_sphere<T: Copy + Default>(values: &[T], count: usize) -> Vec<T> {
    (0..count).map(|i| values.get(i).copied().unwrap_or_default()).collect()
}

fn storage_buffer(device: &Arc<Device>, name: &str, bytes: u64) -> Result<Buffer> {
    Buffer::new(
        device,
        name,
        bytes.max(PATCH_BYTES),
        vk::BufferUsageFlags::STORAGE_BUFFER,
        MemoryLocation::CpuToGpu,
    )
}

impl DistantPass {
    pub fn new(
        device: &Arc<Device>,
        frame_layout: &DescriptorSetLayout,
        targets: &FrameTargets,
    ) -> Result<Self> {
        let bindings = DescriptorBindings::new(
            device,
            "distant",
            &[
                (
                    BINDING_DISTANT_ND_LAYERS,
                    vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
                    vk::ShaderStageFlags::FRAGMENT,
                ),
                (
                    BINDING_DISTANT_SPHERES,
                    vk::DescriptorType::STORAGE_BUFFER,
                    vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT,
                ),
                (
                    BINDING_DISTANT_FACING,
                    vk::DescriptorType::STORAGE_BUFFER,
                    vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT,
                ),
                (
                    BINDING_DISTANT_PATCHES,
                    vk::DescriptorType::STORAGE_BUFFER,
                    vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT,
                ),
            ],
        )?;
        let set = bindings.set;
        let sampler = Sampler::nearest_clamp(device, "distant nearest sampler")?;
        // SAFETY: the set was just allocated; no command buffer has bound it yet.
        unsafe {
            write_sampled_image(device, set, BINDING_DISTANT_ND_LAYERS, targets.nd_layers.view, &sampler)
        };
        let spheres = sphere_buffer(device, 1)?;
        let facing = sphere_buffer(device, 1)?;
        let patches = patch_buffer(device, 1)?;
        // SAFETY: as above.
        unsafe {
            write_storage_buffer(device, set, BINDING_DISTANT_SPHERES, &spheres);
            write_storage_buffer(device, set, BINDING_DISTANT_FACING, &facing);
            write_storage_buffer(device, set, BINDING_DISTANT_PATCHES, &patches);
        }

        let resolve_mask = [(BINDING_DISTANT_RESOLVE_MASK, targets.ao_distant_mask.view)];
        let resolve_bindings =
            DescriptorBindings::sampled_images(device, "distant resolve", &resolve_mask, &sampler)?;
        let resolve = fullscreen_pipeline(
            device,
            "distant resolve",
            &shaders::DISTANT_RESOLVE_FRAG,
            &[frame_layout.raw, resolve_bindings.layout.raw],
            0,
            &[AO_DISTANT_FORMAT],
        )?;

        let set_layouts = [frame_layout.raw, bindings.layout.raw];
        let desc = |name, vertex, fragment, topology, formats, blend, depth| GraphicsPipelineDesc {
            name,
            vertex,
            fragment,
            set_layouts: &set_layouts,
            push_constant_bytes: std::mem::size_of::<DistantConstants>() as u32,
            vertex_bindings: &[],
            vertex_attributes: &[],
            topology,
            cull_mode: vk::CullModeFlags::NONE,
            color_formats: formats,
            blend,
            write_masks: &[],
            depth,
            fragment_constants: &[],
        };
        // Billboards bound in depth the receivers their occluder can reach, so that the early
        // depth test rejects the others (and background) before any fragment shading
        // (glsl/include/distant_billboard.glsl). The test differs per draw (`billboard_tests`),
        // and a surfel's plane can run past the near and far planes: clamped, not clipped.
        let billboard_depth = DepthState {
            format: DEPTH_FORMAT,
            compare: vk::CompareOp::GREATER_OR_EQUAL,
            write: false,
            compare_per_draw: true,
            clamp: device.info.depth_clamp,
        };
        let sum_scatter = |name| {
            GraphicsPipeline::new(
                device,
                &desc(
                    name,
                    &shaders::DISTANT_SCATTER_VERT,
                    &shaders::DISTANT_SCATTER_FRAG,
                    vk::PrimitiveTopology::TRIANGLE_STRIP,
                    &[AO_DISTANT_FORMAT],
                    Blend::Additive,
                    Some(billboard_depth),
                ),
            )
        };
        let mask_scatter = |name| {
            device
                .info
                .logic_op
                .then(|| {
                    GraphicsPipeline::new(
                        device,
                        &desc(
                            name,
                            &shaders::DISTANT_SCATTER_MASK_VERT,
                            &shaders::DISTANT_SCATTER_MASK_FRAG,
                            vk::PrimitiveTopology::TRIANGLE_STRIP,
                            &[AO_DISTANT_MASK_FORMAT],
                            Blend::LogicOr,
                            Some(billboard_depth),
                        ),
                    )
                })
                .transpose()
        };
        let scatter = sum_scatter("distant scatter")?;
        let scatter_mask = mask_scatter("distant scatter (bitmask)")?;
        let reduced_depth = GraphicsPipeline::new(
            device,
            &desc(
                "distant receiver depth (reduced resolution)",
                &shaders::FULLSCREEN_VERT,
                &shaders::DISTANT_REDUCED_DEPTH_FRAG,
                vk::PrimitiveTopology::TRIANGLE_LIST,
                &[],
                Blend::Replace,
                Some(DepthState::test(DEPTH_FORMAT, vk::CompareOp::ALWAYS, true)),
            ),
        )?;
        let upsample_set = |name: &str, source: &Image| {
            let images = [
                (BINDING_DISTANT_UPSAMPLE_ND_LAYERS, targets.nd_layers.view),
                (BINDING_DISTANT_UPSAMPLE_SOURCE, source.view),
            ];
            DescriptorBindings::sampled_images(device, name, &images, &sampler)
        };
        let upsample_from_distant = upsample_set("distant upsample (from ao_distant)", &targets.ao_distant)?;
        let upsample_from_raw =
            upsample_set("distant upsample (from ao_distant_raw)", &targets.ao_distant_raw)?;
        // Only pixels with a surface are upsampled (`COVERAGE_TEST`); the rest keep occlusion 0.
        let upsample = fullscreen_pipeline_specialized(
            device,
            "distant upsample",
            &shaders::DISTANT_UPSAMPLE_FRAG,
            &[frame_layout.raw, upsample_from_raw.layout.raw],
            std::mem::size_of::<UpsampleConstants>() as u32,
            &[AO_DISTANT_FORMAT],
            &[],
            Some(COVERAGE_TEST),
        )?;
        let gather_mask_with = |name, blend| {
            GraphicsPipeline::new(
                device,
                &desc(
                    name,
                    &shaders::FULLSCREEN_VERT,
                    &shaders::DISTANT_GATHER_MASK_FRAG,
                    vk::PrimitiveTopology::TRIANGLE_LIST,
                    &[AO_DISTANT_MASK_FORMAT],
                    blend,
                    None,
                ),
            )
        };
        let gather_mask = gather_mask_with("distant gather (bitmask)", Blend::Replace)?;
        let gather_mask_or = device
            .info
            .logic_op
            .then(|| gather_mask_with("distant gather (bitmask, OR)", Blend::LogicOr))
            .transpose()?;
        let gather = GraphicsPipeline::new(
            device,
            &desc(
                "distant gather",
                &shaders::FULLSCREEN_VERT,
                &shaders::DISTANT_GATHER_FRAG,
                vk::PrimitiveTopology::TRIANGLE_LIST,
                &[AO_DISTANT_FORMAT],
                Blend::Replace,
                None,
            ),
        )?;
        Ok(DistantPass {
            device: device.clone(),
            scatter,
            gather,
            scatter_mask,
            gather_mask,
            gather_mask_or,
            resolve,
            resolve_bindings,
            reduced_depth,
            upsample,
            upsample_from_distant,
            upsample_from_raw,
            bindings,
            _sampler: sampler,
            spheres,
            facing,
            patches,
            sphere_count: 0,
            host_spheres: Vec::new(),
            host_facing: Vec::new(),
            host_patches: Vec::new(),
        })
    }

    pub fn sphere_count(&self) -> u32 {
        self.sphere_count
    }

    pub fn spheres(&self) -> &[Sphere] {
        &self.host_spheres
    }

    /// The occluders as [`Self::set_spheres`] last took them: spheres, surfel normals, patches.
    pub fn occluders(&self) -> (&[Sphere], &[glam::Vec4], &[SurfelPatch]) {
        (&self.host_spheres, &self.host_facing, &self.host_patches)
    }

    /// Replaces the spheres (world space) and which of them are surfels: `facing[i]` is surfel
    /// i's unit normal and `patches[i]` its patch rectangle, zero for a sphere; empty means all
    /// are spheres.
    ///
    /// # Safety
    /// No submitted frame that uses this pass may still be executing (the sphere buffers and
    /// their descriptors are rewritten in place): call it between frames, after the fence.
    pub unsafe fn set_spheres(
        &mut self,
        spheres: &[Sphere],
        facing: &[glam::Vec4],
        patches: &[SurfelPatch],
    ) -> Result<()> {
        if !facing.is_empty() && facing.len() != spheres.len() {
            return Err(crate::error::Error::invalid(
                "occluders",
                format!("{} spheres but {} surfel normals", spheres.len(), facing.len()),
            ));
        }
        if patches.len() != facing.len() {
            return Err(crate::error::Error::invalid(
                "occluders",
                format!("{} surfel normals but {} surfel patches", facing.len(), patches.len()),
            ));
        }
        let count = spheres.len() as u64;
        if count * SPHERE_BYTES > self.spheres.size || count * PATCH_BYTES > self.patches.size {
            self.spheres = sphere_buffer(&self.device, count)?;
            self.facing = sphere_buffer(&self.device, count)?;
            self.patches = patch_buffer(&self.device, count)?;
            // SAFETY: the caller guarantees no frame using the set is in flight.
            unsafe {
                let set = self.bindings.set;
                write_storage_buffer(&self.device, set, BINDING_DISTANT_SPHERES, &self.spheres);
                write_storage_buffer(&self.device, set, BINDING_DISTANT_FACING, &self.facing);
                write_storage_buffer(&self.device, set, BINDING_DISTANT_PATCHES, &self.patches);
            };
        }
        // SAFETY: as above: the GPU is not reading the sphere buffers.
        unsafe {
            self.spheres.write(0, bytemuck::cast_slice(spheres));
            self.facing.write(0, bytemuck::cast_slice(&per_sphere(facing, spheres.len())));
            self.patches.write(0, bytemuck::cast_slice(&per_sphere(patches, spheres.len())));
        }
        self.sphere_count = spheres.len() as u32;
        self.host_spheres.clear();
        self.host_spheres.extend_from_slice(spheres);
        self.host_facing.clear();
        self.host_facing.extend_from_slice(facing);
        self.host_patches.clear();
        self.host_patches.extend_from_slice(patches);
        Ok(())
    }

    /// Whether this device can run the union of occluders' scatter (it needs logic ops).
    pub fn supports_bitmask_scatter(&self) -> bool {
        self.scatter_mask.is_some()
    }

    /// Records the pass: the sum into `ao_distant`, or for the union of occluders the mask
    /// into `ao_distant_mask` (then [`Self::record_resolve`]). Off: `ao_distant` is cleared.
    pub fn record(&self, cmd: vk::CommandBuffer, inputs: &DistantInputs<'_>) {
        let constants = DistantConstants {
            inv_sqrt_epsilon: 1.0 / inputs.epsilon.sqrt(),
            sphere_count: self.sphere_count,
            near_distance: inputs.near_distance,
            accumulate: inputs.accumulation.shader_value(),
            near_band: inputs.near_band,
            falloff: inputs.falloff as u32,
            downsample: inputs.downsample.max(1),
            surfel_mask_reach: crate::scene::occluders::SURFEL_MASK_REACH,
            billboard_bounds: BILLBOARD_BOUNDS_FAR_SIDE,
            sphere_skin: inputs.sphere_skin,
        };
        let reduced = constants.downsample > 1;
        let sets = [inputs.frame_set, self.bindings.set];
        let targets = inputs.targets;
        let bitmask = inputs.accumulation == DistantAccumulation::Bitmask;
        let zero_float = vk::ClearColorValue { float32: [0.0; 4] };
        let zero_uint = vk::ClearColorValue { uint32: [0; 4] };
        let zero = if bitmask { zero_uint } else { zero_float };
        let accumulator = match (bitmask, reduced) {
            (true, _) => &targets.ao_distant_mask,
            (false, false) => &targets.ao_distant,
            (false, true) => &targets.ao_distant_raw,
        };
        // Where the mask already holds the image-space samples, it is kept and ORed into.
        let start = if inputs.extend_mask { Start::Keep } else { Start::Clear(zero) };
        let (draw, target, start) = match (inputs.mode, bitmask) {
            // Off: the sum is cleared, so ao_distant reads as open.
            (DistantMode::Off, _) => (Draw::Nothing, &targets.ao_distant, Start::Clear(zero_float)),
            (DistantMode::Scatter, false) => (Draw::Billboards(&self.scatter), accumulator, start),
            (DistantMode::Scatter, true) => {
                (self.scatter_mask.as_ref().map_or(Draw::Nothing, Draw::Billboards), accumulator, start)
            }
            (DistantMode::Gather, false) => (Draw::Fullscreen(&self.gather), accumulator, start),
            (DistantMode::Gather, true) => {
                let pipeline =
                    if inputs.extend_mask { self.gather_mask_or.as_ref() } else { Some(&self.gather_mask) };
                (pipeline.map_or(Draw::Nothing, Draw::Fullscreen), accumulator, start)
            }
        };
        // The billboards' early depth test needs the depth of the receivers they shade: the
        // front layer's at full resolution; at reduced resolution each block's receiver, which
        // the rasteriser cannot know, so a full-screen pass writes it first.
        let tests = match draw {
            Draw::Billboards(_) => self.billboard_tests(targets, reduced),
            Draw::Fullscreen(_) | Draw::Nothing => Vec::new(),
        };
        if reduced && !tests.is_empty() {
            self.record_reduced_depth(cmd, &sets, &constants, targets, &tests);
        }
        self.record_raster(cmd, &sets, &constants, draw, target, start, &tests, targets.visible);
    }

    /// The billboards' draws, each with its depth test (glsl/include/distant_billboard.glsl).
    /// Full resolution: one, against the front layer's depth. Reduced resolution: against each
    /// block's receiver in reverse depth, where a surfel's billboard follows its plane: the
    /// surfels seen from the front with the other occluders (receivers nearer than the bound
    /// pass), then those seen from behind (receivers beyond it pass). Without depth clamping
    /// every occluder stays at its far side, in one draw.
    fn billboard_tests<'t>(&self, targets: &'t FrameTargets, reduced: bool) -> Vec<BillboardTest<'t>> {
        let test = |receiver_depth, compare, bounds| BillboardTest {
            receiver_depth,
            last_use: Use::DEPTH_ATTACHMENT,
            compare,
            bounds,
        };
        if !reduced {
            let front = BillboardTest {
                receiver_depth: &targets.depth_front,
                last_use: Use::DEPTH_TEST_READ,
                compare: vk::CompareOp::GREATER_OR_EQUAL,
                bounds: BILLBOARD_BOUNDS_FAR_SIDE,
            };
            return vec![front];
        }
        if !self.device.info.depth_clamp {
            return vec![test(&targets.depth_reduced, vk::CompareOp::LESS, BILLBOARD_BOUNDS_FAR_SIDE)];
        }
        vec![
            test(&targets.depth_reduced, vk::CompareOp::LESS, BILLBOARD_BOUNDS_NEARER),
            test(&targets.depth_reduced_beyond, vk::CompareOp::GREATER, BILLBOARD_BOUNDS_BEYOND),
        ]
    }

    /// Reduced resolution: the depth of the receiver each block evaluates into each test's
    /// receiver depth (reverse depth; background keeps the clear value, infinitely far for a
    /// test that keeps receivers nearer than the billboard, at the near plane for one that
    /// keeps those beyond it), over the blocks of the picture, so that the billboards' depth
    /// test rejects background and receivers out of reach before any fragment shading, as at
    /// full resolution. Without it every billboard fragment was shaded (on lavapipe a
    /// rejected fragment costs the whole shader).
    fn record_reduced_depth(
        &self,
        cmd: vk::CommandBuffer,
        sets: &[vk::DescriptorSet],
        constants: &DistantConstants,
        targets: &FrameTargets,
        tests: &[BillboardTest<'_>],
    ) {
        let device = &*self.device;
        let barriers: Vec<_> = tests
            .iter()
            .map(|t| image_barrier(t.receiver_depth, Use::DISCARD, Use::DEPTH_ATTACHMENT))
            .collect();
        transition(device, cmd, &barriers);
        for test in tests {
            self.record_receiver_depth(cmd, sets, constants, targets, test);
        }
    }

    /// One receiver depth of [`Self::record_reduced_depth`]. Its background is what that
    /// test never passes: 0 (infinitely far) under LESS, 1 (the near plane) under GREATER.
    fn record_receiver_depth(
        &self,
        cmd: vk::CommandBuffer,
        sets: &[vk::DescriptorSet],
        constants: &DistantConstants,
        targets: &FrameTargets,
        test: &BillboardTest<'_>,
    ) {
        let device = &*self.device;
        let background = if test.compare == vk::CompareOp::GREATER { 1.0 } else { 0.0 };
        let attachment = vk::RenderingAttachmentInfo::default()
            .image_view(test.receiver_depth.view)
            .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .store_op(vk::AttachmentStoreOp::STORE)
            .clear_value(vk::ClearValue {
                depth_stencil: vk::ClearDepthStencilValue { depth: background, stencil: 0 },
            });
        let area = reduced_region(targets.visible, constants.downsample);
        let rendering =
            vk::RenderingInfo::default().render_area(area).layer_count(1).depth_attachment(&attachment);
        // SAFETY: cmd is recording; the pipeline, sets and image outlive the submission.
        unsafe {
            device.raw.cmd_begin_rendering(cmd, &rendering);
            device.raw.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.reduced_depth.raw);
            set_scaled_viewport(device, cmd, targets.extent, constants.downsample, targets.visible);
            device.raw.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::GRAPHICS,
                self.reduced_depth.layout,
                0,
                sets,
                &[],
            );
            device.raw.cmd_push_constants(
                cmd,
                self.reduced_depth.layout,
                vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT,
                0,
                bytemuck::bytes_of(constants),
            );
            device.raw.cmd_draw(cmd, 3, 1, 0, 0);
            device.raw.cmd_end_rendering(cmd);
        }
    }

    /// The union of occluders: `ao_distant_mask` → occlusion (popcount / K) into `output`
    /// over `visible` (its blocks in the top-left 1/`downsample` at reduced resolution).
    pub fn record_resolve(
        &self,
        cmd: vk::CommandBuffer,
        frame_set: vk::DescriptorSet,
        output: &Image,
        downsample: u32,
        visible: vk::Rect2D,
    ) {
        record_fullscreen(
            &self.device,
            cmd,
            &self.resolve,
            &[frame_set, self.resolve_bindings.set],
            &[],
            FullscreenTarget {
                images: &[output],
                clear: None,
                area: reduced_region(visible, downsample),
                coverage: None,
            },
        );
    }

    /// Reduced resolution: the distant term in the top-left 1/`downsample` of `source`
    /// (`ao_distant` or `ao_distant_raw`) → full resolution in `output` (the other one),
    /// edge-aware (`glsl/distant_upsample.frag`).
    pub fn record_upsample(
        &self,
        cmd: vk::CommandBuffer,
        frame_set: vk::DescriptorSet,
        targets: &FrameTargets,
        source_is_raw: bool,
        downsample: u32,
    ) {
        let (set, output) = if source_is_raw {
            (self.upsample_from_raw.set, &targets.ao_distant)
        } else {
            (self.upsample_from_distant.set, &targets.ao_distant_raw)
        };
        let constants =
            UpsampleConstants { downsample: downsample as i32, plane_tolerance: DENOISE_PLANE_TOLERANCE };
        record_fullscreen(
            &self.device,
            cmd,
            &self.upsample,
            &[frame_set, set],
            bytemuck::bytes_of(&constants),
            FullscreenTarget {
                images: &[output],
                clear: Some(NO_OCCLUSION),
                area: targets.visible,
                coverage: Some(&targets.depth_front),
            },
        );
    }

    /// Records into the accumulator over the blocks of `visible`: cleared or kept (`start`),
    /// then the billboards (one draw per test of `tests`, each depth-tested against its
    /// receiver depth), a full-screen gather, or nothing.
    #[allow(clippy::too_many_arguments)]
    fn record_raster(
        &self,
        cmd: vk::CommandBuffer,
        sets: &[vk::DescriptorSet],
        constants: &DistantConstants,
        draw: Draw<'_>,
        target: &Image,
        start: Start,
        tests: &[BillboardTest<'_>],
        visible: vk::Rect2D,
    ) {
        let device = &*self.device;
        let (from, load_op, clear) = match start {
            Start::Clear(color) => (Use::DISCARD, vk::AttachmentLoadOp::CLEAR, color),
            Start::Keep => {
                (Use::FRAGMENT_SAMPLED, vk::AttachmentLoadOp::LOAD, vk::ClearColorValue::default())
            }
        };
        let mut barriers = vec![image_barrier(target, from, Use::COLOR_ATTACHMENT)];
        barriers
            .extend(tests.iter().map(|t| image_barrier(t.receiver_depth, t.last_use, Use::DEPTH_TEST_READ)));
        transition(device, cmd, &barriers);
        let (pipeline, vertices, instances) = match draw {
            Draw::Billboards(pipeline) => (Some(pipeline), 4, self.sphere_count),
            Draw::Fullscreen(pipeline) => (Some(pipeline), 3, 1),
            Draw::Nothing => (None, 0, 0),
        };
        // A full-screen gather (or nothing) is one scope without a depth test.
        let scopes: Vec<Option<&BillboardTest<'_>>> =
            if tests.is_empty() { vec![None] } else { tests.iter().map(Some).collect() };
        for (index, test) in scopes.into_iter().enumerate() {
            // Later draws add to what the earlier ones wrote (the blend or the logic OR reads it).
            let load_op = if index == 0 {
                load_op
            } else {
                transition(
                    device,
                    cmd,
                    &[image_barrier(target, Use::COLOR_ATTACHMENT, Use::COLOR_ATTACHMENT)],
                );
                vk::AttachmentLoadOp::LOAD
            };
            let constants = DistantConstants {
                billboard_bounds: test.map_or(constants.billboard_bounds, |t| t.bounds),
                ..*constants
            };
            let scope = RasterScope { pipeline, vertices, instances, load_op, clear, test };
            self.record_raster_scope(cmd, sets, &constants, target, visible, &scope);
        }
        transition(device, cmd, &[image_barrier(target, Use::COLOR_ATTACHMENT, Use::FRAGMENT_SAMPLED)]);
    }

    /// One rendering scope of [`Self::record_raster`]: its draw into `target`, depth-tested
    /// against its test's receiver depth if it has one.
    fn record_raster_scope(
        &self,
        cmd: vk::CommandBuffer,
        sets: &[vk::DescriptorSet],
        constants: &DistantConstants,
        target: &Image,
        visible: vk::Rect2D,
        scope: &RasterScope<'_>,
    ) {
        let device = &*self.device;
        let downsample = constants.downsample.max(1);
        let area = reduced_region(visible, downsample);
        let depth_attachment = vk::RenderingAttachmentInfo::default()
            .image_view(scope.test.map_or(vk::ImageView::null(), |t| t.receiver_depth.view))
            .image_layout(vk::ImageLayout::DEPTH_READ_ONLY_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::LOAD)
            .store_op(vk::AttachmentStoreOp::NONE);
        let attachments = [vk::RenderingAttachmentInfo::default()
            .image_view(target.view)
            .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
            .load_op(scope.load_op)
            .store_op(vk::AttachmentStoreOp::STORE)
            .clear_value(vk::ClearValue { color: scope.clear })];
        let rendering =
            vk::RenderingInfo::default().render_area(area).layer_count(1).color_attachments(&attachments);
        let rendering =
            if scope.test.is_some() { rendering.depth_attachment(&depth_attachment) } else { rendering };
        // SAFETY: cmd is recording; pipeline, sets, buffer and images outlive the submission.
        unsafe {
            device.raw.cmd_begin_rendering(cmd, &rendering);
            if let Some(pipeline) = scope.pipeline.filter(|_| scope.instances > 0) {
                device.raw.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline.raw);
                set_scaled_viewport(device, cmd, target.extent, downsample, visible);
                if let Some(test) = scope.test {
                    device.raw.cmd_set_depth_compare_op(cmd, test.compare);
                }
                device.raw.cmd_bind_descriptor_sets(
                    cmd,
                    vk::PipelineBindPoint::GRAPHICS,
                    pipeline.layout,
                    0,
                    sets,
                    &[],
                );
                device.raw.cmd_push_constants(
                    cmd,
                    pipeline.layout,
                    vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT,
                    0,
                    bytemuck::bytes_of(constants),
                );
                device.raw.cmd_draw(cmd, scope.vertices, scope.instances, 0, 0);
            }
            device.raw.cmd_end_rendering(cmd);
        }
    }
}

/// One draw of the billboards: the receiver depth it tests against, the compare op, and what
/// the billboards bound in depth (`BILLBOARD_BOUNDS_*`, glsl/include/distant_billboard.glsl).
#[derive(Clone, Copy)]
struct BillboardTest<'a> {
    receiver_depth: &'a Image,
    /// How `receiver_depth` was last used: the ND pass leaves the front layer's depth in
    /// `Use::DEPTH_TEST_READ`; the reduced-resolution depths are written here.
    last_use: Use,
    compare: vk::CompareOp,
    bounds: u32,
}

/// What one rendering scope of the raster draws, and how its accumulator starts.
struct RasterScope<'a> {
    pipeline: Option<&'a GraphicsPipeline>,
    vertices: u32,
    instances: u32,
    load_op: vk::AttachmentLoadOp,
    clear: vk::ClearColorValue,
    test: Option<&'a BillboardTest<'a>>,
}

/// How the accumulator starts.
#[derive(Clone, Copy)]
enum Start {
    Clear(vk::ClearColorValue),
    /// Keep what an earlier pass wrote (the image-space samples of `--combine union`).
    Keep,
}

/// What the pass draws into the accumulator.
#[derive(Clone, Copy)]
enum Draw<'a> {
    /// One instanced quad per sphere (scatter).
    Billboards(&'a GraphicsPipeline),
    /// One full-screen triangle looping over every sphere (gather).
    Fullscreen(&'a GraphicsPipeline),
    Nothing,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accumulations_convert_to_accessibility() {
        assert!((DistantAccumulation::Add.accessibility(0.3) - 0.7).abs() < 1e-7);
        assert_eq!(DistantAccumulation::Add.accessibility(2.5), 0.0);
        // Two independent occluders of 0.3 each: (1 − 0.3)² = 0.49, not 1 − 0.6.
        let depth = -2.0 * (1.0f32 - 0.3).ln();
        assert!((DistantAccumulation::Multiply.accessibility(depth) - 0.49).abs() < 1e-6);
        assert_eq!(DistantAccumulation::Multiply.accessibility(0.0), 1.0);
    }

    #[test]
    fn push_constants_and_sphere_layout_match_the_glsl() {
        assert_eq!(std::mem::offset_of!(DistantConstants, inv_sqrt_epsilon), 0);
        assert_eq!(std::mem::offset_of!(DistantConstants, sphere_count), 4);
        assert_eq!(std::mem::offset_of!(DistantConstants, near_distance), 8);
        assert_eq!(std::mem::offset_of!(DistantConstants, accumulate), 12);
        assert_eq!(std::mem::offset_of!(DistantConstants, near_band), 16);
        assert_eq!(std::mem::offset_of!(DistantConstants, falloff), 20);
        assert_eq!(std::mem::offset_of!(DistantConstants, downsample), 24);
        assert_eq!(std::mem::offset_of!(DistantConstants, surfel_mask_reach), 28);
        assert_eq!(std::mem::offset_of!(DistantConstants, billboard_bounds), 32);
        assert_eq!(std::mem::offset_of!(DistantConstants, sphere_skin), 36);
        assert_eq!(std::mem::size_of::<DistantConstants>(), 40);
        assert_eq!(std::mem::offset_of!(UpsampleConstants, plane_tolerance), 4);
        assert_eq!(std::mem::size_of::<UpsampleConstants>(), 8);
        // std430 vec4: centre xyz, radius w.
        assert_eq!(std::mem::size_of::<Sphere>(), 16);
        assert_eq!(std::mem::offset_of!(Sphere, radius), 12);
    }
}
