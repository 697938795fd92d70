//! Distant-occluder pass (paper §5): analytic sphere occlusion, and scatter (billboards through
//! the rasteriser) against gather (every sphere at every pixel) on a cloud that includes spheres
//! containing the camera and spheres crossing the near plane.

mod common;

use glam::Vec3;
use vkao::float_image::FloatImage;
use vkao::params::AoParams;
use vkao::params::DistantMode;
use vkao::renderer::Renderer;
use vkao::scene::camera::Camera;
use vkao::scene::{ground_plane, Scene, Sphere};

fn plane_scene(half_extent: f32) -> Scene {
    Scene {
        source: "plane".into(),
        objects: vec![ground_plane("ground", Vec3::ZERO, half_extent, 8, Vec3::splat(0.8))],
    }
}

/// Raw summed occlusion of the distant pass.
fn distant_occlusion(
    scene: &Scene,
    spheres: &[Sphere],
    camera: &Camera,
    params: &AoParams,
    modes: &[DistantMode],
) -> Vec<FloatImage> {
    let device = common::validated_device();
    let mut renderer = Renderer::new(&device, scene, camera.width, camera.height, params).unwrap();
    renderer.set_spheres(spheres).unwrap();
    let images = modes
        .iter()
        .map(|&distant| {
            renderer.set_params(&AoParams { distant, ..params.clone() }).unwrap();
            renderer.render(camera).unwrap();
            renderer.read_distant_occlusion().unwrap()
        })
        .collect();
    drop(renderer);
    common::assert_validation_clean(&device);
    images
}

#[test]
fn one_sphere_over_a_plane_matches_the_closed_form() {
    if !common::gpu_available() {
        return;
    }
    let scene = plane_scene(20.0);
    let (r, h) = (0.5f32, 2.0f32);
    let spheres = [Sphere::new(Vec3::new(0.0, h, 0.0), r)];
    // Straight down from above the sphere would hide the point under it: look from the side, low.
    let camera = Camera::look_at(
        Vec3::new(0.0, 1.2, 6.0),
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::Y,
        60.0,
        0.1,
        50.0,
        160,
        120,
    )
    .unwrap();
    // A tiny ε so the sphere of influence does not cut the comparison short.
    // The paper's plain sum with every sphere kept, so the accumulator is the occlusion itself.
    let params = AoParams {
        epsilon: 1e-6,
        distant_near: 0.0,
        distant_accumulation: vkao::params::DistantAccumulation::Add,
        ..AoParams::defaults_for(&scene)
    };
    let occlusion = &distant_occlusion(&scene, &spheres, &camera, &params, &[DistantMode::Scatter])[0];

    let (col, row, _) = camera.project(Vec3::ZERO);
    let under = occlusion.at(col as u32, row as u32);
    // The pixel centre is within half a pixel of the origin: its receiver point is a little off
    // centre; evaluate the closed form there.
    let expected_centre = (r / h).powi(2);
    println!("under the centre: {under:.6}, (r/h)^2 = {expected_centre:.6}");
    assert!((under - expected_centre).abs() < 1e-3, "{under} vs {expected_centre}");

    // Off-centre receivers where the sphere is wholly above the horizon: cosθ (r/d)².
    let mut worst: f32 = 0.0;
    for i in 1..12 {
        let p = Vec3::new(i as f32 * 0.25 - 1.5, 0.0, 0.4 - i as f32 * 0.1);
        let (col, row, _) = camera.project(p);
        let (col, row) = (col.floor(), row.floor());
        // The receiver the pixel actually holds: its centre ray on the plane y = 0.
        let ray = camera.view.inverse().transform_vector3(camera.unproject(col, row, 1.0));
        let receiver = camera.eye + ray * (-camera.eye.y / ray.y);
        let to_centre = spheres[0].center() - receiver;
        let d = to_centre.length();
        let cos_theta = to_centre.y / d;
        assert!(cos_theta > r / d, "test point must see the whole sphere above its horizon");
        let expected = cos_theta * (r / d).powi(2);
        let got = occlusion.at(col as u32, row as u32);
        worst = worst.max((got - expected).abs());
    }
    println!("off-centre: worst |error| {worst:.2e}");
    assert!(worst < 1e-4, "{worst}");
}

