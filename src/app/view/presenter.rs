//! The window side of a viewer frame: acquire a swapchain image, run the display pass on the
//! renderer's targets, copy the view into the image, present. One submission per frame,
//! waited on (like the renderer's), so GPU times stay per frame and nothing is in flight
//! between frames.

use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

use crate::error::Result;
use crate::gpu::barrier::{image_barrier, raw_image_barrier, transition, Use};
use crate::gpu::{Buffer, CommandContext, Device, GpuTimer, Image, PassTiming, Swapchain};
use crate::pass_id::PassId;
use crate::passes::{DisplayInputs, DisplayPass, Panel, ViewBuffer};
use crate::renderer::Renderer;

/// The renderer and the display pass that reads its targets: built together, and resized
/// together when the window's size changes.
pub struct FrameChain {
    // Dropped first: the display pass's descriptors name the renderer's targets.
    pub display: DisplayPass,
    pub renderer: Renderer,
}

impl FrameChain {
    pub fn new(renderer: Renderer) -> Result<Self> {
        let (layout, _) = renderer.frame_bindings();
        let display = DisplayPass::new(renderer.device(), layout, renderer.targets())?;
        Ok(FrameChain { display, renderer })
    }

    pub fn extent(&self) -> vk::Extent2D {
        self.renderer.targets().visible.extent
    }

    /// The renderer at `extent` (its geometry and occluders kept, see [`Renderer::resize`]),
    /// and a display pass on its new targets.
    pub fn resize(&mut self, extent: vk::Extent2D) -> Result<()> {
        self.renderer.resize(extent.width, extent.height)?;
        let (layout, _) = self.renderer.frame_bindings();
        self.display = DisplayPass::new(self.renderer.device(), layout, self.renderer.targets())?;
        Ok(())
    }
}

/// What one present did.
pub struct Presented {
    pub display: Vec<PassTiming>,
    /// RGB rows of the presented image, when a screenshot was asked for.
    pub screenshot: Option<Vec<u8>>,
}

pub struct Presenter {
    timer: GpuTimer,
    commands: CommandContext,
    screenshot: Option<Buffer>,
    swapchain: Option<Swapchain>,
    present_mode: vk::PresentModeKHR,
    /// The swapchain must be recreated before the next frame (out of date, suboptimal, resized).
    stale: bool,
    device: Arc<Device>,
}

impl Presenter {
    pub fn new(device: &Arc<Device>, present_mode: vk::PresentModeKHR) -> Result<Self> {
        Ok(Presenter {
            timer: GpuTimer::new(device, 1)?,
            commands: CommandContext::new(device, "present")?,
            screenshot: None,
            swapchain: None,
            present_mode,
            stale: true,
            device: device.clone(),
        })
    }

    /// The window changed size: the swapchain is recreated before the next frame.
    pub fn mark_stale(&mut self) {
        self.stale = true;
    }

    /// The current swapchain's size (`None` until one exists, or while the window has no area).
    pub fn extent(&self) -> Option<vk::Extent2D> {
        self.swapchain.as_ref().map(|s| s.extent)
    }

    /// Recreates the swapchain if it is stale; returns whether it did. `window` is the
    /// window's inner size, used where the surface lets the application choose.
    pub fn refresh(&mut self, window: vk::Extent2D) -> Result<bool> {
        if !self.stale && self.swapchain.is_some() {
            return Ok(false);
        }
        // The old swapchain is handed over; nothing uses it (every frame was waited on).
        self.swapchain = Swapchain::new(&self.device, window, self.present_mode, self.swapchain.take())?;
        self.stale = self.swapchain.is_none();
        Ok(self.swapchain.is_some())
    }

