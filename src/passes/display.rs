//! The viewer's display pass (`vkao view`): one full-screen pass that shows one of the frame's
//! targets (the shaded frame, an AO term, normals, a depth layer) and draws the text panel over
//! it, into the `view` image that the viewer then blits to the swapchain.
//!
//! It only reads what the renderer's passes wrote, so the viewer runs the very same frame as
//! `vkao render`; with the panel hidden, the view of `final` holds `final.png`'s bytes.

use ash::vk;
use bytemuck::{Pod, Zeroable};
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

use super::fullscreen::{fullscreen_pipeline, record_fullscreen, FullscreenTarget};
use crate::error::{Error, Result};
use crate::gpu::descriptors::{
    write_sampled_image, write_storage_buffer, DescriptorBindings, DescriptorSetLayout, Sampler,
};
use crate::gpu::pipeline::GraphicsPipeline;
use crate::gpu::{shaders, Buffer, Device, Image};
use crate::passes::targets::FrameTargets;
use crate::shader_interface::{
    BINDING_DISPLAY_AO_COMBINED, BINDING_DISPLAY_AO_DISTANT, BINDING_DISPLAY_AO_LOCAL,
    BINDING_DISPLAY_AO_LOCAL_RAW, BINDING_DISPLAY_FINAL, BINDING_DISPLAY_FONT, BINDING_DISPLAY_ND_LAYERS,
    BINDING_DISPLAY_TEXT, VIEW_AO, VIEW_AO_DISTANT, VIEW_AO_LOCAL, VIEW_AO_LOCAL_RAW, VIEW_BACK_DEPTH,
    VIEW_DEPTH, VIEW_FINAL, VIEW_NORMALS,
};

/// The view image's format: the combine pass's output format, so `final` is a plain copy.
pub const VIEW_FORMAT: vk::Format = crate::passes::targets::FINAL_FORMAT;

/// The largest text grid the panel can hold (columns × rows of 8×8 glyphs).
pub const PANEL_MAX_COLUMNS: usize = 120;
pub const PANEL_MAX_ROWS: usize = 64;

/// Which buffer the viewer shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ViewBuffer {
    Final,
    Ao,
    AoLocal,
    AoLocalRaw,
    AoDistant,
    Normals,
    Depth,
    BackDepth,
}

impl ViewBuffer {
    /// In the order of the viewer's number keys (1 = final).
    pub const ALL: [ViewBuffer; 8] = [
        ViewBuffer::Final,
        ViewBuffer::Ao,
        ViewBuffer::AoLocal,
        ViewBuffer::AoLocalRaw,
        ViewBuffer::AoDistant,
        ViewBuffer::Normals,
        ViewBuffer::Depth,
        ViewBuffer::BackDepth,
    ];

    /// Named after the output file that holds the same buffer.
    pub const fn name(self) -> &'static str {
        match self {
            ViewBuffer::Final => "final",
            ViewBuffer::Ao => "ao",
            ViewBuffer::AoLocal => "ao_local",
            ViewBuffer::AoLocalRaw => "ao_local_raw",
            ViewBuffer::AoDistant => "ao_distant",
            ViewBuffer::Normals => "normals",
            ViewBuffer::Depth => "depth",
            ViewBuffer::BackDepth => "back_depth",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|v| v.name() == name)
    }

    const fn shader_value(self) -> u32 {
        match self {
            ViewBuffer::Final => VIEW_FINAL,
            ViewBuffer::Ao => VIEW_AO,
            ViewBuffer::AoLocal => VIEW_AO_LOCAL,
            ViewBuffer::AoLocalRaw => VIEW_AO_LOCAL_RAW,
            ViewBuffer::AoDistant => VIEW_AO_DISTANT,
            ViewBuffer::Normals => VIEW_NORMALS,
            ViewBuffer::Depth => VIEW_DEPTH,
            ViewBuffer::BackDepth => VIEW_BACK_DEPTH,
        }
    }
}

/// Mirrors the push constants of `glsl/display.frag`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct DisplayConstants {
    view: u32,
    distant_optical_depth: u32,
    columns: u32,
    rows: u32,
    scale: u32,
    highlight_row: u32,
    pad: [u32; 2],
}

/// The panel's text: lines of ASCII, one of them optionally highlighted.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Panel {
    pub lines: Vec<String>,
    pub highlight: Option<usize>,
    /// Screen pixels per glyph pixel (1: 8×8-pixel characters).
    pub scale: u32,
}

