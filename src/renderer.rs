//! The frame: which passes run, in which order, on which targets.
//!
//! ```text
//! nd_front        ─► nd_layers.xy (normal+depth), albedo              paper §4.1
//! nd_back         ─► nd_layers.zw (normal+depth of nearest back face)
//! nd_peel         depth_back ─► nd_peel (the next solid behind: its front .xy, back .zw;
//!                 `--gtao-peel on`, gtao only)
//! nd_mips         nd_layers ─► its levels 1..4 (`--nd-mips on`)         paper §8
//! image_space     nd_layers, sampling pattern ─► ao_local(_raw)        paper §4.2
//!   or gtao       nd_layers, depth_front (pixels with a surface) ─► ao_local(_raw)
//!                 (`--combine union`: image_space also ─► ao_distant_mask)
//! denoise         ao_local_raw ─► ao_local
//! distant         nd_layers, spheres, surfels ─► ao_distant (sum or product), or
//!                 ─► ao_distant_mask (the union, logic OR)          paper §5, §8.2
//! distant_resolve ao_distant_mask ─► ao_distant(_raw)  (the union only)
//! distant_upsample reduced-resolution term ─► full resolution  (`--distant-resolution half|quarter`)
//! distant_denoise ao_distant_raw ─► ao_distant          (the union, denoise on)
//! combine         ao_local, ao_distant, albedo, normals ─► ao_combined, final_color   paper §6
//! ```
//! Each pass is bracketed by the GPU timer (timestamps, fragment invocations, debug label).
//! The frame is one command buffer, submitted and waited on; readback happens afterwards.

mod readback;
pub mod uniforms;

pub use readback::{FrameImages, NdLayerImage, TargetSet};

use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;
use std::time::Instant;

use crate::error::{Error, Result};
use crate::gpu::barrier::{image_barrier, transition, Use};
use crate::gpu::descriptors::{write_uniform_buffer, DescriptorBindings};
use crate::gpu::readback::Readback;
use crate::gpu::{Buffer, CommandContext, Device, GpuTimer, PassTiming};
use crate::params::{guard_band_pixels, AoParams, DistantAccumulation, DistantMode, LocalMethod};
use crate::pass_id::PassId;
use crate::passes::denoise::DenoisedTerm;
use crate::passes::geometry::{self, SceneGeometry};
use crate::passes::image_space::ImageSpaceConstants;
use crate::passes::targets::FrameTargets;
use crate::passes::{
    CombineConstants, CombinePass, DenoisePass, DistantInputs, DistantPass, GtaoConstants, GtaoPass,
    GtaoVariant, ImageSpaceInputs, ImageSpacePass, NdBufferPass, NdInputs, NdLayer, NdMipsPass, NdPeelPass,
};
use crate::scene::camera::Camera;
use crate::scene::Scene;
use crate::scene::Sphere;
use crate::shader_interface::BINDING_FRAME_UNIFORMS;
use uniforms::FrameUniforms;

/// Timed passes a frame may hold (room for every pass of the method plus extras).
const MAX_PASSES: u32 = 16;

/// Set 0 of every pass: the frame uniforms.
struct FrameBindings {
    uniforms: Buffer,
    bindings: DescriptorBindings,
}

impl FrameBindings {
    fn new(device: &Arc<Device>) -> Result<Self> {
        let uniforms = Buffer::new(
            device,
            "frame uniforms",
            std::mem::size_of::<FrameUniforms>() as u64,
            vk::BufferUsageFlags::UNIFORM_BUFFER,
            MemoryLocation::CpuToGpu,
        )?;
        let stages = vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT;
        let bindings = DescriptorBindings::new(
            device,
            "frame",
            &[(BINDING_FRAME_UNIFORMS, vk::DescriptorType::UNIFORM_BUFFER, stages)],
        )?;
        // SAFETY: the set was just allocated; no command buffer has bound it yet.
        unsafe { write_uniform_buffer(device, bindings.set, BINDING_FRAME_UNIFORMS, &uniforms) };
        Ok(FrameBindings { uniforms, bindings })
    }
}

/// Parameters that need an optional device feature.
fn supported_by(device: &Device, params: &AoParams) -> Result<()> {
    let bitmask_scatter =
        params.distant == DistantMode::Scatter && params.distant_accumulation == DistantAccumulation::Bitmask;
    if bitmask_scatter && !device.info.logic_op {
        return Err(Error::MissingFeature {
            device: device.info.name.clone(),
            missing: "logicOp (--distant-accumulation bitmask with scatter ORs masks in the blend unit; \
                      use --distant gather)"
                .into(),
        });
    }
    Ok(())
}

