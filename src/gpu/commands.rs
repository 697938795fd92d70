//! A command pool, one primary command buffer and a fence: the unit of submission.
//!
//! The renderer records a whole frame into one of these and waits on the fence before reading
//! timestamps or images back; uploads use `run_once`.

use ash::vk;
use std::sync::Arc;

use super::Device;
use crate::error::{Result, VkResultExt};

pub struct CommandContext {
    device: Arc<Device>,
    pool: vk::CommandPool,
    pub cmd: vk::CommandBuffer,
    fence: vk::Fence,
}

impl CommandContext {
    pub fn new(device: &Arc<Device>, name: &str) -> Result<Self> {
        let pool_info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(device.queue_family)
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        // SAFETY: objects are created on a live device and destroyed in Drop.
        let pool = unsafe { device.raw.create_command_pool(&pool_info, None) }.vk("vkCreateCommandPool")?;
        let mut context = CommandContext {
            device: device.clone(),
            pool,
            cmd: vk::CommandBuffer::null(),
            fence: vk::Fence::null(),
        };
        let alloc_info = vk::CommandBufferAllocateInfo::default()
            .command_pool(pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        // SAFETY: the pool is live and owned by this context, which frees it in Drop.
        context.cmd =
            unsafe { device.raw.allocate_command_buffers(&alloc_info) }.vk("vkAllocateCommandBuffers")?[0];
        // SAFETY: a plain fence on a live device, destroyed in Drop.
        context.fence =
            unsafe { device.raw.create_fence(&vk::FenceCreateInfo::default(), None) }.vk("vkCreateFence")?;
        device.set_name(pool, &format!("{name} pool"));
        device.set_name(context.cmd, name);
        device.set_name(context.fence, &format!("{name} fence"));
        Ok(context)
    }

    /// Resets and begins the command buffer for one submission.
    pub fn begin(&self) -> Result<vk::CommandBuffer> {
        // SAFETY: the previous submission (if any) was waited on in submit_and_wait.
        unsafe {
            self.device
                .raw
                .reset_command_buffer(self.cmd, vk::CommandBufferResetFlags::empty())
                .vk("vkResetCommandBuffer")?;
            let info =
                vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
            self.device.raw.begin_command_buffer(self.cmd, &info).vk("vkBeginCommandBuffer")?;
        }
        Ok(self.cmd)
    }

    /// Ends, submits and blocks until the GPU has finished the work.
    pub fn submit_and_wait(&self) -> Result<()> {
        self.submit_with_semaphores_and_wait(None, None)
    }

    /// The same, waiting on `wait` (a semaphore and the stage it unblocks) before the work
    /// starts and signalling `signal` when it ends (the viewer: acquire → frame → present).
    pub fn submit_with_semaphores_and_wait(
        &self,
        wait: Option<(vk::Semaphore, vk::PipelineStageFlags2)>,
        signal: Option<vk::Semaphore>,
    ) -> Result<()> {
        let waits: Vec<_> = wait
            .iter()
            .map(|(semaphore, stage)| {
                vk::SemaphoreSubmitInfo::default().semaphore(*semaphore).stage_mask(*stage)
            })
            .collect();
        let signals: Vec<_> = signal
            .iter()
            .map(|semaphore| {
                vk::SemaphoreSubmitInfo::default()
                    .semaphore(*semaphore)
                    .stage_mask(vk::PipelineStageFlags2::ALL_COMMANDS)
            })
            .collect();
        // SAFETY: cmd is recording (begin was called); the fence is unsignalled (reset below after wait).
        unsafe {
            self.device.raw.end_command_buffer(self.cmd).vk("vkEndCommandBuffer")?;
            let cmds = [vk::CommandBufferSubmitInfo::default().command_buffer(self.cmd)];
            let submit = vk::SubmitInfo2::default()
                .command_buffer_infos(&cmds)
                .wait_semaphore_infos(&waits)
                .signal_semaphore_infos(&signals);
            self.device.raw.queue_submit2(self.device.queue, &[submit], self.fence).vk("vkQueueSubmit2")?;
            self.device.raw.wait_for_fences(&[self.fence], true, u64::MAX).vk("vkWaitForFences")?;
            self.device.raw.reset_fences(&[self.fence]).vk("vkResetFences")?;
        }
        Ok(())
    }

    /// Records `record` into the buffer, submits it and waits.
    pub fn run_once(&self, record: impl FnOnce(vk::CommandBuffer)) -> Result<()> {
        let cmd = self.begin()?;
        record(cmd);
        self.submit_and_wait()
    }
}

impl Drop for CommandContext {
    fn drop(&mut self) {
        // SAFETY: submissions are always waited on before returning, so nothing is in flight.
        unsafe {
            self.device.raw.destroy_fence(self.fence, None);
            self.device.raw.destroy_command_pool(self.pool, None);
        }
    }
}