#[test]
fn scatter_equals_gather_on_a_random_cloud() {
    if !common::gpu_available() {
        return;
    }
    let scene = plane_scene(10.0);
    let eye = Vec3::new(0.0, 1.5, 6.0);
    let camera = Camera::look_at(eye, Vec3::new(0.0, 0.0, 0.0), Vec3::Y, 60.0, 0.1, 40.0, 128, 96).unwrap();
    // ε = 1/255: d_far ≈ 16 r; every sphere kept (no near-field split), so all of them count.
    let params = AoParams { distant_near: 0.0, ..AoParams::defaults_for(&scene) };
    let mut state = 7u64;
    let mut spheres: Vec<Sphere> = (0..1000)
        .map(|_| {
            let c = Vec3::new(
                (common::unit_random(&mut state) - 0.5) * 16.0,
                0.2 + common::unit_random(&mut state) * 3.0,
                (common::unit_random(&mut state) - 0.5) * 16.0,
            );
            Sphere::new(c, 0.02 + common::unit_random(&mut state) * 0.1)
        })
        .collect();
    // Spheres whose sphere of influence contains the camera, and ones crossing the near plane.
    let forward = (Vec3::ZERO - eye).normalize();
    // Each is big enough (d_far = 16 r) for its influence to reach the visible ground.
    let special = [
        Sphere::new(eye + Vec3::new(0.3, -0.2, 0.0), 0.2), // the camera is inside its influence
        Sphere::new(eye + forward * 0.5 + Vec3::new(0.4, 0.0, 0.0), 0.15), // influence crosses the near plane
        Sphere::new(eye + forward * 0.05, 0.2),            // the sphere itself straddles the near plane
        Sphere::new(eye - forward * 0.8, 0.25),            // behind the camera, influence reaching forward
    ];
    spheres.extend(special);
    // The special spheres alone must occlude visible receivers, or they would test nothing.
    let alone = distant_occlusion(&scene, &special, &camera, &params, &[DistantMode::Gather]);
    let special_sum: f64 = alone[0].pixels.iter().map(|o| *o as f64).sum();
    assert!(special_sum > 1.0, "the camera-near spheres occlude nothing ({special_sum})");

    let images =
        distant_occlusion(&scene, &spheres, &camera, &params, &[DistantMode::Scatter, DistantMode::Gather]);
    let (scatter, gather) = (&images[0], &images[1]);
    let mut worst: f32 = 0.0;
    let mut total = 0.0f64;
    for (s, g) in scatter.pixels.iter().zip(&gather.pixels) {
        worst = worst.max((s - g).abs() / g.abs().max(1.0));
        total += *g as f64;
    }
    println!(
        "scatter vs gather: worst relative difference {worst:.2e}, mean occlusion {:.4}",
        total / scatter.pixels.len() as f64
    );
    assert!(total > 0.0, "the cloud occluded nothing");
    // Both sum the same per-sphere values in float32 (R32F target): they differ only by the
    // order of additions and by gather working in world space, scatter in view space, which
    // moves receivers by float rounding (~1e-6 relative). A sphere missing from a billboard
    // (a non-conservative rectangle) loses contributions of up to ε = 1/255 at its rim.
    // Measured: 2.7e-7. Shrinking every billboard by 10% already makes it 2e-3.
    assert!(worst < 1e-5, "scatter and gather differ by {worst}");
}

#[test]
fn distant_off_reads_as_fully_open() {
    if !common::gpu_available() {
        return;
    }
    let scene = plane_scene(5.0);
    let camera = Camera::framing(&scene.bounds(), 32, 24, 45.0).unwrap();
    let spheres = [Sphere::new(Vec3::new(0.0, 0.5, 0.0), 0.3)];
    let images = distant_occlusion(
        &scene,
        &spheres,
        &camera,
        &AoParams::defaults_for(&scene),
        &[DistantMode::Off, DistantMode::Scatter],
    );
    assert!(images[0].pixels.iter().all(|o| *o == 0.0));
    assert!(images[1].pixels.iter().any(|o| *o > 0.0));
}