/// What one frame measured.
#[derive(Debug, Clone)]
pub struct FrameStats {
    pub passes: Vec<PassTiming>,
    /// Host time to record, submit and wait for the frame.
    pub cpu_ms: f64,
}

pub struct Renderer {
    // Declaration order is drop order: everything that holds GPU objects goes before `device`,
    // and Drop waits for the GPU first.
    nd_pass: NdBufferPass,
    /// The targets and the passes that bind them: what a new picture size makes anew.
    sized: FrameSized,
    params: AoParams,
    /// Benchmarks time the image-space pass's fetch-only probe in every frame.
    fetch_probe: bool,
    frame: FrameBindings,
    geometry: SceneGeometry,
    timer: GpuTimer,
    /// Copies targets back between frames (`read_back`); reused by frame sequences.
    readback: std::cell::RefCell<Readback>,
    commands: CommandContext,
    device: Arc<Device>,
}

impl Renderer {
    pub fn new(
        device: &Arc<Device>,
        scene: &Scene,
        width: u32,
        height: u32,
        params: &AoParams,
    ) -> Result<Self> {
        params.validate()?;
        supported_by(device, params)?;
        let border = frame_border(device, width, height, params)?;
        let geometry = SceneGeometry::upload(device, scene)?;
        let frame = FrameBindings::new(device)?;
        let commands = CommandContext::new(device, "frame")?;
        let sized = FrameSized::new(device, &frame, &commands, width, height, border, params)?;
        Ok(Renderer {
            nd_pass: NdBufferPass::new(device, &frame.bindings.layout)?,
            sized,
            params: params.clone(),
            fetch_probe: false,
            timer: GpuTimer::new(device, MAX_PASSES)?,
            readback: std::cell::RefCell::new(Readback::new(device)?),
            commands,
            frame,
            geometry,
            device: device.clone(),
        })
    }

    /// A picture of `width`×`height` from the next frame on, with the same scene geometry
    /// (not uploaded again), occluders and parameters: the targets and the passes that bind
    /// them are made anew, as a window's resize needs. On an error the renderer is unchanged.
    pub fn resize(&mut self, width: u32, height: u32) -> Result<()> {
        let border = frame_border(&self.device, width, height, &self.params)?;
        let mut sized =
            FrameSized::new(&self.device, &self.frame, &self.commands, width, height, border, &self.params)?;
        // The passes are replaced (and the old ones freed) below: nothing may still run.
        self.device.wait_idle()?;
        let (spheres, facing, patches) = self.sized.distant.occluders();
        // SAFETY: the device is idle and the new pass has not been used yet.
        unsafe { sized.distant.set_spheres(spheres, facing, patches)? };
        self.sized = sized;
        Ok(())
    }

    /// Changes the AO parameters for the following frames (no pipelines are rebuilt). The
    /// guard band sizes the targets, so it cannot change here: make a new renderer for that.
    pub fn set_params(&mut self, params: &AoParams) -> Result<()> {
        params.validate()?;
        supported_by(&self.device, params)?;
        let height = self.sized.targets.visible.extent.height;
        if guard_band_pixels(params.guard_band, height) != self.sized.targets.border() {
            return Err(Error::invalid(
                "--guard-band",
                "the guard band sizes the render targets: it needs a new renderer",
            ));
        }
        // SAFETY: `render` waits for its frame before returning, so no frame is in flight here.
        unsafe { self.sized.image_space.set_pattern_seed(params.pattern_seed)? };
        self.params = params.clone();
        Ok(())
    }

    /// The distant occluders (world space) for the following frames; may change every frame
    /// (deforming models) without reallocating unless the count grows.
    pub fn set_spheres(&mut self, spheres: &[Sphere]) -> Result<()> {
        self.set_occluders(spheres, &[], &[])
    }

    /// Spheres and surfels: `facing[i]` is surfel i's unit normal (xyz) and where its reach
    /// starts as a fraction of its d_far (w), `patches[i]` its patch's shape, both zero for a
    /// sphere (empty: all spheres); see `scene::surfels` and `scene::occluders::SURFEL_LEVELS`.
    pub fn set_occluders(
        &mut self,
        spheres: &[Sphere],
        facing: &[glam::Vec4],
        patches: &[crate::scene::surfels::SurfelPatch],
    ) -> Result<()> {
        // SAFETY: `render` waits for its frame before returning, so no frame is in flight here.
        unsafe { self.sized.distant.set_spheres(spheres, facing, patches) }
    }

