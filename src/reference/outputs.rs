//! Files of `vkao reference`: the same names and formats as `vkao render` writes for its AO, so
//! `vkao compare` takes either. frame.json is written by the caller, which knows the scene.

use std::path::{Path, PathBuf};

use super::raytrace::ReferenceImage;
use crate::error::{Error, Result};
use crate::output::images::{write_exr, write_png16, write_png8_grey};

/// Writes into `out_dir` (created if missing) and returns the paths written:
/// `ao.exr` (float32 accessibility, 1 in the background), `depth.exr` (linear view depth,
/// 0 in the background), `mask.png` (255 where a surface was hit) and `ao.png` (16-bit preview).
pub fn write_reference_outputs(image: &ReferenceImage, out_dir: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(out_dir).map_err(|source| Error::Io { path: out_dir.to_path_buf(), source })?;
    let ao = out_dir.join("ao.exr");
    write_exr(&ao, &image.accessibility)?;
    let depth = out_dir.join("depth.exr");
    write_exr(&depth, &image.depth)?;
    let mask = out_dir.join("mask.png");
    let mask_bytes = image.mask.iter().map(|&hit| if hit { 255 } else { 0 }).collect();
    write_png8_grey(&mask, image.width, image.height, mask_bytes)?;
    let preview = out_dir.join("ao.png");
    write_png16(&preview, &image.accessibility, 0.0, 1.0)?;
    Ok(vec![ao, depth, mask, preview])
}
