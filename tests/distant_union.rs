//! The union of occluders (`--distant-accumulation bitmask`, paper §8.2): the closed form of a
//! sphere hidden behind another, scatter against gather bit for bit, and the estimator's
//! expectation over many pixels for one small sphere.

mod common;

use glam::{Vec3, Vec4};
use vkao::direction_mask::{self, MaskFrame};
use vkao::params::{AoParams, DistantAccumulation, DistantMode};
use vkao::renderer::Renderer;
use vkao::scene::camera::Camera;
use vkao::scene::surfels::SurfelPatch;
use vkao::scene::{ground_plane, Scene, Sphere};

fn plane_scene(half_extent: f32) -> Scene {
    Scene {
        source: "plane".into(),
        objects: vec![ground_plane("ground", Vec3::ZERO, half_extent, 8, Vec3::splat(0.8))],
    }
}

/// The distant pass alone, every sphere kept whole: no near split, no falloff, no skin, a tiny
/// ε so the sphere of influence cuts nothing, no denoise (per-pixel values are compared).
fn exact_params(scene: &Scene, accumulation: DistantAccumulation) -> AoParams {
    AoParams {
        epsilon: 1e-6,
        distant_near: 0.0,
        distant_near_band: 0.0,
        falloff: false,
        sphere_skin: 0.0,
        denoise: false,
        distant_accumulation: accumulation,
        // The CPU twin's jitter is the picture's pixel's: no band to offset it.
        guard_band: 0.0,
        ..AoParams::defaults_for(scene)
    }
}

/// Receiver on a plane under sphere A (r 1, centre 2 up) with sphere B (r 1.5, centre 6 up)
/// inside A's cone: the union is A alone, accessibility 1 − (1/2)² = 0.75. The sum gives
/// 1 − 0.25 − 0.0625 = 0.6875, the product 0.75 × 0.9375 = 0.703.
#[test]
fn a_sphere_hidden_behind_another_adds_nothing() {
    if !common::gpu_available() {
        return;
    }
    let scene = plane_scene(30.0);
    let spheres = [Sphere::new(Vec3::new(0.0, 2.0, 0.0), 1.0), Sphere::new(Vec3::new(0.0, 6.0, 0.0), 1.5)];
    // From the side and above, past both spheres, with a narrow field of view: one pixel
    // is 0.04 units of ground, so the receiver the pixel holds is within 0.02 of the axis.
    let camera =
        Camera::look_at(Vec3::new(0.0, 3.0, 6.0), Vec3::ZERO, Vec3::Y, 10.0, 0.1, 80.0, 160, 120).unwrap();
    let (col, row, _) = camera.project(Vec3::ZERO);
    let (col, row) = (col as u32, row as u32);
    let ray = camera.view.inverse().transform_vector3(camera.unproject(col as f32, row as f32, 1.0));
    let receiver = camera.eye + ray * (-camera.eye.y / ray.y);
    assert!(receiver.length() < 0.03, "receiver {receiver}");
    let device = common::validated_device();
    let mut renderer =
        Renderer::new(&device, &scene, 160, 120, &exact_params(&scene, DistantAccumulation::Add)).unwrap();
    renderer.set_spheres(&spheres).unwrap();
    let mut under = |accumulation| {
        renderer.set_params(&exact_params(&scene, accumulation)).unwrap();
        renderer.render(&camera).unwrap();
        renderer.read_ao_distant().unwrap().at(col, row)
    };
    let (add, multiply, bitmask) = (
        under(DistantAccumulation::Add),
        under(DistantAccumulation::Multiply),
        under(DistantAccumulation::Bitmask),
    );
    println!("accessibility under the spheres: add {add:.4}, multiply {multiply:.4}, bitmask {bitmask:.4}");
    assert!((add - 0.6875).abs() < 0.005, "add {add}");
    assert!((multiply - 0.703).abs() < 0.005, "multiply {multiply}");
    assert!((bitmask - 0.75).abs() < 0.01, "bitmask {bitmask}");
    drop(renderer);
    common::assert_validation_clean(&device);
}

