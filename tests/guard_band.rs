//! The guard band (`--guard-band`): the ND-buffer covers a frame wider than the picture, so
//! occluders just outside the picture still occlude it, and every later pass shades and every
//! output holds the picture only.

mod common;

use glam::Vec3;
use vkao::float_image::FloatImage;
use vkao::params::{guard_band_pixels, AoParams, DistantResolution, LocalMethod};
use vkao::reference::{render_reference, ReferenceGeometry, ReferenceSettings};
use vkao::renderer::{FrameImages, Renderer, TargetSet};
use vkao::scene::camera::Camera;
use vkao::scene::{load_scene_with_occluders, OccluderArgs, Occluders, Scene};

const W: u32 = 160;
const H: u32 = 120;
const R_FAR: f32 = 1.0;

/// The plane beside the sphere of `sphere-on-plane`: most of the sphere is beyond the picture's
/// left edge, its contact shadow reaches into the picture.
fn scene_and_camera() -> (Scene, Occluders, Camera) {
    let (scene, occluders) = load_scene_with_occluders("sphere-on-plane", &OccluderArgs::default()).unwrap();
    let camera =
        Camera::look_at(Vec3::new(2.6, 1.2, 3.2), Vec3::new(2.6, 0.2, 0.0), Vec3::Y, 45.0, 0.1, 20.0, W, H)
            .unwrap();
    (scene, occluders, camera)
}

fn params(scene: &Scene, occluders: &Occluders, local: LocalMethod, guard_band: f32) -> AoParams {
    let defaults = AoParams::resolve(&Default::default(), scene, occluders).unwrap();
    AoParams {
        r_far: R_FAR,
        local_method: local,
        denoise: false,
        distant_resolution: DistantResolution::Full,
        guard_band,
        ..defaults
    }
}

fn render(scene: &Scene, occluders: &Occluders, camera: &Camera, params: &AoParams) -> FrameImages {
    let device = common::validated_device();
    let mut renderer = Renderer::new(&device, scene, camera.width, camera.height, params).unwrap();
    renderer.set_occluders(&occluders.spheres, &occluders.facing, &occluders.patches).unwrap();
    renderer.render(camera).unwrap();
    let frame = renderer.read_back(TargetSet::OUTPUTS).unwrap();
    drop(renderer);
    common::assert_validation_clean(&device);
    frame
}

fn crop(image: &FloatImage, border: u32) -> Vec<f32> {
    let mut out = Vec::new();
    for y in border..image.height - border {
        for x in border..image.width - border {
            out.push(image.at(x, y));
        }
    }
    out
}

/// A picture with a guard band is the middle of the wider frame rendered without one, bit for
/// bit: same rays, same taps, same per-pixel noise, same distant receivers.
#[test]
fn a_guard_band_renders_the_middle_of_the_wider_frame() {
    if !common::gpu_available() {
        return;
    }
    let (scene, occluders, camera) = scene_and_camera();
    for local in [LocalMethod::Paper, LocalMethod::Gtao] {
        let band = params(&scene, &occluders, local, 0.25);
        let border = guard_band_pixels(band.guard_band, H);
        assert_eq!(border, 32, "a quarter of 120 px, rounded up to a multiple of 8");
        let picture = render(&scene, &occluders, &camera, &band);
        let wide_camera = camera.with_border(border);
        let wide = render(&scene, &occluders, &wide_camera, &AoParams { guard_band: 0.0, ..band.clone() });
        let picture_local = picture.ao_local.as_ref().unwrap();
        assert_eq!((picture_local.width, picture_local.height), (W, H), "the outputs are the picture");
        let pairs = [
            ("ao_local", picture.ao_local.as_ref(), wide.ao_local.as_ref()),
            ("ao_distant", picture.ao_distant.as_ref(), wide.ao_distant.as_ref()),
            ("ao_combined", picture.ao_combined.as_ref(), wide.ao_combined.as_ref()),
            ("depth", picture.nd_front.as_ref().map(|l| &l.depth), wide.nd_front.as_ref().map(|l| &l.depth)),
        ];
        for (name, a, b) in pairs {
            let (a, b) = (a.unwrap(), b.unwrap());
            let b = crop(b, border);
            let worst = a.pixels.iter().zip(&b).map(|(x, y)| (x - y).abs()).fold(0.0f32, f32::max);
            assert!(worst <= 1e-6, "{local:?} {name}: differs from the wider frame's middle by {worst}");
        }
    }
}

/// Beside an occluder just outside the picture, the local term with a guard band follows the
/// ray-traced reference; without one the occluder is missing and the plane is too open.
#[test]
fn occluders_beyond_the_edge_occlude_with_a_guard_band() {
    if !common::gpu_available() {
        return;
    }
    let (scene, occluders, camera) = scene_and_camera();
    let reference = render_reference(
        &ReferenceGeometry::Mesh(&scene),
        &camera,
        &ReferenceSettings { rays: 256, r_far: Some(R_FAR), ..ReferenceSettings::default() },
    )
    .unwrap();
    // The picture's left quarter, where the sphere's contact shadow lies.
    let edge_error = |ao: &FloatImage| -> (f32, f32) {
        let (mut error, mut bias, mut n) = (0.0, 0.0, 0);
        for y in 0..H {
            for x in 0..W / 4 {
                let i = (y * W + x) as usize;
                if reference.mask[i] {
                    let d = ao.pixels[i] - reference.accessibility.pixels[i];
                    error += d.abs();
                    bias += d;
                    n += 1;
                }
            }
        }
        assert!(n > 1000, "the plane fills the picture ({n} pixels)");
        (error / n as f32, bias / n as f32)
    };
    let occluded = reference.accessibility.pixels[(H * 9 / 20 * W) as usize];
    assert!(occluded < 0.85, "the reference sees the sphere at the left edge ({occluded})");
    for local in [LocalMethod::Paper, LocalMethod::Gtao] {
        let local_term = |guard_band| {
            // Denoised, as by default: the comparison is of the terms, not of their noise.
            let params = AoParams { denoise: true, ..params(&scene, &occluders, local, guard_band) };
            let frame = render(&scene, &occluders, &camera, &params);
            frame.ao_local.unwrap()
        };
        let without = edge_error(&local_term(0.0));
        let with = edge_error(&local_term(0.25));
        println!("{local:?}: left quarter MAE / bias without a band {without:?}, with 0.25 {with:?}");
        assert!(without.1 > 0.03, "{local:?}: without a band the plane is too open (bias {})", without.1);
        assert!(with.0 < 0.6 * without.0, "{local:?}: the band cuts the error ({with:?} vs {without:?})");
        assert!(
            with.1.abs() < 0.5 * without.1,
            "{local:?}: the band cuts the bias ({with:?} vs {without:?})"
        );
    }
}