#[test]
fn combine_modes_merge_the_two_terms_as_documented() {
    if !common::gpu_available() {
        return;
    }
    let scene = vkao::scene::builtin_scene("sphere-on-plane").unwrap();
    let camera =
        Camera::look_at(Vec3::new(0.0, 2.5, 4.5), Vec3::new(0.0, 0.5, 0.0), Vec3::Y, 45.0, 0.1, 30.0, 96, 72)
            .unwrap();
    let device = common::validated_device();
    let base = AoParams::defaults_for(&scene);
    let mut renderer = Renderer::new(&device, &scene, 96, 72, &base).unwrap();
    renderer.set_spheres(&[Sphere::new(Vec3::Y, 1.0)]).unwrap();
    let mut combined = |combine| {
        renderer.set_params(&AoParams { combine, ..base.clone() }).unwrap();
        renderer.render(&camera).unwrap();
        (
            renderer.read_ao_local().unwrap(),
            renderer.read_ao_distant().unwrap(),
            renderer.read_ao_combined().unwrap(),
        )
    };
    use vkao::params::CombineMode;
    for mode in [CombineMode::Add, CombineMode::Multiply, CombineMode::Max] {
        let (local, distant, ao) = combined(mode);
        let mut worst: f32 = 0.0;
        for i in 0..ao.pixels.len() {
            let (ol, od) = (1.0 - local.pixels[i], 1.0 - distant.pixels[i]);
            let expected = match mode {
                CombineMode::Add => 1.0 - (ol + od).clamp(0.0, 1.0),
                CombineMode::Multiply => (1.0 - ol) * (1.0 - od),
                CombineMode::Max => 1.0 - ol.max(od),
                // Tested in distant_union.rs (it needs the paper's term).
                CombineMode::Union => unreachable!("not in this loop"),
            };
            worst = worst.max((ao.pixels[i] - expected).abs());
        }
        // ao.exr is half precision: 2^-11 near 1.
        assert!(worst < 1e-3, "{mode:?}: worst {worst}");
    }
    drop(renderer);
    common::assert_validation_clean(&device);
}

/// The near-field split: a sphere whose *surface* is within `distant_near` of the receiver is
/// left to the image-space pass; one just beyond it still counts in full. Under a sphere of
/// radius 0.5 centred 2 above the plane, the surface is 1.5 away.
#[test]
fn near_split_is_measured_to_the_sphere_surface() {
    if !common::gpu_available() {
        return;
    }
    let scene = plane_scene(20.0);
    let (r, h) = (0.5f32, 2.0f32);
    let spheres = [Sphere::new(Vec3::new(0.0, h, 0.0), r)];
    let camera =
        Camera::look_at(Vec3::new(0.0, 1.2, 6.0), Vec3::ZERO, Vec3::Y, 60.0, 0.1, 50.0, 160, 120).unwrap();
    let (col, row, _) = camera.project(Vec3::ZERO);
    for (near, expected) in [(1.4f32, (r / h).powi(2)), (1.6, 0.0)] {
        // The split itself: hard (no hand-over band) and without the falloff.
        let params = AoParams {
            epsilon: 1e-6,
            distant_near: near,
            distant_near_band: 0.0,
            falloff: false,
            distant_accumulation: vkao::params::DistantAccumulation::Add,
            ..AoParams::defaults_for(&scene)
        };
        let modes = [DistantMode::Scatter, DistantMode::Gather];
        for (image, mode) in distant_occlusion(&scene, &spheres, &camera, &params, &modes).iter().zip(modes) {
            let under = image.at(col as u32, row as u32);
            assert!((under - expected).abs() < 2e-3, "{mode:?}, near {near}: {under}, expected {expected}");
        }
    }
}