    pub fn sphere_count(&self) -> u32 {
        self.sized.distant.sphere_count()
    }

    /// The distant spheres as last set.
    pub fn spheres(&self) -> &[Sphere] {
        self.sized.distant.spheres()
    }

    /// Deformed vertices (the scene's count and order) for the next frame, copied on the GPU
    /// into the existing vertex buffer at the start of that frame (pass `vertex_update`).
    pub fn update_vertices(&mut self, vertices: &[geometry::Vertex]) -> Result<()> {
        // SAFETY: `render` waits for its frame before returning, so no frame is in flight here.
        unsafe { self.geometry.stage_vertices(&self.device, vertices) }
    }

    /// Adds the pass `fetch_probe` (the image-space taps without the AO maths) to every frame,
    /// before `image_space`, so a benchmark measures both in the same frames.
    pub fn set_fetch_probe(&mut self, enabled: bool) {
        self.fetch_probe = enabled;
    }

    pub fn params(&self) -> &AoParams {
        &self.params
    }

    pub fn device(&self) -> &Arc<Device> {
        &self.device
    }

    /// Set 0 of every pass (the frame uniforms of the last frame rendered), for passes the
    /// renderer does not own (the viewer's display pass).
    pub fn frame_bindings(&self) -> (&crate::gpu::descriptors::DescriptorSetLayout, vk::DescriptorSet) {
        (&self.frame.bindings.layout, self.frame.bindings.set)
    }

    pub fn targets(&self) -> &FrameTargets {
        &self.sized.targets
    }

    pub fn triangles(&self) -> usize {
        self.geometry.triangles
    }

