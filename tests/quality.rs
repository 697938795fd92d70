//! GPU output against the CPU ray-traced reference on scenes small enough for CI.
//! Bounds are measured on lavapipe and stated with each assertion.

mod common;

use glam::Vec3;
use vkao::params::AoParams;
use vkao::params::DistantAccumulation;
use vkao::passes::NdLayer;
use vkao::reference::{compare, render_reference, NormalMode, ReferenceGeometry, ReferenceSettings};
use vkao::renderer::Renderer;
use vkao::scene::camera::Camera;
use vkao::scene::{ground_plane, Scene, Sphere};

fn settings(rays: u32) -> ReferenceSettings {
    ReferenceSettings { rays, r_far: None, seed: 3, normals: NormalMode::Interpolated, progress: false }
}

#[test]
fn distant_pass_matches_the_reference_of_its_spheres() {
    if !common::gpu_available() {
        return;
    }
    // 200 spheres floating over a plane, separated enough that they rarely shadow each other.
    let scene = Scene {
        source: "plane".into(),
        objects: vec![ground_plane("ground", Vec3::ZERO, 12.0, 8, Vec3::splat(0.8))],
    };
    let mut state = 11u64;
    let spheres: Vec<Sphere> = (0..200)
        .map(|_| {
            let c = Vec3::new(
                (common::unit_random(&mut state) - 0.5) * 8.0,
                0.6 + common::unit_random(&mut state) * 1.5,
                (common::unit_random(&mut state) - 0.5) * 8.0,
            );
            Sphere::new(c, 0.08 + common::unit_random(&mut state) * 0.12)
        })
        .collect();
    let (w, h) = (80, 60);
    let camera =
        Camera::look_at(Vec3::new(0.0, 7.0, 7.0), Vec3::ZERO, Vec3::Y, 55.0, 0.5, 40.0, w, h).unwrap();
    // The exact sphere model: no §8 falloff (it deliberately subtracts up to ε per sphere).
    let params = AoParams {
        distant_near: 0.0,
        falloff: false,
        distant_accumulation: DistantAccumulation::Multiply,
        epsilon: 1.0 / 1024.0,
        ..AoParams::defaults_for(&scene)
    };
    let device = common::validated_device();
    let mut renderer = Renderer::new(&device, &scene, w, h, &params).unwrap();
    renderer.set_spheres(&spheres).unwrap();
    renderer.render(&camera).unwrap();
    let gpu = renderer.read_ao_distant().unwrap();
    let gpu_depth = renderer.read_nd_layer(NdLayer::Front).unwrap().depth;
    drop(renderer);
    common::assert_validation_clean(&device);

    let reference = render_reference(
        &ReferenceGeometry::Mixed { scene: &scene, spheres: &spheres },
        &camera,
        &settings(1024),
    )
    .unwrap();
    // Compare plane receivers only: where the reference's first hit is the plane the GPU drew
    // (the GPU does not rasterise the spheres here, only uses them as occluders).
    let mask: Vec<bool> = (0..(w * h) as usize)
        .map(|i| {
            reference.mask[i]
                && (reference.depth.pixels[i] - gpu_depth.pixels[i]).abs() < 1e-3 * gpu_depth.pixels[i]
        })
        .collect();
    let metrics = compare(&gpu, &reference.accessibility, Some(&mask), 0).unwrap();
    println!(
        "distant vs reference of its spheres: {} px, MAE {:.4}, max {:.4}, mean signed {:+.4}",
        metrics.pixels, metrics.mae, metrics.max_abs, metrics.mean_signed
    );
    assert!(metrics.pixels > 2000);
    // Measured: MAE 0.0065, max 0.036. What remains is Monte-Carlo noise of 1024 rays (σ ≤ 0.016 per pixel,
    // mean |noise| ~0.005), ε = 1/1024 truncation, and spheres shadowing each other, which the
    // multiplicative sum treats as independent.
    assert!(metrics.mae < 0.02, "MAE {}", metrics.mae);
}

/// One frame with the parameters `overrides` resolve to: its local and combined AO, and the
/// pixels the front layer covers; checks the validation layers stayed quiet.
fn render_frame(
    scene: &Scene,
    occluders: &vkao::scene::Occluders,
    camera: &Camera,
    overrides: &vkao::params::AoOverrides,
) -> (vkao::float_image::FloatImage, vkao::float_image::FloatImage, Vec<bool>) {
    let params = AoParams::resolve(overrides, scene, occluders).unwrap();
    let device = common::validated_device();
    let mut renderer = Renderer::new(&device, scene, camera.width, camera.height, &params).unwrap();
    renderer.set_occluders(&occluders.spheres, &occluders.facing, &occluders.patches).unwrap();
    renderer.render(camera).unwrap();
    let local = renderer.read_ao_local().unwrap();
    let combined = renderer.read_ao_combined().unwrap();
    let mask =
        renderer.read_nd_layer(NdLayer::Front).unwrap().depth.pixels.iter().map(|d| *d > 0.0).collect();
    drop(renderer);
    common::assert_validation_clean(&device);
    (local, combined, mask)
}

/// The combined AO of one frame with the default parameters, and the covered pixels.
fn combined_with_defaults(
    scene: &Scene,
    occluders: &vkao::scene::Occluders,
    camera: &Camera,
) -> (vkao::float_image::FloatImage, Vec<bool>) {
    let (_, combined, mask) = render_frame(scene, occluders, camera, &Default::default());
    (combined, mask)
}