/// Scatter ORs masks in the blend unit, gather in registers, from the same functions in world
/// space: the masks are equal bit for bit, on a cloud of overlapping spheres that includes
/// spheres around the camera and across the near plane, with the near split's band and the
/// falloff on (every weight path).
#[test]
fn scatter_and_gather_masks_are_equal_bit_for_bit() {
    if !common::gpu_available() {
        return;
    }
    let scene = plane_scene(10.0);
    let eye = Vec3::new(0.0, 1.5, 6.0);
    let camera = Camera::look_at(eye, Vec3::ZERO, Vec3::Y, 60.0, 0.1, 40.0, 128, 96).unwrap();
    let params = AoParams {
        distant_accumulation: DistantAccumulation::Bitmask,
        denoise: false,
        distant_near: 0.3,
        distant_near_band: 0.15,
        falloff: true,
        ..AoParams::defaults_for(&scene)
    };
    let mut state = 17u64;
    let mut spheres: Vec<Sphere> = (0..800)
        .map(|_| {
            let c = Vec3::new(
                (common::unit_random(&mut state) - 0.5) * 12.0,
                0.1 + common::unit_random(&mut state) * 2.5,
                (common::unit_random(&mut state) - 0.5) * 12.0,
            );
            Sphere::new(c, 0.05 + common::unit_random(&mut state) * 0.3)
        })
        .collect();
    let forward = (Vec3::ZERO - eye).normalize();
    spheres.extend([
        Sphere::new(eye + Vec3::new(0.3, -0.2, 0.0), 0.2),
        Sphere::new(eye + forward * 0.05, 0.2),
        Sphere::new(eye - forward * 0.8, 0.25),
    ]);
    let device = common::validated_device();
    let mut renderer = Renderer::new(&device, &scene, 128, 96, &params).unwrap();
    renderer.set_spheres(&spheres).unwrap();
    let mut masks = Vec::new();
    for distant in [DistantMode::Scatter, DistantMode::Gather] {
        renderer.set_params(&AoParams { distant, ..params.clone() }).unwrap();
        renderer.render(&camera).unwrap();
        masks.push((renderer.read_distant_mask().unwrap(), renderer.read_distant_occlusion().unwrap()));
    }
    drop(renderer);
    common::assert_validation_clean(&device);
    let ((scatter, scatter_occlusion), (gather, gather_occlusion)) = (&masks[0], &masks[1]);
    let set_bits: u32 = gather.iter().flatten().map(|w| w.count_ones()).sum();
    let differing = scatter.iter().zip(gather).filter(|(s, g)| s != g).count();
    println!("{set_bits} bits set in all; {differing} pixels differ");
    assert!(set_bits > 10_000, "the cloud blocks too little to test anything ({set_bits} bits)");
    assert_eq!(differing, 0, "scatter and gather masks differ at {differing} pixels");
    // The resolve reads the mask: popcount / 128.
    for (mask, occlusion) in gather.iter().zip(&gather_occlusion.pixels) {
        assert_eq!(*occlusion, direction_mask::mask_occlusion(*mask));
    }
    assert_eq!(scatter_occlusion.pixels, gather_occlusion.pixels);
}

/// The estimator is unbiased: a small sphere far away sees every receiver of a small patch of
/// plane under nearly the same cone (its axis turns by about a degree across the view), whose
/// cosine-weighted solid angle, cosθ (r/d)² = 0.002, is a quarter of one direction's share
/// (1/128). Each pixel's estimate is 0 or a few bits; the mean over the pixels must equal the
/// mean of the closed form within 2%. (Without the per-pixel jitter, every receiver's
/// directions would miss the cone, or all hit it.)
#[test]
fn one_small_sphere_is_right_on_average_over_many_pixels() {
    if !common::gpu_available() {
        return;
    }
    let scene = plane_scene(4.0);
    // d = 100, cosθ = 0.8, sin²α = 0.0025.
    let sphere = Sphere::new(Vec3::new(60.0, 80.0, 0.0), 5.0);
    let camera =
        Camera::look_at(Vec3::new(0.0, 3.0, 3.0), Vec3::ZERO, Vec3::Y, 30.0, 0.1, 40.0, 256, 192).unwrap();
    let device = common::validated_device();
    let mut renderer =
        Renderer::new(&device, &scene, 256, 192, &exact_params(&scene, DistantAccumulation::Bitmask))
            .unwrap();
    renderer.set_spheres(&[sphere]).unwrap();
    let mut means = Vec::new();
    for accumulation in [DistantAccumulation::Bitmask, DistantAccumulation::Add] {
        renderer.set_params(&exact_params(&scene, accumulation)).unwrap();
        renderer.render(&camera).unwrap();
        let occlusion = renderer.read_distant_occlusion().unwrap();
        let nd = renderer.read_nd_layers().unwrap();
        let values: Vec<f64> = occlusion
            .pixels
            .iter()
            .zip(&nd[0].depth.pixels)
            .filter(|(_, d)| **d > 0.0)
            .map(|(o, _)| *o as f64)
            .collect();
        means.push((values.iter().sum::<f64>() / values.len() as f64, values.len()));
    }
    // The last frame summed (`add`): it wrote no mask, so there is none to read.
    assert!(renderer.read_distant_mask().is_err());
    drop(renderer);
    common::assert_validation_clean(&device);
    let ((bitmask, pixels), (closed_form, _)) = (means[0], means[1]);
    println!("{pixels} receivers: mean bitmask occlusion {bitmask:.6}, closed form {closed_form:.6}");
    assert!(pixels > 30_000);
    assert!((closed_form - 0.002).abs() < 1e-4, "closed form {closed_form}");
    assert!((bitmask - closed_form).abs() < 0.02 * closed_form, "{bitmask} vs {closed_form}");
}