/// What one display frame shows.
pub struct DisplayInputs<'a> {
    pub targets: &'a FrameTargets,
    pub frame_set: vk::DescriptorSet,
    pub view: ViewBuffer,
    /// ao_distant holds optical depth (`--distant-accumulation multiply`).
    pub distant_optical_depth: bool,
    /// `None` hides the panel.
    pub panel: Option<&'a Panel>,
}

pub struct DisplayPass {
    device: Arc<Device>,
    pipeline: GraphicsPipeline,
    bindings: DescriptorBindings,
    _font: Buffer,
    text: Buffer,
    /// Written by this pass; the viewer copies it to the swapchain image.
    pub view: Image,
    _sampler: Sampler,
}

/// The 8×8 ASCII font as the shader reads it: two little-endian words per glyph.
fn font_words() -> Vec<u32> {
    font8x8::legacy::BASIC_LEGACY
        .iter()
        .flat_map(|rows| {
            [
                u32::from_le_bytes([rows[0], rows[1], rows[2], rows[3]]),
                u32::from_le_bytes([rows[4], rows[5], rows[6], rows[7]]),
            ]
        })
        .collect()
}

/// The panel as grid cells: `columns` wide (the longest line, clipped), 0 past a line's end.
fn panel_cells(panel: &Panel) -> (usize, usize, Vec<u32>) {
    let columns = panel.lines.iter().map(|l| l.len()).max().unwrap_or(0).min(PANEL_MAX_COLUMNS);
    let rows = panel.lines.len().min(PANEL_MAX_ROWS);
    let mut cells = vec![0u32; columns * rows];
    for (row, line) in panel.lines.iter().take(rows).enumerate() {
        for (column, byte) in line.bytes().take(columns).enumerate() {
            // Outside ASCII: a '?' (the font has only ASCII); a space still gets a backdrop.
            cells[row * columns + column] =
                if byte.is_ascii() && byte >= b' ' { byte as u32 } else { b'?' as u32 };
        }
    }
    (columns, rows, cells)
}

impl DisplayPass {
    pub fn new(
        device: &Arc<Device>,
        frame_layout: &DescriptorSetLayout,
        targets: &FrameTargets,
    ) -> Result<Self> {
        let sampled = vk::DescriptorType::COMBINED_IMAGE_SAMPLER;
        let storage = vk::DescriptorType::STORAGE_BUFFER;
        let fragment = vk::ShaderStageFlags::FRAGMENT;
        let images = [
            (BINDING_DISPLAY_ND_LAYERS, &targets.nd_layers),
            (BINDING_DISPLAY_AO_LOCAL, &targets.ao_local),
            (BINDING_DISPLAY_AO_LOCAL_RAW, &targets.ao_local_raw),
            (BINDING_DISPLAY_AO_DISTANT, &targets.ao_distant),
            (BINDING_DISPLAY_AO_COMBINED, &targets.ao_combined),
            (BINDING_DISPLAY_FINAL, &targets.final_color),
        ];
        let mut layout: Vec<_> = images.iter().map(|(binding, _)| (*binding, sampled, fragment)).collect();
        layout.push((BINDING_DISPLAY_FONT, storage, fragment));
        layout.push((BINDING_DISPLAY_TEXT, storage, fragment));
        let bindings = DescriptorBindings::new(device, "display", &layout)?;
        let sampler = Sampler::nearest_clamp(device, "display nearest sampler")?;
        let font = Buffer::with_data(
            device,
            "display font",
            bytemuck::cast_slice(&font_words()),
            vk::BufferUsageFlags::STORAGE_BUFFER,
        )?;
        let text = Buffer::new(
            device,
            "display panel text",
            (PANEL_MAX_COLUMNS * PANEL_MAX_ROWS * 4) as u64,
            vk::BufferUsageFlags::STORAGE_BUFFER,
            MemoryLocation::CpuToGpu,
        )?;
        // SAFETY: the set was just allocated; no command buffer has bound it yet.
        unsafe {
            for (binding, image) in images {
                write_sampled_image(device, bindings.set, binding, image.view, &sampler);
            }
            write_storage_buffer(device, bindings.set, BINDING_DISPLAY_FONT, &font);
            write_storage_buffer(device, bindings.set, BINDING_DISPLAY_TEXT, &text);
        }
        let view = Image::new_2d(
            device,
            "view",
            VIEW_FORMAT,
            targets.visible.extent,
            vk::ImageUsageFlags::COLOR_ATTACHMENT
                | vk::ImageUsageFlags::SAMPLED
                | vk::ImageUsageFlags::TRANSFER_SRC,
        )?;
        let pipeline = fullscreen_pipeline(
            device,
            "display",
            &shaders::DISPLAY_FRAG,
            &[frame_layout.raw, bindings.layout.raw],
            std::mem::size_of::<DisplayConstants>() as u32,
            &[VIEW_FORMAT],
        )?;
        Ok(DisplayPass {
            device: device.clone(),
            pipeline,
            bindings,
            _font: font,
            text,
            view,
            _sampler: sampler,
        })
    }