    /// Renders one frame and returns its per-pass GPU times (read after the frame's fence).
    /// `camera` is the picture's; the passes see it widened by the guard band.
    pub fn render(&mut self, camera: &Camera) -> Result<FrameStats> {
        let extent = self.sized.targets.visible.extent;
        if (camera.width, camera.height) != (extent.width, extent.height) {
            return Err(Error::invalid(
                "camera",
                format!(
                    "{}x{} does not match the renderer's {}x{}",
                    camera.width, camera.height, extent.width, extent.height
                ),
            ));
        }
        let start = Instant::now();
        let visible = self.sized.targets.visible;
        let camera = &camera.with_border(self.sized.targets.border());
        let uniforms = FrameUniforms::from_camera(camera, visible);
        // SAFETY: the previous frame was waited on, so the GPU is not reading the uniforms.
        unsafe { self.frame.uniforms.write(0, bytemuck::bytes_of(&uniforms)) };

        let cmd = self.commands.begin()?;
        self.timer.reset(cmd);
        if self.geometry.upload_is_pending() {
            self.timer.begin_pass(cmd, PassId::VertexUpdate)?;
            self.geometry.record_upload(&self.device, cmd);
            self.timer.end_pass(cmd);
        }
        // r_far's radius in pixels at view depth 1: both denoise passes narrow to it.
        let disc_px_at_unit_depth = self.params.r_far * camera.pixel_focal();
        let nd_inputs = NdInputs {
            targets: &self.sized.targets,
            geometry: &self.geometry,
            frame_set: self.frame.bindings.set,
        };
        for layer in [NdLayer::Front, NdLayer::Back] {
            self.timer.begin_pass(cmd, layer.pass_id())?;
            self.nd_pass.record(cmd, layer, &nd_inputs);
            self.timer.end_pass(cmd);
        }
        if self.peels() {
            self.timer.begin_pass(cmd, PassId::NdPeel)?;
            self.sized.nd_peel.record(cmd, &self.sized.targets, &self.geometry, self.frame.bindings.set);
            self.timer.end_pass(cmd);
        }

        if self.params.local && self.params.nd_mips {
            self.timer.begin_pass(cmd, PassId::NdMips)?;
            self.sized.nd_mips.record(cmd, &self.sized.targets, self.frame.bindings.set);
            self.timer.end_pass(cmd);
        }

        // With denoising on, the raw term goes to its own target and the denoise pass writes
        // ao_local; off, the raw term is ao_local itself.
        let denoise = self.denoise_runs();
        let mut image_space_inputs = ImageSpaceInputs {
            targets: &self.sized.targets,
            output: if denoise { &self.sized.targets.ao_local_raw } else { &self.sized.targets.ao_local },
            frame_set: self.frame.bindings.set,
            constants: ImageSpaceConstants::new(&self.params, camera),
            union_mask: self.params.local_joins_union().then_some(&self.sized.targets.ao_distant_mask),
        };
        if self.params.local {
            if self.fetch_probe {
                self.timer.begin_pass(cmd, PassId::FetchProbe)?;
                self.sized.image_space.record_fetch_probe(cmd, &image_space_inputs);
                self.timer.end_pass(cmd);
            }
            match self.params.local_method {
                LocalMethod::Paper => {
                    self.timer.begin_pass(cmd, PassId::ImageSpace)?;
                    self.sized.image_space.record(cmd, &image_space_inputs);
                    self.timer.end_pass(cmd);
                }
                LocalMethod::Gtao => {
                    self.timer.begin_pass(cmd, PassId::Gtao)?;
                    let constants = GtaoConstants::new(&self.params, camera);
                    let output = image_space_inputs.output;
                    let variant = GtaoVariant::new(&self.params);
                    self.sized.gtao.record(
                        cmd,
                        output,
                        &self.sized.targets.depth_front,
                        visible,
                        self.frame.bindings.set,
                        &constants,
                        variant,
                    );
                    self.timer.end_pass(cmd);
                }
            }
            if denoise {
                self.timer.begin_pass(cmd, PassId::Denoise)?;
                self.sized.denoise.record(
                    cmd,
                    &self.sized.targets,
                    self.frame.bindings.set,
                    DenoisedTerm::Local,
                    disc_px_at_unit_depth,
                );
                self.timer.end_pass(cmd);
            }
        } else {
            // Local term off: the pass runs with no samples, writing accessibility 1 (untimed).
            image_space_inputs.constants.max_samples = 0;
            self.sized.image_space.record(cmd, &image_space_inputs);
        }

        // With the pass off, the accumulator is still cleared, so ao_distant reads as open.
        // At reduced resolution the pass fills the top-left 1/s of its target and an upsample
        // brings the term back to full resolution.
        let downsample =
            if self.params.distant == DistantMode::Off { 1 } else { self.params.distant_resolution.factor() };
        let reduced = downsample > 1;
        let distant_inputs = DistantInputs {
            targets: &self.sized.targets,
            frame_set: self.frame.bindings.set,
            epsilon: self.params.epsilon,
            mode: self.params.distant,
            near_distance: self.params.distant_near,
            near_band: self.params.distant_near_band,
            falloff: self.params.falloff,
            sphere_skin: self.params.sphere_skin,
            accumulation: self.params.distant_accumulation,
            extend_mask: self.params.local_joins_union(),
            downsample,
        };
        if self.params.distant == DistantMode::Off {
            self.sized.distant.record(cmd, &distant_inputs);
        } else {
            self.timer.begin_pass(cmd, PassId::Distant)?;
            self.sized.distant.record(cmd, &distant_inputs);
            self.timer.end_pass(cmd);
        }
        let frame_set = self.frame.bindings.set;
        if self.params.writes_distant_mask() {
            // The union of occluders: mask → occlusion, (reduced resolution) upsampled, then
            // (denoise on) the same edge-aware filter as the local term. Each step writes the
            // image the next reads, ending in ao_distant.
            let denoise = self.params.denoise;
            let (distant, raw) = (&self.sized.targets.ao_distant, &self.sized.targets.ao_distant_raw);
            let resolved = match (reduced, denoise) {
                (false, false) => distant, // the resolve is the last step
                (false, true) => raw,      // denoise: raw → ao_distant
                (true, false) => raw,      // upsample: raw → ao_distant
                (true, true) => distant,   // upsample: ao_distant → raw; denoise: raw → ao_distant
            };
            self.timer.begin_pass(cmd, PassId::DistantResolve)?;
            self.sized.distant.record_resolve(cmd, frame_set, resolved, downsample, visible);
            self.timer.end_pass(cmd);
            if reduced {
                self.timer.begin_pass(cmd, PassId::DistantUpsample)?;
                self.sized.distant.record_upsample(cmd, frame_set, &self.sized.targets, !denoise, downsample);
                self.timer.end_pass(cmd);
            }
            if denoise {
                self.timer.begin_pass(cmd, PassId::DistantDenoise)?;
                self.sized.denoise.record(
                    cmd,
                    &self.sized.targets,
                    frame_set,
                    DenoisedTerm::Distant,
                    disc_px_at_unit_depth,
                );
                self.timer.end_pass(cmd);
            }
        } else if reduced {
            // The sum, accumulated in ao_distant_raw at reduced resolution.
            self.timer.begin_pass(cmd, PassId::DistantUpsample)?;
            self.sized.distant.record_upsample(cmd, frame_set, &self.sized.targets, true, downsample);
            self.timer.end_pass(cmd);
        }

        self.timer.begin_pass(cmd, PassId::Combine)?;
        let combine_constants = CombineConstants::new(&self.params, camera);
        self.sized.combine.record(cmd, &self.sized.targets, self.frame.bindings.set, &combine_constants);
        self.timer.end_pass(cmd);

        self.commands.submit_and_wait()?;
        let passes = self.timer.read()?;
        Ok(FrameStats { passes, cpu_ms: start.elapsed().as_secs_f64() * 1e3 })
    }

