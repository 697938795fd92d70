//! Ray-traced ambient occlusion: the CPU ground truth behind `vkao reference`.
//!
//! One primary ray per pixel centre, built from the camera's own view and projection matrices so
//! the visible surface is the one the GPU rasterises (clipped to the same near and far planes).
//! At the hit, `rays` cosine-weighted, stratified hemisphere rays test binary visibility up to
//! `r_far`; accessibility is the fraction that escape (paper eq. 1 with cosine-weighted
//! sampling, whose estimator of `(1/π)∫ V(ω) max(n·ω, 0) dω` is exactly that fraction).
//!
//! Choices, and why:
//! - The normal is flipped to the viewer's side: the geometric normal if it faces away from the
//!   primary ray, and the shading normal to the geometric normal's side. (Testing the shading
//!   normal against the view ray instead would flip it wrongly at silhouettes, where an
//!   interpolated normal legitimately leans slightly away from the viewer.)
//! - Ray origins are offset along the viewer-side geometric normal by [`ReferenceImage::ray_offset`]:
//!   `1e-4` of the scene's bounding-box diagonal, or 32 float ulps of its largest coordinate
//!   if that is larger, so scenes far from the origin do not self-intersect.
//! - With interpolated normals, a hemisphere direction can point below the geometric surface.
//!   Such rays are not traced and count as **unoccluded**. Traced, they would hit the surface
//!   they start on, so every tessellated convex surface would be darkened in proportion to how
//!   far its vertex normals lean from its facets: a tessellation artefact, not occlusion of the
//!   smooth surface the normals describe. With this rule a flat plane, and any convex mesh, is
//!   exactly 1.0, as it is with geometric normals (which never produce such rays).
//! - Each pixel seeds its own generator from `(seed, pixel index)`: images are bit-identical for
//!   a seed whatever the thread count.

use std::time::Instant;

use glam::{Mat4, Vec3};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

use super::bvh::Ray;
use super::sampling::{cosine_hemisphere, tangent_frame, Rng, Strata};
use super::tracer::{ReferenceGeometry, Tracer};
use crate::error::{Error, Result};
use crate::float_image::FloatImage;
use crate::scene::camera::Camera;

/// Most hemisphere rays per pixel accepted: the standard error is already below 5e-4 there,
/// and a typo with more zeros would run for days.
pub const MAX_RAYS: u32 = 1_000_000;

/// Which normal the hemisphere is built around.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum NormalMode {
    /// The face normal (the radial normal for spheres).
    Geometric,
    /// Interpolated vertex normals, as the GPU's ND buffer stores them.
    #[default]
    Interpolated,
}

impl NormalMode {
    pub fn as_str(self) -> &'static str {
        match self {
            NormalMode::Geometric => "geometric",
            NormalMode::Interpolated => "interpolated",
        }
    }
}

