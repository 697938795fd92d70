//! ND-buffer of an analytic scene: a unit sphere at the origin seen from +z. Front depth and
//! normal must match the ray–sphere intersection, the back layer must hold the far side, and
//! background pixels must be empty in both layers.

mod common;

use glam::Vec3;
use vkao::params::AoParams;
use vkao::passes::NdLayer;
use vkao::renderer::Renderer;
use vkao::scene::camera::Camera;
use vkao::scene::{builtin_scene, uv_sphere_max_deviation};

const SIZE: u32 = 96;

/// Near and far hit distances of a ray from `origin` along unit `dir` with the unit sphere.
fn ray_unit_sphere(origin: Vec3, dir: Vec3) -> Option<(f32, f32)> {
    let b = origin.dot(dir);
    let c = origin.length_squared() - 1.0;
    let disc = b * b - c;
    (disc > 0.0).then(|| (-b - disc.sqrt(), -b + disc.sqrt()))
}

#[test]
fn sphere_layers_match_the_analytic_intersection() {
    if !common::gpu_available() {
        return;
    }
    let device = common::validated_device();
    let scene = builtin_scene("sphere").unwrap();
    let camera =
        Camera::look_at(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, Vec3::Y, 40.0, 1.0, 10.0, SIZE, SIZE).unwrap();
    let mut renderer = Renderer::new(&device, &scene, SIZE, SIZE, &AoParams::defaults_for(&scene)).unwrap();
    renderer.render(&camera).unwrap();
    let front = renderer.read_nd_layer(NdLayer::Front).unwrap();
    let back = renderer.read_nd_layer(NdLayer::Back).unwrap();

    // The mesh is inscribed in the sphere: its flat triangles lie inside by at most `deviation`,
    // which along a ray hitting the surface at angle θ to the normal is a depth error of at most
    // deviation / cosθ. Only pixels with cosθ ≥ 0.5 are checked, hence the factor 2 (plus float
    // slack). Interpolated vertex normals deviate from the true normal by O(facet angle²);
    // 2e-3 (chord length) covers that and the snorm16 packing.
    let deviation = uv_sphere_max_deviation(1.0, 96, 192);
    let depth_bound = 2.0 * deviation + 1e-5;
    let normal_bound = 2e-3;

    let rotation = glam::Mat3::from_mat4(camera.view);
    let (mut checked, mut worst_depth, mut worst_normal) = (0, 0.0f32, 0.0f32);
    for row in 0..SIZE {
        for col in 0..SIZE {
            let ray_view = camera.unproject(col as f32, row as f32, 1.0).normalize();
            let dir = rotation.transpose() * ray_view; // view -> world (rigid view)
            let Some((t_near, t_far)) = ray_unit_sphere(camera.eye, dir) else {
                // Well outside the silhouette both layers must be empty.
                let distance_to_centre = camera.eye.cross(dir).length();
                if distance_to_centre > 1.05 {
                    assert!(!front.covered(col, row) && !back.covered(col, row), "background at {col},{row}");
                }
                continue;
            };
            let hit_near = camera.eye + dir * t_near;
            let cos_theta = hit_near.dot(-dir);
            if cos_theta < 0.5 {
                continue;
            }
            let hit_far = camera.eye + dir * t_far;
            let view_depth = |p: Vec3| -camera.view.transform_point3(p).z;
            let view_normal = |p: Vec3| (rotation * p).normalize();

            assert!(front.covered(col, row) && back.covered(col, row), "sphere missing at {col},{row}");
            let front_error = (front.depth.at(col, row) - view_depth(hit_near)).abs();
            let back_error = (back.depth.at(col, row) - view_depth(hit_far)).abs();
            worst_depth = worst_depth.max(front_error).max(back_error);
            let front_normal_error = (front.normal(col, row) - view_normal(hit_near)).length();
            let back_normal_error = (back.normal(col, row) - view_normal(hit_far)).length();
            worst_normal = worst_normal.max(front_normal_error).max(back_normal_error);
            // The back layer is the far side: behind the front surface, normal facing away.
            assert!(back.depth.at(col, row) > front.depth.at(col, row) + 0.5);
            assert!(back.normal(col, row).z < 0.0 && front.normal(col, row).z > 0.0);
            checked += 1;
        }
    }
    println!("checked {checked} pixels: worst depth error {worst_depth:.2e} (bound {depth_bound:.2e}), worst normal error {worst_normal:.2e}");
    assert!(checked > 1000, "too few pixels checked: {checked}");
    assert!(worst_depth <= depth_bound, "depth error {worst_depth} > {depth_bound}");
    assert!(worst_normal <= normal_bound, "normal error {worst_normal} > {normal_bound}");
    drop(renderer);
    common::assert_validation_clean(&device);
}

