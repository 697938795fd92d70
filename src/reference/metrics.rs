//! Image metrics for `vkao compare`: how far one AO image is from another (usually a GPU render
//! from the CPU reference), over the pixels both cover.
//!
//! All sums run in f64. SSIM is Wang et al. 2004 on [0, 1] data with the paper's 11 × 11
//! Gaussian window (σ = 1.5), C1 = (0.01)², C2 = (0.03)². Its local statistics are taken only
//! over pixels inside the (eroded) mask, with the Gaussian weights renormalised, so neither
//! background nor pixels outside the image enter a window; the score is the mean over window
//! centres in the mask.

use crate::error::{Error, Result};
use crate::float_image::FloatImage;

/// Differences `a − b` over the compared pixels. Serialises as JSON for `--json`; an infinite
/// PSNR (identical images) becomes `null` there, as JSON has no infinity.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Metrics {
    /// Pixels compared (after erosion).
    pub pixels: usize,
    pub mae: f64,
    pub rmse: f64,
    /// Peak signal 1.0, in dB; infinite when the images are identical over the mask.
    pub psnr: f64,
    pub ssim: f64,
    pub max_abs: f64,
    /// Mean of `a − b`: positive when `a` is brighter (less occluded) than `b`.
    pub mean_signed: f64,
}

const SSIM_RADIUS: usize = 5;
const SSIM_SIGMA: f64 = 1.5;
const C1: f64 = 0.01 * 0.01;
const C2: f64 = 0.03 * 0.03;

/// Compares `a` with `b` over `mask` (all pixels if `None`) eroded by `erode` pixels.
pub fn compare(a: &FloatImage, b: &FloatImage, mask: Option<&[bool]>, erode: u32) -> Result<Metrics> {
    if (a.width, a.height) != (b.width, b.height) {
        return Err(Error::invalid(
            "images",
            format!("sizes differ: A is {}x{}, B is {}x{}", a.width, a.height, b.width, b.height),
        ));
    }
    let (width, height) = (a.width as usize, a.height as usize);
    let all;
    let mask = match mask {
        Some(mask) if mask.len() != width * height => {
            return Err(Error::invalid(
                "mask",
                format!("has {} pixels, the images {}x{} = {}", mask.len(), width, height, width * height),
            ));
        }
        Some(mask) => mask,
        None => {
            all = vec![true; width * height];
            &all
        }
    };
    let region = erode_mask(mask, a.width, a.height, erode);
    let pixels = region.iter().filter(|&&inside| inside).count();
    if pixels == 0 {
        let after = if erode > 0 { format!(" after eroding it by {erode} pixels") } else { String::new() };
        return Err(Error::invalid("mask", format!("no pixels left to compare{after}")));
    }
    if let Some(i) =
        (0..width * height).find(|&i| region[i] && !(a.pixels[i].is_finite() && b.pixels[i].is_finite()))
    {
        return Err(Error::invalid(
            "images",
            format!(
                "pixel ({}, {}) is not finite (A {}, B {})",
                i % width,
                i / width,
                a.pixels[i],
                b.pixels[i]
            ),
        ));
    }

    let (mut sum_abs, mut sum_sq, mut sum_signed, mut max_abs) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for i in (0..width * height).filter(|&i| region[i]) {
        let d = a.pixels[i] as f64 - b.pixels[i] as f64;
        sum_abs += d.abs();
        sum_sq += d * d;
        sum_signed += d;
        max_abs = max_abs.max(d.abs());
    }
    let n = pixels as f64;
    let mse = sum_sq / n;
    Ok(Metrics {
        pixels,
        mae: sum_abs / n,
        rmse: mse.sqrt(),
        psnr: if mse == 0.0 { f64::INFINITY } else { -10.0 * mse.log10() },
        ssim: ssim(a, b, &region),
        max_abs,
        mean_signed: sum_signed / n,
    })
}

/// Drops every pixel within `radius` (Chebyshev distance, i.e. a square neighbourhood) of an
/// unmasked pixel or of the image border. Silhouettes are where a rasteriser and a ray tracer
/// disagree most, so comparisons usually leave them out.
pub fn erode_mask(mask: &[bool], width: u32, height: u32, radius: u32) -> Vec<bool> {
    let (width, height, r) = (width as usize, height as usize, radius as usize);
    if r == 0 {
        return mask.to_vec();
    }
    // A square erosion is a row erosion followed by a column erosion; each is a window test on
    // prefix counts of unmasked pixels, so the cost does not grow with the radius.
    let erode_line = |get: &dyn Fn(usize) -> bool, len: usize, out: &mut dyn FnMut(usize, bool)| {
        let mut holes = vec![0usize; len + 1];
        for i in 0..len {
            holes[i + 1] = holes[i] + usize::from(!get(i));
        }
        for i in 0..len {
            let inside = i >= r && i + r < len && holes[i + r + 1] == holes[i - r];
            out(i, inside);
        }
    };
    let mut rows = vec![false; mask.len()];
    for y in 0..height {
        erode_line(&|x| mask[y * width + x], width, &mut |x, v| rows[y * width + x] = v);
    }
    let mut result = vec![false; mask.len()];
    for x in 0..width {
        erode_line(&|y| rows[y * width + x], height, &mut |y, v| result[y * width + x] = v);
    }
    result
}