#[test]
fn combined_ao_of_a_procedural_scene_tracks_the_reference() {
    if !common::gpu_available() {
        return;
    }
    let (scene, occluders) =
        vkao::scene::load_scene_with_occluders("sphere-on-plane", &Default::default()).unwrap();
    let (w, h) = (96, 72);
    let camera =
        Camera::look_at(Vec3::new(0.0, 3.0, 5.0), Vec3::new(0.0, 0.6, 0.0), Vec3::Y, 45.0, 0.1, 30.0, w, h)
            .unwrap();
    let (gpu, gpu_mask) = combined_with_defaults(&scene, &occluders, &camera);

    let reference = render_reference(&ReferenceGeometry::Mesh(&scene), &camera, &settings(256)).unwrap();
    let mask: Vec<bool> = gpu_mask.iter().zip(&reference.mask).map(|(a, b)| *a && *b).collect();
    let metrics = compare(&gpu, &reference.accessibility, Some(&mask), 1).unwrap();
    println!(
        "combined vs uncapped reference: MAE {:.4}, RMSE {:.4}, SSIM {:.3}",
        metrics.mae, metrics.rmse, metrics.ssim
    );
    // Measured with the defaults: MAE 0.034, SSIM 0.93 (0.098 / 0.74 before surfels and
    // without the near split). Deterministic; the bound leaves about 40% headroom.
    assert!(metrics.mae < 0.05, "MAE {}", metrics.mae);
}

/// The built-in molecule's combined AO against the reference of its exact atoms: its pockets,
/// a few pixels wide between atoms, stay as dark as the atoms make them. Guards the atoms'
/// mesh (drawn with each atom's surface area, not inside it) and the denoise narrowed to the
/// disc (a filter of the full width spreads the bright atoms over the pockets).
#[test]
fn combined_ao_of_a_molecule_keeps_its_pockets() {
    if !common::gpu_available() {
        return;
    }
    let (scene, occluders) = vkao::scene::load_scene_with_occluders("globule", &Default::default()).unwrap();
    let camera = molecule_camera(&scene);
    let (gpu, gpu_mask) = combined_with_defaults(&scene, &occluders, &camera);

    let reference =
        render_reference(&ReferenceGeometry::Spheres(&occluders.spheres), &camera, &settings(256)).unwrap();
    let mask: Vec<bool> = gpu_mask.iter().zip(&reference.mask).map(|(a, b)| *a && *b).collect();
    let metrics = compare(&gpu, &reference.accessibility, Some(&mask), 2).unwrap();
    println!(
        "molecule combined vs its atoms' reference: MAE {:.4}, RMSE {:.4}, SSIM {:.3}, bias {:+.4}",
        metrics.mae, metrics.rmse, metrics.ssim, metrics.mean_signed
    );
    // Measured on lavapipe: MAE 0.0213 (SSIM 0.965); 0.036 with the atoms' vertices on their
    // spheres, 0.038 with the full-width denoise. Deterministic.
    assert!(metrics.mae < 0.024, "MAE {}", metrics.mae);
}

/// The built-in molecule's local term (alone, as `--passes local` computes it) against the
/// reference of its exact atoms capped at r_far: the denoise narrows to the disc, a dozen
/// pixels here, so the atoms' shading and the pockets between them are not blurred together,
/// and the taps see the atoms hidden behind the front ones (the peeled layers).
#[test]
fn local_ao_of_a_molecule_keeps_its_atoms_apart() {
    if !common::gpu_available() {
        return;
    }
    let (scene, occluders) = vkao::scene::load_scene_with_occluders("globule", &Default::default()).unwrap();
    let camera = molecule_camera(&scene);
    let local_only = vkao::params::AoOverrides {
        terms: Some(vkao::params::AoTerms { local: true, distant: false }),
        ..Default::default()
    };
    let (gpu, _, gpu_mask) = render_frame(&scene, &occluders, &camera, &local_only);
    let r_far = AoParams::resolve(&local_only, &scene, &occluders).unwrap().r_far;

    let capped = ReferenceSettings { r_far: Some(r_far), ..settings(256) };
    let reference =
        render_reference(&ReferenceGeometry::Spheres(&occluders.spheres), &camera, &capped).unwrap();
    let mask: Vec<bool> = gpu_mask.iter().zip(&reference.mask).map(|(a, b)| *a && *b).collect();
    let metrics = compare(&gpu, &reference.accessibility, Some(&mask), 2).unwrap();
    println!(
        "molecule local vs its atoms' capped reference: MAE {:.4}, RMSE {:.4}, SSIM {:.3}, bias {:+.4}",
        metrics.mae, metrics.rmse, metrics.ssim, metrics.mean_signed
    );
    // Measured on lavapipe: MAE 0.0339 (SSIM 0.908); 0.0415 (SSIM 0.861) without the peeled
    // layers (`--gtao-peel off`: the atoms hidden behind the front ones are missed), 0.052 with
    // the full-width denoise, 0.052 with the atoms' vertices on their spheres. Deterministic.
    assert!(metrics.mae < 0.037, "MAE {}", metrics.mae);
}

/// A 160×120 view of the whole molecule from above and to the side.
fn molecule_camera(scene: &Scene) -> Camera {
    let bounds = scene.bounds();
    let centre = 0.5 * (bounds.min + bounds.max);
    let eye = centre + Vec3::new(0.6, 0.45, 1.0).normalize() * (1.1 * bounds.diagonal());
    Camera::look_at(eye, centre, Vec3::Y, 45.0, 0.1, 4.0 * bounds.diagonal(), 160, 120).unwrap()
}