    /// Writes the panel's text for the next `record`.
    ///
    /// # Safety
    /// No submitted command buffer that runs this pass may still be executing (the text buffer
    /// is host-visible and read by the GPU).
    unsafe fn write_panel(&mut self, panel: &Panel) -> (usize, usize) {
        let (columns, rows, cells) = panel_cells(panel);
        // SAFETY: the caller guarantees the GPU is not reading the buffer.
        unsafe { self.text.write(0, bytemuck::cast_slice(&cells)) };
        (columns, rows)
    }

    /// Records the pass (leaves `view` ready to be sampled, as every pass leaves its output).
    ///
    /// # Safety
    /// As for `write_panel`: the previous submission of this pass has finished.
    pub unsafe fn record(&mut self, cmd: vk::CommandBuffer, inputs: &DisplayInputs<'_>) -> Result<()> {
        if inputs.targets.visible.extent != self.view.extent {
            return Err(Error::invalid("display", "the targets' size differs from the view's"));
        }
        let (columns, rows, scale, highlight_row) = match inputs.panel {
            Some(panel) => {
                // SAFETY: the caller guarantees the previous submission finished.
                let (columns, rows) = unsafe { self.write_panel(panel) };
                let highlight = panel.highlight.map_or(u32::MAX, |row| row as u32);
                (columns as u32, rows as u32, panel.scale.max(1), highlight)
            }
            None => (0, 0, 1, u32::MAX),
        };
        let constants = DisplayConstants {
            view: inputs.view.shader_value(),
            distant_optical_depth: inputs.distant_optical_depth as u32,
            columns,
            rows,
            scale,
            highlight_row,
            pad: [0; 2],
        };
        record_fullscreen(
            &self.device,
            cmd,
            &self.pipeline,
            &[inputs.frame_set, self.bindings.set],
            bytemuck::bytes_of(&constants),
            FullscreenTarget { images: &[&self.view], clear: None, area: self.view.rect(), coverage: None },
        );
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn push_constants_match_display_frag() {
        assert_eq!(std::mem::offset_of!(DisplayConstants, scale), 16);
        assert_eq!(std::mem::size_of::<DisplayConstants>(), 32);
    }

    #[test]
    fn font_words_hold_the_glyph_rows_in_shader_order() {
        let words = font_words();
        assert_eq!(words.len(), 256);
        // 'A' (0x41): row 0 of the glyph is the low byte of its first word.
        let a = font8x8::legacy::BASIC_LEGACY[0x41];
        assert_eq!(words[0x41 * 2] & 0xff, a[0] as u32);
        assert_eq!(words[0x41 * 2 + 1] >> 24, a[7] as u32);
        assert!(a.iter().any(|row| *row != 0), "'A' has pixels");
    }

    #[test]
    fn panel_cells_are_row_major_and_clipped() {
        let panel =
            Panel { lines: vec!["ab".into(), "c\u{e9}".into(), String::new()], highlight: None, scale: 1 };
        let (columns, rows, cells) = panel_cells(&panel);
        assert_eq!((columns, rows), (3, 3), "the widest line is 3 bytes (é is two)");
        assert_eq!(&cells[..3], &[b'a' as u32, b'b' as u32, 0]);
        assert_eq!(&cells[3..6], &[b'c' as u32, b'?' as u32, b'?' as u32]);
        assert_eq!(&cells[6..], &[0, 0, 0]);
        let wide = Panel { lines: vec!["x".repeat(500); 100], highlight: None, scale: 1 };
        let (columns, rows, cells) = panel_cells(&wide);
        assert_eq!(
            (columns, rows, cells.len()),
            (PANEL_MAX_COLUMNS, PANEL_MAX_ROWS, PANEL_MAX_COLUMNS * PANEL_MAX_ROWS)
        );
    }

    #[test]
    fn view_names_round_trip() {
        for view in ViewBuffer::ALL {
            assert_eq!(ViewBuffer::from_name(view.name()), Some(view));
        }
        assert_eq!(ViewBuffer::from_name("nope"), None);
    }
}