/// A sphere fitted inside a solid pokes out of its face: here a sphere of radius 1 centred 0.5
/// under a floor, cutting it in a circle of radius 0.87. A receiver on the floor just inside the
/// circle is inside the sphere (not occluded by it, as it lies on the surface the sphere stands
/// for); without a skin one just outside saw the cap above the floor at full weight, a hard
/// dark edge around the circle. With the default skin both sides of the edge are open alike,
/// and the floor farther off the sphere than its skin, which it does occlude, is as dark as
/// without the skin. Measured on lavapipe: across the edge 1.000 | 1.000 with the skin, 1.000 |
/// 0.906 without; beyond the skin 0.9986 either way.
#[test]
fn a_sphere_poking_out_of_a_face_leaves_no_hard_circle_on_it() {
    if !common::gpu_available() {
        return;
    }
    let scene = plane_scene(30.0);
    let sphere = Sphere::new(Vec3::new(0.0, -0.5, 0.0), 1.0);
    let camera =
        Camera::look_at(Vec3::new(0.0, 4.0, 2.5), Vec3::ZERO, Vec3::Y, 50.0, 0.1, 80.0, 320, 240).unwrap();
    let skinned = AoParams {
        sphere_skin: vkao::params::DEFAULT_SPHERE_SKIN,
        ..exact_params(&scene, DistantAccumulation::Bitmask)
    };
    let device = common::validated_device();
    let mut renderer = Renderer::new(&device, &scene, 320, 240, &skinned).unwrap();
    renderer.set_spheres(&[sphere]).unwrap();
    let mut distant_term = |params: &AoParams| {
        renderer.set_params(params).unwrap();
        renderer.render(&camera).unwrap();
        renderer.read_ao_distant().unwrap()
    };
    let (with_skin, without) =
        (distant_term(&skinned), distant_term(&AoParams { sphere_skin: 0.0, ..skinned.clone() }));
    drop(renderer);
    common::assert_validation_clean(&device);
    // Mean accessibility over the floor's pixels at a distance in [lo, hi) from the circle's
    // centre (the bitmask's per-pixel noise averages out over a ring).
    let ring = |image: &vkao::float_image::FloatImage, lo: f32, hi: f32| {
        let (mut sum, mut n) = (0.0, 0);
        for row in 0..240 {
            for col in 0..320 {
                let ray =
                    camera.view.inverse().transform_vector3(camera.unproject(col as f32, row as f32, 1.0));
                if ray.y >= 0.0 {
                    continue;
                }
                let p = camera.eye + ray * (-camera.eye.y / ray.y);
                let rho = (p.x * p.x + p.z * p.z).sqrt();
                if rho >= lo && rho < hi {
                    sum += image.at(col, row);
                    n += 1;
                }
            }
        }
        assert!(n > 100, "ring [{lo}, {hi}) holds only {n} pixels");
        sum / n as f32
    };
    let edge = |image| (ring(image, 0.72, 0.84), ring(image, 0.9, 1.02));
    let ((inside, outside), (bare_inside, bare_outside)) = (edge(&with_skin), edge(&without));
    // Receivers farther than the skin off the sphere's surface: d ≥ (1 + skin)·r from its centre.
    let far_from = ((1.0 + skinned.sphere_skin).powi(2) - 0.25f32).sqrt();
    let (far, bare_far) =
        (ring(&with_skin, far_from, far_from + 0.4), ring(&without, far_from, far_from + 0.4));
    println!(
        "across the circle's edge: skin {inside:.4} | {outside:.4}, none {bare_inside:.4} | {bare_outside:.4}; \
         beyond the skin: {far:.4} against {bare_far:.4}"
    );
    assert!(
        bare_inside - bare_outside > 0.05,
        "without a skin the edge should be hard: {bare_inside} | {bare_outside}"
    );
    assert!((inside - outside).abs() < 0.02, "a hard edge around the circle: {inside} | {outside}");
    assert!(bare_far < 0.9995, "the sphere should occlude the floor beyond its skin: {bare_far}");
    // Beyond one radius off the sphere the skin weighs it exactly 1: the same bits.
    assert_eq!(far, bare_far, "the skin changed the far field");
}