#[test]
fn every_pass_is_timed_in_order() {
    if !common::gpu_available() {
        return;
    }
    let device = common::validated_device();
    let scene = builtin_scene("sphere-on-plane").unwrap();
    let camera = Camera::framing(&scene.bounds(), 64, 48, 45.0).unwrap();
    // The defaults as resolved for stand-in occluders (the distant pass at quarter resolution).
    let params = AoParams::resolve(&Default::default(), &scene, &Default::default()).unwrap();
    let mut renderer = Renderer::new(&device, &scene, 64, 48, &params).unwrap();
    renderer.set_spheres(&[vkao::scene::Sphere::new(glam::Vec3::new(1.5, 0.5, 0.0), 0.5)]).unwrap();
    for _ in 0..2 {
        let stats = renderer.render(&camera).unwrap();
        let names: Vec<&str> = stats.passes.iter().map(|p| p.name.name()).collect();
        assert_eq!(names, common::DEFAULT_FRAME_PASSES);
        for pass in &stats.passes {
            assert!(pass.gpu_ms > 0.0 && pass.gpu_ms < 10_000.0, "{}: {} ms", pass.name, pass.gpu_ms);
            if device.info.pipeline_statistics {
                assert!(pass.fragment_invocations.unwrap() > 0, "{} ran no fragments", pass.name);
            }
            // Samples written can only be fewer than the shader ran for (depth test, discards).
            if let (Some(samples), Some(invocations)) = (pass.samples_passed, pass.fragment_invocations) {
                assert!(
                    samples <= invocations,
                    "{}: {samples} samples from {invocations} fragments",
                    pass.name
                );
            }
        }
        if device.info.occlusion_query_precise {
            let samples = |name: &str| {
                stats.passes.iter().find(|p| p.name.name() == name).unwrap().samples_passed.unwrap()
            };
            // A full-screen pass writes every pixel of the picture once.
            assert_eq!(samples("combine"), 64 * 48);
            // The distant pass at quarter resolution: its depth step writes each of the 16 × 12
            // blocks whose receiver (the block's centre pixel) is not background, once into
            // each of its two receiver depths; then the sphere at most once per block, and
            // some: it sits on the plane.
            let [front, _] = renderer.read_nd_layers().unwrap();
            let receiver =
                |bx: usize, by: usize| front.depth.pixels[(4 * by + 2).min(47) * 64 + (4 * bx + 2).min(63)];
            let blocks = (0..12).flat_map(|by| (0..16).map(move |bx| (bx, by)));
            let with_receiver = blocks.filter(|&(bx, by)| receiver(bx, by) > 0.0).count() as u64;
            assert!(with_receiver > 20 && with_receiver < 16 * 12, "{with_receiver} blocks have a receiver");
            let distant = samples("distant");
            assert!(
                distant > 2 * with_receiver && distant <= 3 * with_receiver,
                "distant wrote {distant} samples for {with_receiver} receivers"
            );
        }
    }
    drop(renderer);
    common::assert_validation_clean(&device);
}