    /// Device memory of all render targets (bytes).
    pub fn target_memory_bytes(&self) -> u64 {
        self.sized.targets.memory_bytes()
    }
}

/// The picture's guard band in pixels for `width`×`height`, once the size (and the frame it
/// makes with its guard band) is known to fit the device.
fn frame_border(device: &Device, width: u32, height: u32, params: &AoParams) -> Result<u32> {
    let max = device.info.max_image_dimension_2d;
    if width == 0 || height == 0 || width > max || height > max {
        return Err(Error::invalid(
            "--size",
            format!("{width}x{height}: this device allows sides of 1..={max}"),
        ));
    }
    let border = guard_band_pixels(params.guard_band, height);
    let (frame_width, frame_height) = (width + 2 * border, height + 2 * border);
    if frame_width > max || frame_height > max {
        return Err(Error::invalid(
            "--guard-band",
            format!(
                "{}: {width}x{height} with {border} pixels on each side is {frame_width}x{frame_height}, \
                 over this device's {max}",
                params.guard_band
            ),
        ));
    }
    Ok(border)
}

/// What depends on the picture's size: the targets and every pass that binds them
/// (declaration order is drop order: the passes, then the targets).
struct FrameSized {
    image_space: ImageSpacePass,
    denoise: DenoisePass,
    gtao: GtaoPass,
    nd_mips: NdMipsPass,
    distant: DistantPass,
    nd_peel: NdPeelPass,
    combine: CombinePass,
    targets: FrameTargets,
}

impl FrameSized {
    fn new(
        device: &Arc<Device>,
        frame: &FrameBindings,
        commands: &CommandContext,
        width: u32,
        height: u32,
        border: u32,
        params: &AoParams,
    ) -> Result<Self> {
        let targets = FrameTargets::new(device, vk::Extent2D { width, height }, border)?;
        // The union of occluders' targets are bound whether or not a frame writes them (only
        // `bitmask` frames do), and so are the peeled layers (only `--gtao-peel on` frames):
        // they start in the sampled layout, as every pass leaves its outputs, so any frame
        // binds valid images. (The pyramid's levels are the ND-buffer's
        // mip levels: the ND pass moves them all with level 0, so with `--nd-mips off` they
        // are in the sampled layout too, and never read.)
        let to_sampled: Vec<_> = [&targets.ao_distant_mask, &targets.ao_distant_raw, &targets.nd_peel]
            .into_iter()
            .map(|i| image_barrier(i, Use::DISCARD, Use::FRAGMENT_SAMPLED))
            .collect();
        commands.run_once(|cmd| transition(device, cmd, &to_sampled))?;
        let layout = &frame.bindings.layout;
        Ok(FrameSized {
            image_space: ImageSpacePass::new(device, layout, &targets, params.pattern_seed)?,
            denoise: DenoisePass::new(device, layout, &targets)?,
            gtao: GtaoPass::new(device, layout, &targets)?,
            nd_mips: NdMipsPass::new(device, layout, &targets)?,
            nd_peel: NdPeelPass::new(device, layout, &targets)?,
            distant: DistantPass::new(device, layout, &targets)?,
            combine: CombinePass::new(device, layout, &targets)?,
            targets,
        })
    }
}

impl Drop for Renderer {
    fn drop(&mut self) {
        // Nothing may be freed while the GPU could still use it (an error mid-frame can leave a
        // submission in flight). If waiting fails the device is lost and freeing is moot.
        let _ = self.device.wait_idle();
    }
}