/// The CPU twin sets the shader's bits for a receiver whose frame and jitter are known.
#[test]
fn cpu_twin_matches_the_shader_for_a_receiver_under_the_spheres() {
    if !common::gpu_available() {
        return;
    }
    let scene = plane_scene(30.0);
    let sphere = Vec4::new(0.4, 1.5, -0.3, 0.6);
    let camera =
        Camera::look_at(Vec3::new(0.0, 0.8, 7.0), Vec3::ZERO, Vec3::Y, 50.0, 0.1, 80.0, 160, 120).unwrap();
    let device = common::validated_device();
    let mut renderer =
        Renderer::new(&device, &scene, 160, 120, &exact_params(&scene, DistantAccumulation::Bitmask))
            .unwrap();
    renderer.set_spheres(&[Sphere::new(sphere.truncate(), sphere.w)]).unwrap();
    renderer.render(&camera).unwrap();
    let masks = renderer.read_distant_mask().unwrap();
    drop(renderer);
    common::assert_validation_clean(&device);
    let (mut compared, mut equal) = (0, 0);
    for row in (40..120).step_by(7) {
        for col in (10..150).step_by(9) {
            // The receiver this pixel's centre ray hits on the plane y = 0.
            let ray = camera.view.inverse().transform_vector3(camera.unproject(col as f32, row as f32, 1.0));
            if ray.y >= 0.0 {
                continue;
            }
            let p = camera.eye + ray * (-camera.eye.y / ray.y);
            let (u, v) = direction_mask::mask_jitter(col, row);
            let cpu = direction_mask::sphere_mask(&MaskFrame::new(Vec3::Y, u, v), p, sphere);
            let gpu = masks[(row * 160 + col) as usize];
            compared += 1;
            // The GPU receiver is reconstructed from the ND-buffer (float depth, packed
            // normal): a direction on the cone's very edge may flip; nothing more.
            let differing: u32 = cpu.iter().zip(&gpu).map(|(a, b)| (a ^ b).count_ones()).sum();
            if differing <= 1 {
                equal += 1;
            }
        }
    }
    println!("{equal} of {compared} receivers within one edge bit of the CPU twin");
    assert!(compared > 100 && equal * 100 >= compared * 95, "{equal} of {compared}");
}

/// `--combine union`: one mask for both terms. The image-space pass's sample spheres and the
/// distant spheres land in the same bitmask, so the frame's mask is exactly the OR of the
/// local-only mask (distant pass off) and the distant-only mask, the combined accessibility
/// is that mask's, and scatter and gather agree bit for bit.
#[test]
fn combine_union_is_the_or_of_both_terms_masks() {
    if !common::gpu_available() {
        return;
    }
    let scene = vkao::scene::builtin_scene("default").unwrap();
    let camera = Camera::framing(&scene.bounds(), 128, 96, 45.0).unwrap();
    let spheres: Vec<Sphere> = {
        let occluders =
            vkao::scene::load_scene_with_occluders("default", &vkao::scene::OccluderArgs::default())
                .unwrap()
                .1;
        occluders.spheres
    };
    let union = AoParams {
        local_method: vkao::params::LocalMethod::Paper,
        combine: vkao::params::CombineMode::Union,
        distant_accumulation: DistantAccumulation::Bitmask,
        distant_near: 0.0,
        distant_near_band: 0.0,
        denoise: false,
        ..AoParams::defaults_for(&scene)
    };
    let device = common::validated_device();
    let mut renderer = Renderer::new(&device, &scene, 128, 96, &union).unwrap();
    renderer.set_spheres(&spheres).unwrap();
    let mut frame = |params: AoParams| {
        renderer.set_params(&params).unwrap();
        renderer.render(&camera).unwrap();
        (renderer.read_distant_mask().unwrap(), renderer.read_ao_combined().unwrap())
    };
    let (both, combined) = frame(union.clone());
    let (both_gather, _) = frame(AoParams { distant: DistantMode::Gather, ..union.clone() });
    let (local_only, _) = frame(AoParams { distant: DistantMode::Off, ..union.clone() });
    let (distant_only, _) = frame(AoParams { combine: vkao::params::CombineMode::Max, ..union.clone() });
    drop(renderer);
    common::assert_validation_clean(&device);

    let bits =
        |masks: &[direction_mask::Mask]| -> u32 { masks.iter().flatten().map(|w| w.count_ones()).sum() };
    println!("bits: local {}, distant {}, union {}", bits(&local_only), bits(&distant_only), bits(&both));
    assert!(bits(&local_only) > 1000 && bits(&distant_only) > 1000, "both terms must block something");
    let expected: Vec<direction_mask::Mask> =
        local_only.iter().zip(&distant_only).map(|(a, b)| direction_mask::union(*a, *b)).collect();
    assert!(both == expected, "the union's mask is not the OR of the two terms' masks");
    assert!(both_gather == both, "gather's union differs from scatter's");
    // Overlap exists (else this would not test double counting): the union has fewer bits
    // than the two added.
    assert!(bits(&both) < bits(&local_only) + bits(&distant_only));
    // ao.exr is the union's accessibility (half floats).
    for (mask, a) in both.iter().zip(&combined.pixels) {
        let expected = 1.0 - direction_mask::mask_occlusion(*mask);
        assert!((a - expected).abs() < 1e-3, "{a} vs {expected}");
    }
}