/// The peeled layers (`--gtao-peel on`) of two unit spheres on the view axis, one hidden
/// behind the other: the front pair holds the near sphere, the peeled pair the far one (the
/// depths of its front face and far side), and only where a ray meets both spheres.
#[test]
fn peeled_layers_hold_the_sphere_hidden_behind_the_first() {
    if !common::gpu_available() {
        return;
    }
    let device = common::validated_device();
    let (near_centre, far_centre) = (Vec3::ZERO, Vec3::new(0.0, 0.0, -3.0));
    let near = vkao::scene::uv_sphere("near", near_centre, 1.0, 96, 192, Vec3::splat(0.8));
    let far = vkao::scene::uv_sphere("far", far_centre, 1.0, 96, 192, Vec3::splat(0.8));
    let scene = vkao::scene::Scene { source: "two spheres".into(), objects: vec![near, far] };
    let eye = Vec3::new(0.0, 0.0, 5.0);
    let camera = Camera::look_at(eye, Vec3::ZERO, Vec3::Y, 30.0, 1.0, 20.0, SIZE, SIZE).unwrap();
    let params = AoParams { gtao_peel: true, ..AoParams::defaults_for(&scene) };
    let mut renderer = Renderer::new(&device, &scene, SIZE, SIZE, &params).unwrap();
    renderer.render(&camera).unwrap();
    let [front, back] = renderer.read_nd_layers().unwrap();
    let [peeled_front, peeled_back] = renderer.read_nd_peel().unwrap();

    // As in the test above: flat facets inside the sphere, checked where cosθ ≥ 0.5.
    let depth_bound = 2.0 * uv_sphere_max_deviation(1.0, 96, 192) + 1e-5;
    let rotation = glam::Mat3::from_mat4(camera.view);
    let view_depth = |p: Vec3| -camera.view.transform_point3(p).z;
    let (mut both, mut near_only, mut worst) = (0, 0, 0.0f32);
    for row in 0..SIZE {
        for col in 0..SIZE {
            let dir = rotation.transpose() * camera.unproject(col as f32, row as f32, 1.0).normalize();
            let hits = |centre: Vec3| ray_unit_sphere(eye - centre, dir);
            let steep = |centre: Vec3, t: f32| (eye + dir * t - centre).dot(-dir) >= 0.5;
            match (hits(near_centre), hits(far_centre)) {
                (Some((n0, n1)), Some((f0, f1))) if steep(near_centre, n0) && steep(far_centre, f0) => {
                    assert!(front.covered(col, row) && back.covered(col, row), "near sphere at {col},{row}");
                    assert!(peeled_front.at(col, row) > 0.0, "hidden sphere missing at {col},{row}");
                    let errors = [
                        (front.depth.at(col, row), n0),
                        (back.depth.at(col, row), n1),
                        (peeled_front.at(col, row), f0),
                        (peeled_back.at(col, row), f1),
                    ]
                    .map(|(depth, t)| (depth - view_depth(eye + dir * t)).abs());
                    worst = errors.into_iter().fold(worst, f32::max);
                    both += 1;
                }
                (Some((n0, _)), None) if steep(near_centre, n0) => {
                    let distance = (eye - far_centre).cross(dir).length();
                    if distance > 1.05 {
                        let (peeled, behind) = (peeled_front.at(col, row), peeled_back.at(col, row));
                        assert!(
                            peeled == 0.0 && behind == 0.0,
                            "nothing behind the near sphere at {col},{row}"
                        );
                        near_only += 1;
                    }
                }
                _ => {}
            }
        }
    }
    println!(
        "{both} pixels with both spheres (worst depth error {worst:.2e}), {near_only} with the near one only"
    );
    assert!(both > 500 && near_only > 200, "too few pixels checked: {both}, {near_only}");
    assert!(worst <= depth_bound, "depth error {worst} > {depth_bound}");
    drop(renderer);
    common::assert_validation_clean(&device);
}