/// Along a line of receivers on a plane that crosses both boundaries of one sphere (the near
/// split, where its surface is `distant_near` away, and the edge of its sphere of influence at
/// d_far), the distant term must not jump between neighbouring pixels: the hand-over band and
/// the §8 falloff make both boundaries continuous. Without them both are hard edges.
#[test]
fn distant_term_has_no_seams_at_the_near_split_or_d_far() {
    if !common::gpu_available() {
        return;
    }
    let scene = plane_scene(20.0);
    let (r, h) = (0.5f32, 1.0f32);
    let spheres = [Sphere::new(Vec3::new(0.0, h, 0.0), r)];
    // Straight down on the line x ∈ [0, 9] of the plane, one row of 1024 pixels along x.
    let (w, rows) = (1024, 16);
    let fov_y = 2.0 * (4.6f32 * rows as f32 / w as f32 / 20.0).atan().to_degrees();
    let camera = Camera::look_at(
        Vec3::new(4.6, 20.0, 0.0),
        Vec3::new(4.6, 0.0, 0.0),
        Vec3::Z,
        fov_y,
        1.0,
        40.0,
        w,
        rows,
    )
    .unwrap();
    // The weights (hand-over band, falloff) are the same for every accumulation; the analytic
    // product shows them without the union's per-pixel estimator noise (about 0.002 between
    // neighbours after the denoise pass, which would hide a seam of that size).
    let base = AoParams {
        distant_near: 1.0,
        distant_near_band: vkao::params::DEFAULT_NEAR_BAND_FRACTION,
        distant_accumulation: vkao::params::DistantAccumulation::Multiply,
        ..AoParams::defaults_for(&scene)
    };
    let largest_jump = |params: &AoParams| -> (f32, usize) {
        let accumulator = &distant_occlusion(&scene, &spheres, &camera, params, &[DistantMode::Scatter])[0];
        let row = rows / 2;
        let values: Vec<f32> = (0..w)
            .filter(|&col| {
                // Receivers beyond the sphere's footprint (x > 0.6), where the plane is seen. Looking
                // down with +z up in the image, image columns run toward −x.
                let x = 4.6 - (col as f32 + 0.5 - w as f32 / 2.0) * (9.2 / w as f32);
                x > 0.6
            })
            .map(|col| params.distant_accumulation.accessibility(accumulator.at(col, row)))
            .collect();
        let jumps: Vec<f32> = values.windows(2).map(|p| (p[1] - p[0]).abs()).collect();
        let (index, jump) =
            jumps.iter().copied().enumerate().fold((0, 0.0), |a, (i, j)| if j > a.1 { (i, j) } else { a });
        (jump, index)
    };
    let (smooth, at) = largest_jump(&base);
    let (hard, hard_at) = largest_jump(&AoParams { distant_near_band: 0.0, falloff: false, ..base.clone() });
    println!("largest jump between neighbours: {smooth:.5} at {at} (hard edges: {hard:.5} at {hard_at})");
    assert!(hard > 0.004, "the hard split shows no seam here: the test has no teeth ({hard})");
    // And the d_far edge on its own: with the hand-over but no falloff, the cut at d_far is a
    // (small) step; with the falloff it is gone.
    let (cut, _) = largest_jump(&AoParams { falloff: false, ..base.clone() });
    println!("hand-over without falloff: {cut:.5}");
    assert!(smooth <= 0.002, "a seam of {smooth} between neighbouring receivers");
}

/// A surfel (a patch of area A facing `m`) occludes a receiver in front of it as the sphere of
/// radius² A·cosφ/π: straight under a patch facing down, at height h, A/(πh²); a patch facing
/// up (the receiver behind it) or standing on edge over it (cosφ = 0) occludes nothing.
#[test]
fn a_surfel_occludes_only_what_faces_it() {
    if !common::gpu_available() {
        return;
    }
    let scene = plane_scene(20.0);
    let camera =
        Camera::look_at(Vec3::new(0.0, 3.0, 6.0), Vec3::ZERO, Vec3::Y, 10.0, 0.1, 80.0, 96, 72).unwrap();
    let (col, row, _) = camera.project(Vec3::ZERO);
    let (col, row) = (col as u32, row as u32);
    let (h, area) = (1.5f32, 0.2f32);
    let surfel = [Sphere::new(Vec3::new(0.0, h, 0.0), (area / std::f32::consts::PI).sqrt())];
    let params = AoParams {
        epsilon: 1e-6,
        distant_near: 0.0,
        distant_near_band: 0.0,
        falloff: false,
        denoise: false,
        distant_accumulation: vkao::params::DistantAccumulation::Add,
        ..AoParams::defaults_for(&scene)
    };
    let device = common::validated_device();
    let mut renderer = Renderer::new(&device, &scene, 96, 72, &params).unwrap();
    let mut under = |facing: Vec3| {
        renderer.set_occluders(&surfel, &[facing.extend(0.0)], &[Default::default()]).unwrap();
        renderer.render(&camera).unwrap();
        renderer.read_distant_occlusion().unwrap().at(col, row)
    };
    let down = under(-Vec3::Y);
    let up = under(Vec3::Y);
    let edge_on = under(Vec3::X);
    drop(renderer);
    common::assert_validation_clean(&device);
    let expected = area / (std::f32::consts::PI * h * h);
    println!("facing down {down:.5} (A/πh² = {expected:.5}), up {up}, edge-on {edge_on}");
    assert!((down - expected).abs() < 0.03 * expected, "{down} vs {expected}");
    assert_eq!(up, 0.0);
    assert!(edge_on < 0.05 * expected, "{edge_on}");
}