/// A ceiling of 8 × 8 surfel tiles 0.25 wide, 0.5 above the plane, facing down.
struct Ceiling {
    h: f32,
    tile: f32,
    half: f32,
    centres: Vec<Vec3>,
    spheres: Vec<Sphere>,
    facing: Vec<Vec4>,
}

fn ceiling() -> Ceiling {
    let (h, tile, tiles) = (0.5f32, 0.25f32, 8);
    let half = 0.5 * tile * tiles as f32;
    let centres: Vec<Vec3> = (0..tiles * tiles)
        .map(|i| {
            let (a, b) = ((i % tiles) as f32, (i / tiles) as f32);
            Vec3::new(-half + tile * (a + 0.5), h, -half + tile * (b + 0.5))
        })
        .collect();
    let spheres = centres.iter().map(|c| Sphere::new(*c, tile / std::f32::consts::PI.sqrt())).collect();
    let facing = vec![Vec4::new(0.0, -1.0, 0.0, 0.0); centres.len()];
    Ceiling { h, tile, half, centres, spheres, facing }
}

/// Surfels in the union are the planar patches they stand for: under a ceiling of 8 × 8
/// surfel tiles (facing down, 0.5 above the plane) each receiver gets the bits the CPU twin
/// sets, scatter and gather agree bit for bit, and on average over the receivers under its
/// middle the union blocks the ceiling's form factor (the equal-area cones the patches
/// replaced fell about 9% short of it: gaps between neighbours).
#[test]
fn surfel_patches_tile_a_ceiling() {
    if !common::gpu_available() {
        return;
    }
    let scene = plane_scene(30.0);
    let Ceiling { h, tile, half, centres, spheres, facing } = ceiling();
    let rect = SurfelPatch::rectangle(Vec4::new(0.0, 0.0, 0.5 * tile, 0.5 * tile));
    let patches = vec![rect; centres.len()];
    let camera =
        Camera::look_at(Vec3::new(0.0, 3.0, 6.0), Vec3::ZERO, Vec3::Y, 30.0, 0.1, 80.0, 160, 120).unwrap();
    let device = common::validated_device();
    let params = exact_params(&scene, DistantAccumulation::Bitmask);
    let mut renderer = Renderer::new(&device, &scene, 160, 120, &params).unwrap();
    renderer.set_occluders(&spheres, &facing, &patches).unwrap();
    let mut masks = |mode| {
        renderer.set_params(&AoParams { distant: mode, ..params.clone() }).unwrap();
        renderer.render(&camera).unwrap();
        renderer.read_distant_mask().unwrap()
    };
    let scatter = masks(DistantMode::Scatter);
    let gather = masks(DistantMode::Gather);
    drop(renderer);
    common::assert_validation_clean(&device);
    assert!(scatter == gather, "scatter and gather set different bits");

    let (mut compared, mut equal, mut gpu_sum, mut expected_sum) = (0, 0, 0.0f64, 0.0f64);
    for row in 0..120 {
        for col in 0..160 {
            let ray = camera.view.inverse().transform_vector3(camera.unproject(col as f32, row as f32, 1.0));
            if ray.y >= 0.0 {
                continue;
            }
            let p = camera.eye + ray * (-camera.eye.y / ray.y);
            if p.x.abs() > 0.5 || p.z.abs() > 0.5 {
                continue;
            }
            let gpu = scatter[(row * 160 + col) as usize];
            let (u, v) = direction_mask::mask_jitter(col, row);
            let f = MaskFrame::new(Vec3::Y, u, v);
            let cpu = centres.iter().fold([0u32; 4], |mask, c| {
                direction_mask::union(mask, direction_mask::patch_mask(&f, p, *c, -Vec3::Y, &rect))
            });
            let differing: u32 = cpu.iter().zip(&gpu).map(|(a, b)| (a ^ b).count_ones()).sum();
            compared += 1;
            equal += (differing <= 1) as u32;
            gpu_sum += direction_mask::mask_occlusion(gpu) as f64;
            expected_sum += [
                (half - p.x, half - p.z),
                (half + p.x, half - p.z),
                (half - p.x, half + p.z),
                (half + p.x, half + p.z),
            ]
            .iter()
            .map(|(x, y)| direction_mask::parallel_corner_form_factor(*x, *y, h))
            .sum::<f32>() as f64;
        }
    }
    let (gpu_mean, expected_mean) = (gpu_sum / compared as f64, expected_sum / compared as f64);
    println!("{equal} of {compared} receivers within one edge bit of the CPU twin; union {gpu_mean:.4}, form factor {expected_mean:.4}");
    assert!(compared > 400 && equal * 100 >= compared * 95, "{equal} of {compared}");
    assert!((gpu_mean - expected_mean).abs() < 0.01 * expected_mean, "{gpu_mean} vs {expected_mean}");
}