impl std::str::FromStr for NormalMode {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self> {
        match s {
            "geometric" => Ok(NormalMode::Geometric),
            "interpolated" => Ok(NormalMode::Interpolated),
            other => Err(Error::invalid("normals", format!("{other:?}: expected geometric or interpolated"))),
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct ReferenceSettings {
    /// Hemisphere rays per pixel, 1..=[`MAX_RAYS`].
    pub rays: u32,
    /// Occluders farther than this (world units) are ignored; `None`: no cap.
    pub r_far: Option<f32>,
    pub seed: u64,
    pub normals: NormalMode,
    /// Draw a progress bar with ETA on stderr.
    pub progress: bool,
}

impl Default for ReferenceSettings {
    fn default() -> Self {
        ReferenceSettings { rays: 256, r_far: None, seed: 0, normals: NormalMode::default(), progress: false }
    }
}

impl ReferenceSettings {
    pub fn validate(&self) -> Result<()> {
        if !(1..=MAX_RAYS).contains(&self.rays) {
            return Err(Error::invalid("--rays", format!("{}: must be 1..={MAX_RAYS}", self.rays)));
        }
        if let Some(r) = self.r_far {
            if !(r.is_finite() && r > 0.0) {
                return Err(Error::invalid("--r-far", format!("{r}: must be finite and > 0")));
            }
        }
        Ok(())
    }
}

/// The reference AO of one view. Row 0 is the top of the image.
#[derive(Clone, Debug)]
pub struct ReferenceImage {
    pub width: u32,
    pub height: u32,
    /// Accessibility in [0, 1]; 1 in the background.
    pub accessibility: FloatImage,
    /// True where the primary ray hit a surface.
    pub mask: Vec<bool>,
    /// Linear view depth (distance along −Z in view space) of the hit; 0 in the background.
    pub depth: FloatImage,
    /// Distance by which hemisphere rays start off the surface, world units.
    pub ray_offset: f32,
    /// Wall-clock time of the render, BVH build included.
    pub seconds: f64,
}

/// Ray-traces the reference AO of `geometry` seen by `camera`.
pub fn render_reference(
    geometry: &ReferenceGeometry,
    camera: &Camera,
    settings: &ReferenceSettings,
) -> Result<ReferenceImage> {
    settings.validate()?;
    let start = Instant::now();
    let tracer = Tracer::new(geometry)?;
    let bounds = tracer.bounds();
    let largest_coordinate = bounds.min.abs().max(bounds.max.abs()).max_element();
    let ray_offset = (1e-4 * bounds.diagonal()).max(32.0 * f32::EPSILON * largest_coordinate);
    let inverse_view = camera.view.inverse();
    let context = PixelContext {
        tracer: &tracer,
        camera,
        inverse_view,
        eye: inverse_view.transform_point3(Vec3::ZERO),
        settings,
        strata: Strata::new(settings.rays),
        ray_offset,
        cap: settings.r_far.unwrap_or(f32::INFINITY),
    };

    let progress = progress_bar(settings.progress, camera.height);
    let rows: Vec<Vec<Pixel>> = (0..camera.height)
        .into_par_iter()
        .map(|row| {
            let pixels = (0..camera.width).map(|col| context.pixel(col, row)).collect();
            progress.inc(1);
            pixels
        })
        .collect();
    progress.finish();

    let count = camera.width as usize * camera.height as usize;
    let (mut accessibility, mut depth, mut mask) =
        (Vec::with_capacity(count), Vec::with_capacity(count), Vec::with_capacity(count));
    for pixel in rows.into_iter().flatten() {
        accessibility.push(pixel.accessibility);
        depth.push(pixel.depth);
        mask.push(pixel.hit);
    }
    Ok(ReferenceImage {
        width: camera.width,
        height: camera.height,
        accessibility: FloatImage::new(camera.width, camera.height, accessibility),
        mask,
        depth: FloatImage::new(camera.width, camera.height, depth),
        ray_offset,
        seconds: start.elapsed().as_secs_f64(),
    })
}

fn progress_bar(visible: bool, rows: u32) -> ProgressBar {
    if !visible {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(rows as u64);
    let template = "reference AO {bar:40} {pos}/{len} rows  {elapsed_precise} elapsed, ETA {eta_precise}";
    if let Ok(style) = ProgressStyle::with_template(template) {
        bar.set_style(style);
    }
    bar
}

struct Pixel {
    accessibility: f32,
    depth: f32,
    hit: bool,
}

/// Everything a pixel needs, shared read-only by all threads.
struct PixelContext<'a> {
    tracer: &'a Tracer,
    camera: &'a Camera,
    inverse_view: Mat4,
    eye: Vec3,
    settings: &'a ReferenceSettings,
    strata: Strata,
    ray_offset: f32,
    cap: f32,
}

impl PixelContext<'_> {
    fn pixel(&self, col: u32, row: u32) -> Pixel {
        const BACKGROUND: Pixel = Pixel { accessibility: 1.0, depth: 0.0, hit: false };
        // The view-space point at linear depth 1 through the pixel centre: a direction whose
        // parameter is the linear depth, so the near and far planes bound it directly.
        let through_centre = self.camera.unproject(col as f32, row as f32, 1.0);
        let direction = self.inverse_view.transform_vector3(through_centre);
        let length = direction.length();
        if !(length.is_finite() && length > 0.0) {
            return BACKGROUND;
        }
        let primary = Ray::new(self.eye, direction / length);
        let Some(hit) =
            self.tracer.closest_hit(&primary, self.camera.near * length, self.camera.far * length)
        else {
            return BACKGROUND;
        };

        let geometric = if hit.geometric_normal.dot(primary.direction) > 0.0 {
            -hit.geometric_normal
        } else {
            hit.geometric_normal
        };
        let normal = match self.settings.normals {
            NormalMode::Geometric => geometric,
            NormalMode::Interpolated if hit.shading_normal.dot(geometric) < 0.0 => -hit.shading_normal,
            NormalMode::Interpolated => hit.shading_normal,
        };
        let (tangent, bitangent) = tangent_frame(normal);
        let origin = hit.point + self.ray_offset * geometric;
        let index = row as u64 * self.camera.width as u64 + col as u64;
        let mut rng = Rng::for_pixel(self.settings.seed, index);
        let mut open = 0u32;
        for i in 0..self.settings.rays {
            let (u, v) = self.strata.point(i, &mut rng);
            let local = cosine_hemisphere(u, v);
            let direction = (local.x * tangent + local.y * bitangent + local.z * normal).normalize_or_zero();
            // Below the geometric surface: unoccluded by convention (see the module notes).
            if direction.dot(geometric) <= 0.0
                || !self.tracer.occluded(&Ray::new(origin, direction), self.cap)
            {
                open += 1;
            }
        }
        Pixel {
            accessibility: open as f32 / self.settings.rays as f32,
            depth: -self.camera.view.transform_point3(hit.point).z,
            hit: true,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_are_validated() {
        let ok = ReferenceSettings::default();
        assert!(ok.validate().is_ok());
        for bad in [
            ReferenceSettings { rays: 0, ..ok.clone() },
            ReferenceSettings { rays: MAX_RAYS + 1, ..ok.clone() },
            ReferenceSettings { r_far: Some(0.0), ..ok.clone() },
            ReferenceSettings { r_far: Some(-1.0), ..ok.clone() },
            ReferenceSettings { r_far: Some(f32::NAN), ..ok.clone() },
            ReferenceSettings { r_far: Some(f32::INFINITY), ..ok.clone() },
        ] {
            assert!(matches!(bad.validate(), Err(Error::InvalidParameter { .. })), "{bad:?}");
        }
    }

    #[test]
    fn normal_mode_parses_and_prints() {
        for mode in [NormalMode::Geometric, NormalMode::Interpolated] {
            assert_eq!(mode.as_str().parse::<NormalMode>().unwrap(), mode);
        }
        assert!("smooth".parse::<NormalMode>().is_err());
        assert_eq!(NormalMode::default(), NormalMode::Interpolated);
    }
}
