//! File side of `vkao compare`: reading the EXRs and mask PNGs, and the signed false-colour
//! error image that shows *where* two AO images disagree (the metrics only say how much).

use std::path::Path;

use super::metrics::{compare, Metrics};
use crate::error::{Error, Result};
use crate::output::images::{read_exr, write_png8_rgb, FloatImage};

/// Error that saturates the colours of [`compare_files`]' error image: an accessibility
/// difference of 0.25 is fully red or blue.
pub const DIFF_SCALE: f32 = 0.25;

/// Background (outside the mask) in the error image: mid grey, distinct from white (no error).
const BACKGROUND: [u8; 3] = [128, 128, 128];
/// Non-finite values inside the mask: black, so they are never mistaken for agreement.
const NOT_FINITE: [u8; 3] = [0, 0, 0];

/// A mask image: true where a surface was hit.
#[derive(Clone, Debug, PartialEq)]
pub struct Mask {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<bool>,
}

/// Reads a mask PNG (any bit depth or colour type); a pixel is inside when its grey value is
/// above half (> 127 for 8-bit masks as `vkao` writes them).
pub fn read_mask_png(path: &Path) -> Result<Mask> {
    let io_error = |source| Error::Io { path: path.to_path_buf(), source };
    let image = image::ImageReader::open(path)
        .map_err(io_error)?
        .with_guessed_format()
        .map_err(io_error)?
        .decode()
        .map_err(|e| Error::Image {
            path: path.to_path_buf(),
            message: format!("not a readable mask image: {e}"),
        })?
        .to_luma8();
    let (width, height) = image.dimensions();
    Ok(Mask { width, height, pixels: image.into_raw().into_iter().map(|v| v > 127).collect() })
}

/// Writes `a − b` as an 8-bit RGB PNG: white where they agree, towards red where `a > b` and
/// towards blue where `a < b`, saturating at `|a − b| = scale`; grey outside `mask`.
pub fn write_error_image(
    a: &FloatImage,
    b: &FloatImage,
    mask: Option<&[bool]>,
    path: &Path,
    scale: f32,
) -> Result<()> {
    if (a.width, a.height) != (b.width, b.height) {
        return Err(Error::invalid(
            "images",
            format!("sizes differ: A is {}x{}, B is {}x{}", a.width, a.height, b.width, b.height),
        ));
    }
    if !(scale.is_finite() && scale > 0.0) {
        return Err(Error::invalid("diff scale", format!("{scale}: must be finite and > 0")));
    }
    if let Some(mask) = mask.filter(|m| m.len() != a.pixels.len()) {
        return Err(Error::invalid(
            "mask",
            format!("has {} pixels, the images {}", mask.len(), a.pixels.len()),
        ));
    }
    let inside = |i: usize| mask.map_or(true, |m| m[i]);
    let mut rgb = Vec::with_capacity(3 * a.pixels.len());
    for (i, (&x, &y)) in a.pixels.iter().zip(&b.pixels).enumerate() {
        let colour = if !inside(i) {
            BACKGROUND
        } else if !(x.is_finite() && y.is_finite()) {
            NOT_FINITE
        } else {
            let e = ((x - y) / scale).clamp(-1.0, 1.0);
            let fade = (255.0 * (1.0 - e.abs())).round() as u8;
            if e >= 0.0 {
                [255, fade, fade]
            } else {
                [fade, fade, 255]
            }
        };
        rgb.extend(colour);
    }
    write_png8_rgb(path, a.width, a.height, rgb)
}

/// `vkao compare`: metrics of EXR `a` against EXR `b` over the intersection of the masks given,
/// eroded by `erode` pixels; with `diff`, also writes the error image ([`DIFF_SCALE`]) over the
/// un-eroded masks, so the silhouettes that erosion leaves out remain visible there.
pub fn compare_files(
    a: &Path,
    b: &Path,
    mask_a: Option<&Path>,
    mask_b: Option<&Path>,
    erode: u32,
    diff: Option<&Path>,
) -> Result<Metrics> {
    let image_a = read_float_image(a)?;
    let image_b = read_float_image(b)?;
    if (image_a.width, image_a.height) != (image_b.width, image_b.height) {
        return Err(Error::invalid(
            "images",
            format!(
                "{} is {}x{} but {} is {}x{}",
                a.display(),
                image_a.width,
                image_a.height,
                b.display(),
                image_b.width,
                image_b.height
            ),
        ));
    }
    let mut mask: Option<Vec<bool>> = None;
    for path in [mask_a, mask_b].into_iter().flatten() {
        let m = read_mask_png(path)?;
        if (m.width, m.height) != (image_a.width, image_a.height) {
            return Err(Error::invalid(
                "mask",
                format!(
                    "{} is {}x{} but the images are {}x{}",
                    path.display(),
                    m.width,
                    m.height,
                    image_a.width,
                    image_a.height
                ),
            ));
        }
        mask = Some(match mask {
            Some(previous) => previous.iter().zip(&m.pixels).map(|(&p, &q)| p && q).collect(),
            None => m.pixels,
        });
    }
    let metrics = compare(&image_a, &image_b, mask.as_deref(), erode)?;
    if let Some(diff) = diff {
        write_error_image(&image_a, &image_b, mask.as_deref(), diff, DIFF_SCALE)?;
    }
    Ok(metrics)
}

/// [`read_exr`], but a missing or unreadable file is reported as the I/O error it is.
fn read_float_image(path: &Path) -> Result<FloatImage> {
    std::fs::File::open(path).map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
    read_exr(path)
}