/// A surfel's cell mask: tiles whose cells are half empty (a checkerboard of quarters) block,
/// per receiver, the bits the CPU twin sets, and about half of what whole tiles block.
#[test]
fn surfel_cell_masks_leave_empty_quarters_open() {
    if !common::gpu_available() {
        return;
    }
    let scene = plane_scene(30.0);
    let Ceiling { tile, centres, spheres, facing, .. } = ceiling();
    let rect = Vec4::new(0.0, 0.0, 0.5 * tile, 0.5 * tile);
    let corner = glam::Vec2::splat(-0.5 * tile);
    let checker = SurfelPatch::in_cell(rect, tile, corner, 0x5a5a);
    let whole = SurfelPatch::rectangle(rect);
    let camera =
        Camera::look_at(Vec3::new(0.0, 3.0, 6.0), Vec3::ZERO, Vec3::Y, 30.0, 0.1, 80.0, 160, 120).unwrap();
    let device = common::validated_device();
    let params = exact_params(&scene, DistantAccumulation::Bitmask);
    let mut renderer = Renderer::new(&device, &scene, 160, 120, &params).unwrap();
    let mut masks = |patch: SurfelPatch| {
        renderer.set_occluders(&spheres, &facing, &vec![patch; centres.len()]).unwrap();
        renderer.render(&camera).unwrap();
        renderer.read_distant_mask().unwrap()
    };
    let (checkered, full) = (masks(checker), masks(whole));
    drop(renderer);
    common::assert_validation_clean(&device);
    let (mut compared, mut equal, mut checker_sum, mut full_sum) = (0, 0, 0.0f64, 0.0f64);
    for row in 0..120 {
        for col in 0..160 {
            let ray = camera.view.inverse().transform_vector3(camera.unproject(col as f32, row as f32, 1.0));
            if ray.y >= 0.0 {
                continue;
            }
            let p = camera.eye + ray * (-camera.eye.y / ray.y);
            if p.x.abs() > 0.5 || p.z.abs() > 0.5 {
                continue;
            }
            let i = (row * 160 + col) as usize;
            let (u, v) = direction_mask::mask_jitter(col, row);
            let f = MaskFrame::new(Vec3::Y, u, v);
            let cpu = centres.iter().fold([0u32; 4], |mask, c| {
                direction_mask::union(mask, direction_mask::patch_mask(&f, p, *c, -Vec3::Y, &checker))
            });
            let differing: u32 = cpu.iter().zip(&checkered[i]).map(|(a, b)| (a ^ b).count_ones()).sum();
            compared += 1;
            equal += (differing <= 1) as u32;
            checker_sum += direction_mask::mask_occlusion(checkered[i]) as f64;
            full_sum += direction_mask::mask_occlusion(full[i]) as f64;
        }
    }
    let ratio = checker_sum / full_sum;
    println!("{equal} of {compared} receivers within one edge bit of the CPU twin; checkerboard / whole {ratio:.3}");
    assert!(compared > 400 && equal * 100 >= compared * 95, "{equal} of {compared}");
    assert!((0.4..0.6).contains(&ratio), "half the quarters block about half: {ratio}");
}

/// An OBJ scene written to a temporary folder, loaded with surfels `r_far` apart.
fn obj_scene(text: &str, r_far: f32) -> (tempfile::TempDir, Scene, vkao::scene::Occluders) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scene.obj");
    std::fs::write(&path, text).unwrap();
    let args = vkao::scene::OccluderArgs { surfel_spacing: Some(r_far), ..Default::default() };
    let (scene, occluders) = vkao::scene::load_scene_with_occluders(path.to_str().unwrap(), &args).unwrap();
    assert!(occluders.surfels > 0);
    (dir, scene, occluders)
}

