//! Image files: single-channel float32 EXR for values, 8/16-bit PNG for previews and masks.

use std::path::Path;

use super::write_atomically;
use crate::error::{Error, Result};
pub use crate::float_image::FloatImage;

fn image_error(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Image { path: path.to_path_buf(), message: format!("could not write image: {e}") }
}

fn read_error(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Image { path: path.to_path_buf(), message: format!("could not read image: {e}") }
}

/// Single-channel ("Y") float32 EXR, lossless.
pub fn write_exr(path: &Path, image: &FloatImage) -> Result<()> {
    use exr::prelude::*;
    write_atomically(path, |tmp| {
        let channel = AnyChannel::new("Y", FlatSamples::F32(image.pixels.clone()));
        let layer = Layer::new(
            (image.width as usize, image.height as usize),
            LayerAttributes::default(),
            // Blocks in increasing order: the default leaves them in the order parallel
            // compression finishes them, so the same pixels gave different file bytes.
            Encoding { line_order: LineOrder::Increasing, ..Encoding::FAST_LOSSLESS },
            AnyChannels::sort(SmallVec::from_vec(vec![channel])),
        );
        exr::image::Image::from_layer(layer).write().to_file(tmp).map_err(|e| image_error(path, e))
    })
}

/// Reads the first channel of the first layer of an EXR file as float32.
pub fn read_exr(path: &Path) -> Result<FloatImage> {
    use exr::prelude::*;
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_file(path)
        .map_err(|e| read_error(path, e))?;
    let layer = image.layer_data;
    let size = layer.size;
    let channel = layer.channel_data.list.first().ok_or_else(|| read_error(path, "no channels"))?;
    let pixels: Vec<f32> = channel.sample_data.values_as_f32().collect();
    Ok(FloatImage::new(size.0 as u32, size.1 as u32, pixels))
}

/// 16-bit grey PNG of `values` mapped from `[lo, hi]` (clamped).
pub fn write_png16(path: &Path, image: &FloatImage, lo: f32, hi: f32) -> Result<()> {
    let scale = if hi > lo { 1.0 / (hi - lo) } else { 0.0 };
    let data: Vec<u16> =
        image.pixels.iter().map(|&v| (((v - lo) * scale).clamp(0.0, 1.0) * 65535.0).round() as u16).collect();
    let buffer = image::ImageBuffer::<image::Luma<u16>, _>::from_raw(image.width, image.height, data)
        .ok_or_else(|| image_error(path, "size mismatch"))?;
    write_atomically(path, |tmp| {
        buffer.save_with_format(tmp, image::ImageFormat::Png).map_err(|e| image_error(path, e))
    })
}

/// 8-bit grey PNG (masks).
pub fn write_png8_grey(path: &Path, width: u32, height: u32, data: Vec<u8>) -> Result<()> {
    let buffer =
        image::GrayImage::from_raw(width, height, data).ok_or_else(|| image_error(path, "size mismatch"))?;
    write_atomically(path, |tmp| {
        buffer.save_with_format(tmp, image::ImageFormat::Png).map_err(|e| image_error(path, e))
    })
}

/// 8-bit RGB PNG.
pub fn write_png8_rgb(path: &Path, width: u32, height: u32, data: Vec<u8>) -> Result<()> {
    let buffer =
        image::RgbImage::from_raw(width, height, data).ok_or_else(|| image_error(path, "size mismatch"))?;
    write_atomically(path, |tmp| {
        buffer.save_with_format(tmp, image::ImageFormat::Png).map_err(|e| image_error(path, e))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exr_round_trips_exactly() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.exr");
        let image = FloatImage::new(3, 2, vec![0.0, 0.25, 1.0, -2.5, 1e-7, 12345.678]);
        write_exr(&path, &image).unwrap();
        assert_eq!(read_exr(&path).unwrap(), image);
        // No temporary file is left behind.
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}