    /// Shows `view` of the frame the renderer just rendered (and the panel over it). `None`
    /// when no image could be acquired (the swapchain went out of date: it is marked stale).
    pub fn present(
        &mut self,
        chain: &mut FrameChain,
        view: ViewBuffer,
        panel: Option<&Panel>,
        screenshot: bool,
    ) -> Result<Option<Presented>> {
        let Some(swapchain) = self.swapchain.as_ref() else { return Ok(None) };
        let Some((index, suboptimal)) = swapchain.acquire()? else {
            self.stale = true;
            return Ok(None);
        };
        let image = swapchain.images[index as usize];
        let extent = swapchain.extent;
        let screenshot = screenshot && swapchain.can_read_back;
        let screenshot_bytes = extent.width as u64 * extent.height as u64 * 4;
        if screenshot && self.screenshot.as_ref().map_or(true, |b| b.size < screenshot_bytes) {
            self.screenshot = Some(Buffer::new(
                &self.device,
                "screenshot",
                screenshot_bytes,
                vk::BufferUsageFlags::TRANSFER_DST,
                MemoryLocation::GpuToCpu,
            )?);
        }

        let device = &self.device;
        let cmd = self.commands.begin()?;
        self.timer.reset(cmd);
        self.timer.begin_pass(cmd, PassId::Display)?;
        let renderer = &chain.renderer;
        let inputs = DisplayInputs {
            targets: renderer.targets(),
            frame_set: renderer.frame_bindings().1,
            view,
            distant_optical_depth: renderer.params().distant_holds_optical_depth(),
            panel,
        };
        // SAFETY: every submission of this pass was waited on (here, below).
        unsafe { chain.display.record(cmd, &inputs)? };
        let view_image = &chain.display.view;
        let color = Image::range(vk::ImageAspectFlags::COLOR);
        transition(
            device,
            cmd,
            &[
                image_barrier(view_image, Use::FRAGMENT_SAMPLED, Use::BLIT_SRC),
                raw_image_barrier(image, color, Use::ACQUIRED, Use::BLIT_DST),
            ],
        );
        // Same size: a 1:1 copy. While a resize settles (the renderer still at the old size)
        // the picture is stretched to the window with a linear filter.
        let source = view_image.extent;
        let filter = if source == extent { vk::Filter::NEAREST } else { vk::Filter::LINEAR };
        let layers =
            vk::ImageSubresourceLayers::default().aspect_mask(vk::ImageAspectFlags::COLOR).layer_count(1);
        let corner = |e: vk::Extent2D| vk::Offset3D { x: e.width as i32, y: e.height as i32, z: 1 };
        let region = vk::ImageBlit::default()
            .src_subresource(layers)
            .src_offsets([vk::Offset3D::default(), corner(source)])
            .dst_subresource(layers)
            .dst_offsets([vk::Offset3D::default(), corner(extent)]);
        // SAFETY: both images are in the layouts the barriers above put them in.
        unsafe {
            device.raw.cmd_blit_image(
                cmd,
                view_image.raw,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                image,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &[region],
                filter,
            );
        }
        let mut after = vec![image_barrier(view_image, Use::BLIT_SRC, Use::FRAGMENT_SAMPLED)];
        if screenshot {
            transition(device, cmd, &[raw_image_barrier(image, color, Use::BLIT_DST, Use::TRANSFER_SRC)]);
            let copy = vk::BufferImageCopy::default().image_subresource(layers).image_extent(vk::Extent3D {
                width: extent.width,
                height: extent.height,
                depth: 1,
            });
            let buffer = self.screenshot.as_ref().expect("allocated above").raw;
            // SAFETY: the image is in TRANSFER_SRC_OPTIMAL; the buffer holds the whole image.
            unsafe {
                device.raw.cmd_copy_image_to_buffer(
                    cmd,
                    image,
                    vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                    buffer,
                    &[copy],
                )
            };
            after.push(raw_image_barrier(image, color, Use::TRANSFER_SRC, Use::PRESENT));
        } else {
            after.push(raw_image_barrier(image, color, Use::BLIT_DST, Use::PRESENT));
        }
        transition(device, cmd, &after);
        self.timer.end_pass(cmd);
        self.commands.submit_with_semaphores_and_wait(
            Some((swapchain.image_available, vk::PipelineStageFlags2::BLIT)),
            Some(swapchain.render_finished[index as usize]),
        )?;
        let display = self.timer.read()?;
        let pixels = screenshot.then(|| {
            let bytes =
                &self.screenshot.as_ref().expect("allocated above").mapped()[..screenshot_bytes as usize];
            let bgra = swapchain.format == vk::Format::B8G8R8A8_UNORM;
            bytes
                .chunks_exact(4)
                .flat_map(|p| if bgra { [p[2], p[1], p[0]] } else { [p[0], p[1], p[2]] })
                .collect()
        });
        if swapchain.present(index)? || suboptimal {
            self.stale = true;
        }
        Ok(Some(Presented { display, screenshot: pixels }))
    }
}