/// The distant term alone with the defaults (the union), and the ray-traced reference of the
/// same frame capped at `cap`: both as accessibility images.
fn distant_term_and_reference(
    scene: &Scene,
    occluders: &vkao::scene::Occluders,
    camera: &Camera,
    r_far: f32,
    cap: Option<f32>,
) -> (vkao::float_image::FloatImage, vkao::float_image::FloatImage) {
    let overrides = vkao::params::AoOverrides {
        r_far: Some(r_far),
        terms: Some(vkao::params::AoTerms { local: false, distant: true }),
        ..Default::default()
    };
    let params = AoParams::resolve(&overrides, scene, occluders).unwrap();
    assert_eq!(params.distant_accumulation, DistantAccumulation::Bitmask);
    let device = common::validated_device();
    let mut renderer = Renderer::new(&device, scene, camera.width, camera.height, &params).unwrap();
    renderer.set_occluders(&occluders.spheres, &occluders.facing, &occluders.patches).unwrap();
    renderer.render(camera).unwrap();
    let ao = renderer.read_ao_combined().unwrap();
    drop(renderer);
    common::assert_validation_clean(&device);
    let reference = vkao::reference::render_reference(
        &vkao::reference::ReferenceGeometry::Mesh(scene),
        camera,
        &vkao::reference::ReferenceSettings { rays: 512, r_far: cap, ..Default::default() },
    )
    .unwrap();
    (ao, reference.accessibility)
}

/// Mean occlusion over the 5 × 5 pixels around where `point` projects.
fn occlusion_around(image: &vkao::float_image::FloatImage, camera: &Camera, point: Vec3) -> f32 {
    let (col, row, _) = camera.project(point);
    let (col, row) = (col as i32, row as i32);
    let mut sum = 0.0;
    for dy in -2..=2 {
        for dx in -2..=2 {
            sum += 1.0 - image.at((col + dx) as u32, (row + dy) as u32);
        }
    }
    sum / 25.0
}

/// A wall's surfel levels carry its occlusion across a courtyard: on a floor strip in front of
/// a wall 20 high (r_far 1, so surfel cells of 1, 2, 4 and 8), the distant term alone at 3, 8,
/// 15 and 25 from the wall follows the ray-traced reference capped at the levels' whole reach.
/// The finest level reaches about 4.5 cells; with fewer levels (or a shorter reach) the far
/// receivers see no wall at all.
#[test]
fn surfel_levels_carry_a_wall_across_a_courtyard() {
    if !common::gpu_available() {
        return;
    }
    // The wall faces +x at x = 0 (120 wide, 20 high); the floor strip runs from it to x = 30.
    let obj = "o wall\nv 0 0 -60\nv 0 0 60\nv 0 20 60\nv 0 20 -60\nvn 1 0 0\nf 1//1 3//1 2//1\nf 1//1 4//1 3//1\n\
               o floor\nv 0 0 -2\nv 30 0 -2\nv 30 0 2\nv 0 0 2\nvn 0 1 0\nf 5//2 8//2 7//2\nf 5//2 7//2 6//2\n";
    let r_far = 1.0;
    // The union's whole reach: where the coarsest level's full cells (8 × 8) stop, a fraction
    // (half) of their d_far. The reference is capped there: beyond it nothing occludes, by
    // design (uncapped, the wall at 25 occludes 0.108 where the surfels give 0.060).
    use vkao::scene::occluders::{SURFEL_LEVELS, SURFEL_MASK_REACH};
    let coarsest_radius = (1u32 << (SURFEL_LEVELS - 1)) as f32 * r_far / std::f32::consts::PI.sqrt();
    let reach = SURFEL_MASK_REACH * coarsest_radius / vkao::params::DEFAULT_EPSILON.sqrt();
    let (_dir, scene, occluders) = obj_scene(obj, r_far);
    let camera = Camera::look_at(
        Vec3::new(15.0, 14.0, 22.0),
        Vec3::new(14.0, 0.0, 0.0),
        Vec3::Y,
        45.0,
        0.5,
        200.0,
        240,
        160,
    )
    .unwrap();
    let (ao, reference) = distant_term_and_reference(&scene, &occluders, &camera, r_far, Some(reach));
    assert!(reach > 30.0, "the levels reach {reach}");
    for d in [3.0f32, 8.0, 15.0, 25.0] {
        // Around the floor point at distance d from the wall.
        let floor = Vec3::new(d, 0.0, 0.0);
        let (gpu, traced) =
            (occlusion_around(&ao, &camera, floor), occlusion_around(&reference, &camera, floor));
        // An infinitely wide wall: ½(1 − d/√(d² + h²)).
        let infinite = 0.5 * (1.0 - d / (d * d + 400.0).sqrt());
        println!(
            "wall at {d}: distant occlusion {gpu:.4}, reference capped at {reach:.1}: {traced:.4} \
             (an infinite wall, uncapped: {infinite:.4})"
        );
        assert!(traced > 0.05, "the reference sees the wall at {d} ({traced})");
        assert!((gpu - traced).abs() < 0.2 * traced + 0.01, "at {d}: distant {gpu} vs reference {traced}");
    }
}