/// Mean SSIM over the centres in `region`, with masked, renormalised Gaussian windows.
fn ssim(a: &FloatImage, b: &FloatImage, region: &[bool]) -> f64 {
    let (width, height) = (a.width as usize, a.height as usize);
    let kernel: Vec<f64> = (0..=2 * SSIM_RADIUS)
        .map(|i| {
            let x = i as f64 - SSIM_RADIUS as f64;
            (-x * x / (2.0 * SSIM_SIGMA * SSIM_SIGMA)).exp()
        })
        .collect();
    // Moments per pixel, zero outside the region: weight, x, y, x², y², xy.
    let mut moments = vec![[0.0f64; 6]; width * height];
    for (i, m) in moments.iter_mut().enumerate() {
        if region[i] {
            let (x, y) = (a.pixels[i] as f64, b.pixels[i] as f64);
            *m = [1.0, x, y, x * x, y * y, x * y];
        }
    }
    let blurred = blur(&blur(&moments, width, height, &kernel, true), width, height, &kernel, false);
    let mut total = 0.0;
    let mut centres = 0usize;
    for (s, _) in blurred.iter().zip(region).filter(|&(_, &inside)| inside) {
        let w = s[0];
        let (mx, my) = (s[1] / w, s[2] / w);
        let (vx, vy, cxy) = (s[3] / w - mx * mx, s[4] / w - my * my, s[5] / w - mx * my);
        let numerator = (2.0 * mx * my + C1) * (2.0 * cxy + C2);
        let denominator = (mx * mx + my * my + C1) * (vx + vy + C2);
        total += numerator / denominator;
        centres += 1;
    }
    total / centres as f64
}

/// One separable pass of the Gaussian over all six moments; taps outside the image are skipped
/// (they carry zero weight, like unmasked pixels).
fn blur(input: &[[f64; 6]], width: usize, height: usize, kernel: &[f64], horizontal: bool) -> Vec<[f64; 6]> {
    let r = kernel.len() / 2;
    let mut output = vec![[0.0f64; 6]; input.len()];
    for y in 0..height {
        for x in 0..width {
            let (pos, len) = if horizontal { (x, width) } else { (y, height) };
            let mut acc = [0.0f64; 6];
            for (k, &weight) in kernel.iter().enumerate() {
                let Some(p) = (pos + k).checked_sub(r).filter(|&p| p < len) else {
                    continue;
                };
                let source = if horizontal { &input[y * width + p] } else { &input[p * width + x] };
                for (a, s) in acc.iter_mut().zip(source) {
                    *a += weight * s;
                }
            }
            output[y * width + x] = acc;
        }
    }
    output
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp(width: u32, height: u32) -> FloatImage {
        let pixels = (0..width * height)
            .map(|i| ((i % width) as f32 / width as f32 + (i / width) as f32 * 0.01).min(1.0))
            .collect();
        FloatImage::new(width, height, pixels)
    }

    #[test]
    fn erosion_drops_the_border_and_the_neighbourhood_of_holes() {
        let all = vec![true; 64];
        let count = |m: &[bool]| m.iter().filter(|&&v| v).count();
        assert_eq!(count(&erode_mask(&all, 8, 8, 0)), 64);
        assert_eq!(count(&erode_mask(&all, 8, 8, 1)), 36);
        assert_eq!(count(&erode_mask(&all, 8, 8, 2)), 16);
        assert_eq!(count(&erode_mask(&all, 8, 8, 4)), 0);
        // One hole in the middle of a 9×9 mask, radius 1: the border ring and the 3×3 around the
        // hole go.
        let mut holed = vec![true; 81];
        holed[4 * 9 + 4] = false;
        let eroded = erode_mask(&holed, 9, 9, 1);
        assert_eq!(count(&eroded), 49 - 9);
        assert!(!eroded[3 * 9 + 3] && eroded[2 * 9 + 2] && !eroded[0]);
        // Non-square images keep rows and columns apart.
        let wide = erode_mask(&[true; 10 * 3], 10, 3, 1);
        assert_eq!(count(&wide), 8);
        assert!(wide[10 + 1..10 + 9].iter().all(|&v| v));
    }

    #[test]
    fn ssim_is_one_for_identical_images_and_drops_with_noise() {
        let a = ramp(20, 16);
        let m = compare(&a, &a, None, 0).unwrap();
        assert_eq!((m.mae, m.rmse, m.ssim, m.max_abs), (0.0, 0.0, 1.0, 0.0));
        assert_eq!(m.psnr, f64::INFINITY);
        let mut noisy = a.clone();
        for (i, p) in noisy.pixels.iter_mut().enumerate() {
            *p += if i % 3 == 0 { 0.2 } else { -0.1 };
        }
        let m = compare(&a, &noisy, None, 0).unwrap();
        assert!(m.ssim < 0.9 && m.ssim > 0.0, "{}", m.ssim);
    }

    #[test]
    fn ssim_ignores_pixels_outside_the_mask() {
        let a = ramp(16, 16);
        let mut b = a.clone();
        // Garbage in the unmasked top half must not reach any window.
        b.pixels[..128].fill(1e6);
        let mask: Vec<bool> = (0..256).map(|i| i >= 128).collect();
        let m = compare(&a, &b, Some(&mask), 0).unwrap();
        assert_eq!((m.pixels, m.ssim, m.mae), (128, 1.0, 0.0));
    }
}