/// An open sheet blocks from both sides: a wall of one quad (facing +x, 10 high, 40 wide)
/// stands on a floor that runs on under it to both sides. The floor 3 in front of it and 3
/// behind it gets the same distant occlusion, and both follow the ray-traced reference (which,
/// like the front ND layer, sees a sheet from either side). One-sided patches left the floor
/// behind the wall with none.
#[test]
fn an_open_sheet_occludes_both_of_its_sides() {
    if !common::gpu_available() {
        return;
    }
    let obj = "o wall\nv 0 0 -20\nv 0 0 20\nv 0 10 20\nv 0 10 -20\nvn 1 0 0\nf 1//1 3//1 2//1\nf 1//1 4//1 3//1\n\
               o floor\nv -8 0 -2\nv 8 0 -2\nv 8 0 2\nv -8 0 2\nvn 0 1 0\nf 5//2 8//2 7//2\nf 5//2 7//2 6//2\n";
    let r_far = 1.0;
    let (_dir, scene, occluders) = obj_scene(obj, r_far);
    assert!(occluders.patches.iter().any(|p| p.is_two_sided()), "the wall has no volume: two-sided");
    // Looking down along the wall, so both sides of it are in the picture.
    let camera =
        Camera::look_at(Vec3::new(0.5, 12.0, 14.0), Vec3::ZERO, Vec3::Y, 45.0, 0.5, 100.0, 240, 160).unwrap();
    let (ao, reference) = distant_term_and_reference(&scene, &occluders, &camera, r_far, None);
    let (in_front, behind) = (Vec3::new(3.0, 0.0, 0.0), Vec3::new(-3.0, 0.0, 0.0));
    let (front, back) = (occlusion_around(&ao, &camera, in_front), occlusion_around(&ao, &camera, behind));
    let (traced_front, traced_back) =
        (occlusion_around(&reference, &camera, in_front), occlusion_around(&reference, &camera, behind));
    println!("distant occlusion 3 in front {front:.4}, 3 behind {back:.4}; reference {traced_front:.4}, {traced_back:.4}");
    assert!(traced_back > 0.1, "the reference sees the wall from behind ({traced_back})");
    for (gpu, traced) in [(front, traced_front), (back, traced_back)] {
        assert!((gpu - traced).abs() < 0.2 * traced + 0.01, "distant {gpu} vs reference {traced}");
    }
}

/// Thin objects' patches reach as far as the hand-over to the coarser level: a 3 cm pole in a
/// 25 cm cell has a patch of a few percent of the cell's area, whose reach (a fraction of its
/// d_far, ∝ its radius) ended long before the coarser level took over, so the directions toward
/// the poles and the fence were blocked by neither level there and the floor came out too
/// open. The distant term alone on the built-in poles, against the uncapped reference.
#[test]
fn thin_objects_patches_reach_to_the_coarser_level() {
    if !common::gpu_available() {
        return;
    }
    let r_far = 0.25;
    let args = vkao::scene::OccluderArgs { surfel_spacing: Some(r_far), ..Default::default() };
    let (scene, occluders) = vkao::scene::load_scene_with_occluders("poles", &args).unwrap();
    let camera = Camera::look_at(
        Vec3::new(0.4, 1.0, 2.3),
        Vec3::new(0.0, 0.45, 0.0),
        Vec3::Y,
        45.0,
        0.05,
        40.0,
        160,
        120,
    )
    .unwrap();
    let (ao, reference) = distant_term_and_reference(&scene, &occluders, &camera, r_far, None);
    let (mut signed, mut n) = (0.0, 0);
    for (a, b) in ao.pixels.iter().zip(&reference.pixels) {
        if *b >= 0.0 && *b < 1.0 {
            signed += a - b;
            n += 1;
        }
    }
    let bias = signed / n as f32;
    println!("poles, distant term alone: mean signed error {bias:+.4} over {n} pixels (+: too open)");
    assert!(bias.abs() < POLES_DISTANT_BIAS_BOUND, "the distant term is off by {bias:+.4}");
}

const POLES_DISTANT_BIAS_BOUND: f32 = 0.012;
