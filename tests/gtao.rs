//! The GTAO local term (`--local gtao`) on scenes with a closed form or a ray-traced answer:
//! a flat plane is open, a floor–wall crease follows its integral, with the ND-buffer's back
//! layer as thickness a thin pole casts no halo on the floor behind it (and with narrow
//! thickness, which keeps the boards of shelves solid behind), and an overhang's hidden
//! underside within r_far occludes though its visible top is beyond it; and only pixels with a
//! surface are shaded.

mod common;

use glam::Vec3;
use vkao::float_image::FloatImage;
use vkao::params::{AoParams, GtaoThickness, LocalMethod};
use vkao::reference::{render_reference, ReferenceGeometry, ReferenceSettings};
use vkao::renderer::Renderer;
use vkao::scene::camera::Camera;
use vkao::scene::{builtin_scene, ground_plane, Mesh, Scene};

fn gtao(scene: &Scene, r_far: f32, thickness: GtaoThickness) -> AoParams {
    AoParams {
        r_far,
        local_method: LocalMethod::Gtao,
        gtao_thickness: thickness,
        ..AoParams::defaults_for(scene)
    }
}

fn render_local(scene: &Scene, camera: &Camera, params: &AoParams) -> FloatImage {
    let device = common::validated_device();
    let mut renderer = Renderer::new(&device, scene, camera.width, camera.height, params).unwrap();
    let stats = renderer.render(camera).unwrap();
    let pass = match params.local_method {
        LocalMethod::Gtao => vkao::PassId::Gtao,
        LocalMethod::Paper => vkao::PassId::ImageSpace,
    };
    assert!(stats.passes.iter().any(|p| p.name == pass), "the {pass:?} pass ran");
    let ao = renderer.read_ao_local().unwrap();
    drop(renderer);
    common::assert_validation_clean(&device);
    ao
}

#[test]
fn flat_plane_is_fully_open() {
    if !common::gpu_available() {
        return;
    }
    let scene = Scene {
        source: "plane".into(),
        objects: vec![ground_plane("ground", Vec3::ZERO, 10.0, 8, Vec3::splat(0.8))],
    };
    let camera =
        Camera::look_at(Vec3::new(0.0, 2.0, 4.0), Vec3::ZERO, Vec3::Y, 50.0, 0.05, 40.0, 128, 96).unwrap();
    for thickness in [GtaoThickness::None, GtaoThickness::Layers] {
        let ao = render_local(&scene, &camera, &gtao(&scene, 1.0, thickness));
        let darkest = ao.pixels.iter().copied().fold(1.0f32, f32::min);
        assert!(darkest > 0.99, "{thickness:?}: a flat plane occludes itself ({darkest})");
    }
}

/// Capped AO on a floor at distance `x` from an infinite wall (see tests/image_space.rs).
fn crease_occlusion(x: f32, r_far: f32) -> f32 {
    let a = (x / r_far).min(1.0);
    (a.acos() - a * (1.0 - a * a).sqrt()) / std::f32::consts::PI
}

fn quad(name: &str, origin: Vec3, u: Vec3, v: Vec3) -> Mesh {
    let n = u.cross(v).normalize();
    Mesh {
        name: name.into(),
        positions: vec![origin, origin + u, origin + u + v, origin + v],
        normals: vec![n; 4],
        indices: vec![0, 1, 2, 0, 2, 3],
        albedo: Vec3::splat(0.8),
    }
}

#[test]
fn floor_wall_crease_matches_integrated_ao() {
    if !common::gpu_available() {
        return;
    }
    let floor = quad("floor", Vec3::new(0.0, 0.0, 6.0), Vec3::X * 6.0, Vec3::NEG_Z * 12.0);
    let wall = quad("wall", Vec3::new(0.0, 0.0, -6.0), Vec3::Y * 6.0, Vec3::Z * 12.0);
    let scene = Scene { source: "crease".into(), objects: vec![floor, wall] };
    let r_far = 0.5;
    let camera = Camera::look_at(
        Vec3::new(2.2, 1.6, 0.0),
        Vec3::new(0.3, 0.0, 0.0),
        Vec3::Y,
        50.0,
        0.05,
        30.0,
        256,
        192,
    )
    .unwrap();
    let ao = render_local(&scene, &camera, &gtao(&scene, r_far, GtaoThickness::None));
    let errors: Vec<f32> = (0..24)
        .map(|i| {
            let x = 0.02 + i as f32 * 0.03;
            let (col, row, _) = camera.project(Vec3::new(x, 0.0, 0.0));
            (ao.at(col as u32, row as u32) - (1.0 - crease_occlusion(x, r_far))).abs()
        })
        .collect();
    let mean = errors.iter().sum::<f32>() / errors.len() as f32;
    let max = errors.iter().cloned().fold(0.0, f32::max);
    println!("gtao crease: mean |error| {mean:.4}, max {max:.4}");
    // Measured on lavapipe: mean 0.0104, max 0.036; the bound is a little above it.
    assert!(mean < GTAO_CREASE_MEAN_BOUND, "mean error {mean}");
}

const GTAO_CREASE_MEAN_BOUND: f32 = 0.015;

/// Mean |error| and mean signed error (+: too open) of GTAO's local term with each thickness
/// (none, layers, narrow) against the capped reference, over its covered pixels; 160 × 120
/// pixels from `eye` toward `target`.
fn errors_by_thickness(scene: &Scene, eye: Vec3, target: Vec3, r_far: f32) -> [(f32, f32); 3] {
    let camera = Camera::look_at(eye, target, Vec3::Y, 45.0, 0.05, 20.0, 160, 120).unwrap();
    let reference = render_reference(
        &ReferenceGeometry::Mesh(scene),
        &camera,
        &ReferenceSettings { rays: 256, r_far: Some(r_far), ..ReferenceSettings::default() },
    )
    .unwrap();
    [GtaoThickness::None, GtaoThickness::Layers, GtaoThickness::Narrow].map(|thickness| {
        let ao = render_local(scene, &camera, &gtao(scene, r_far, thickness));
        let (mut absolute, mut signed, mut n) = (0.0, 0.0, 0);
        for (i, (a, b)) in ao.pixels.iter().zip(&reference.accessibility.pixels).enumerate() {
            if reference.mask[i] {
                absolute += (a - b).abs();
                signed += a - b;
                n += 1;
            }
        }
        (absolute / n as f32, signed / n as f32)
    })
}

/// A thin square pole standing on a floor, seen from the side: on the floor behind it (from
/// the camera), classic GTAO takes the pole to be infinitely thick and darkens a band (a halo);
/// with the back layer as thickness the floor stays as open as the reference says, and so it
/// does with narrow thickness (a pole is narrow on screen).
#[test]
fn thin_pole_casts_no_halo_with_layer_thickness() {
    if !common::gpu_available() {
        return;
    }
    let mut scene = builtin_scene("poles").unwrap();
    scene.objects.truncate(2); // the floor and the poles, not the fence
    let [none, layers, narrow] =
        errors_by_thickness(&scene, Vec3::new(0.0, 0.5, 1.6), Vec3::new(0.0, 0.3, -0.6), 0.25).map(|e| e.0);
    println!(
        "thin poles: mean |error| against the reference: thickness none {none:.4}, layers {layers:.4}, narrow {narrow:.4}"
    );
    assert!(layers < 0.6 * none, "layer thickness did not remove the halo: {layers} vs {none}");
    assert!(narrow < 0.6 * none, "narrow thickness did not remove the halo: {narrow} vs {none}");
}

/// The built-in blocks seen close up (r_far 1): the upper block's side faces a slab 0.4 away,
/// 0.3 deep along the camera's rays and so thick for its distance. Taken as infinitely thick,
/// the slab's shadow goes on behind it, where the reference sees open space; layer thickness
/// (the default beside the distant term) bounds it by its back face, however thick.
#[test]
fn thick_blocks_are_bounded_by_their_back_faces_with_layer_thickness() {
    if !common::gpu_available() {
        return;
    }
    let scene = builtin_scene("blocks").unwrap();
    let [none, layers, _] =
        errors_by_thickness(&scene, Vec3::new(0.9, 1.0, 1.4), Vec3::new(0.0, 0.4, 0.0), 1.0).map(|e| e.0);
    println!("blocks: mean |error| against the reference: thickness none {none:.4}, layers {layers:.4}");
    assert!(
        layers < THICK_BLOCKS_ERROR_SHARE * none,
        "layer thickness left the blocks unbounded: {layers} vs {none}"
    );
}

/// Measured on lavapipe: none 0.053, layers 0.025 (0.039 when thick taps were taken as
/// infinitely thick under layer thickness too).
const THICK_BLOCKS_ERROR_SHARE: f32 = 0.6;

/// The built-in shelves seen from the front: each board is as thin along the camera's rays as
/// a pole, but it goes on, hidden, to the back panel. Layer thickness leaves the hidden part
/// open and the cells far too bright; narrow thickness takes a board, wide on screen, as solid
/// behind, as classic GTAO does.
#[test]
fn hidden_boards_stay_solid_with_narrow_thickness() {
    if !common::gpu_available() {
        return;
    }
    let scene = builtin_scene("shelves").unwrap();
    let [none, layers, narrow] =
        errors_by_thickness(&scene, Vec3::new(0.9, 1.0, 1.5), Vec3::new(0.0, 0.55, -0.05), 0.3).map(|e| e.1);
    println!("shelves: mean signed error (+: too open): thickness none {none:.4}, layers {layers:.4}, narrow {narrow:.4}");
    // Measured on lavapipe: none 0.017, layers 0.056, narrow 0.028.
    assert!(
        narrow < NARROW_SHELVES_BIAS_SHARE * layers,
        "narrow leaves the hidden boards open: {narrow} vs layers {layers}"
    );
    assert!(narrow < none + 0.02, "narrow is much brighter than infinite thickness: {narrow} vs {none}");
}

const NARROW_SHELVES_BIAS_SHARE: f32 = 0.75;

/// A cell of the built-in shelves seen straight from the front, at the centre of its back
/// panel: the cell's four walls (30 cm apart, 35 cm deep) are seen edge-on, a few pixels each,
/// yet they hide most of the receiver's hemisphere. With r_far 0.3 below the cell's depth the
/// capped AO has a closed form: a ray at angle θ from the normal, azimuth φ, stays open iff
/// sin θ < (a / r_far) / max(|cos φ|, |sin φ|), a = 0.15 the half-width; cosine-weighted,
/// accessibility = (a / r_far)² · (4/π) · ∫₀^{π/4} sec² φ dφ = 0.25 · 4/π = 0.318.
#[test]
fn walls_seen_edge_on_occlude_a_shelf_cell() {
    if !common::gpu_available() {
        return;
    }
    let scene = builtin_scene("shelves").unwrap();
    // The middle cell's centre: x 0, y 0.6; its back panel's face at z = -0.185.
    let camera = Camera::look_at(
        Vec3::new(0.0, 0.6, 1.6),
        Vec3::new(0.0, 0.6, -0.05),
        Vec3::Y,
        45.0,
        0.05,
        20.0,
        160,
        120,
    )
    .unwrap();
    let r_far = 0.3;
    let half_width: f32 = 0.15;
    let expected = (half_width / r_far).powi(2) * 4.0 / std::f32::consts::PI;
    let (col, row, _) = camera.project(Vec3::new(0.0, 0.6, -0.185));
    let (col, row) = (col as u32, row as u32);
    let centre_with = |gtao_crossing: bool| {
        let params = AoParams { r_far, gtao_crossing, ..AoParams::defaults_for(&scene) };
        let ao = render_local(&scene, &camera, &params);
        let mut sum = 0.0;
        for y in row - 5..=row + 5 {
            for x in col - 5..=col + 5 {
                sum += ao.at(x, y);
            }
        }
        sum / 121.0
    };
    let centre = centre_with(true);
    let without = centre_with(false);
    println!("shelf cell centre: gtao {centre:.4} ({without:.4} with --gtao-crossing off), closed form {expected:.4}");
    // Measured on lavapipe: 0.315. Without the search for the wall's r_far crossing between
    // taps 0.683 (the taps land before the wall or on its part beyond r_far), with the search
    // to the nearest pixel only 0.390 (a wall seen edge-on steps 11 cm in depth per pixel).
    assert!((centre - expected).abs() < 0.03, "gtao {centre} vs closed form {expected}");
    // The switch selects the pipeline specialised without the search.
    assert!(without > expected + 0.2, "--gtao-crossing off still searches: {without}");
}

/// A ball floating just above a floor, seen from straight above: on the floor just outside its
/// silhouette, the ball's visible top is beyond r_far, but its hidden underside is within it.
/// The capped reference counts the underside; a tap is taken as its measured stretch (front
/// to back layer) clipped to the r_far sphere, so the floor there is not left open.
#[test]
fn hidden_underside_of_an_overhang_occludes() {
    if !common::gpu_available() {
        return;
    }
    let ball = vkao::scene::uv_sphere("ball", Vec3::ZERO, 1.0, 96, 192, Vec3::splat(0.8));
    let floor = ground_plane("floor", Vec3::new(0.0, -1.1, 0.0), 6.0, 8, Vec3::splat(0.8));
    let scene = Scene { source: "overhang".into(), objects: vec![ball, floor] };
    // Far away with a narrow field of view, so the floor just outside the ball is visible.
    let camera =
        Camera::look_at(Vec3::new(0.0, 30.0, 0.0), Vec3::ZERO, Vec3::Z, 10.0, 1.0, 60.0, 256, 256).unwrap();
    // Nearest hidden point of the ball from a floor point 1.2 from its axis: 0.63 away; the
    // nearest visible one (the silhouette): 1.12.
    let r_far = 0.8;
    let reference = render_reference(
        &ReferenceGeometry::Mesh(&scene),
        &camera,
        &ReferenceSettings { rays: 512, r_far: Some(r_far), ..ReferenceSettings::default() },
    )
    .unwrap();
    let ao = render_local(&scene, &camera, &gtao(&scene, r_far, GtaoThickness::None));
    let (mut gpu, mut traced) = (0.0, 0.0);
    let ring = 32;
    for i in 0..ring {
        let angle = std::f32::consts::TAU * i as f32 / ring as f32;
        let (col, row, _) = camera.project(Vec3::new(1.2 * angle.cos(), -1.1, 1.2 * angle.sin()));
        gpu += 1.0 - ao.at(col as u32, row as u32);
        traced += 1.0 - reference.accessibility.at(col as u32, row as u32);
    }
    let (gpu, traced) = (gpu / ring as f32, traced / ring as f32);
    println!("overhang: mean occlusion on the ring: gtao {gpu:.4}, reference {traced:.4}");
    assert!(traced > 0.05, "the reference sees the underside ({traced})");
    // Measured on lavapipe: gtao 0.124, reference 0.155. Skipping every tap whose front point
    // is beyond r_far (as before the clipped stretch) gives 0: the slice taps cannot reach all
    // of the hidden underside, but they must see it, and never more than is there.
    assert!(gpu > 0.45 * traced && gpu < 1.2 * traced, "gtao {gpu} vs reference {traced}");
}

/// The pass shades only pixels with a surface (an early depth test against the front layer),
/// and so does the denoise of the local term:
/// on a SIMD rasteriser a group of background pixels would otherwise still run every loop of
/// the shader once. The samples passing its depth test, where the device counts them, are the
/// covered pixels; the background reads fully open.
#[test]
fn only_pixels_with_a_surface_are_shaded() {
    if !common::gpu_available() {
        return;
    }
    let scene = builtin_scene("sphere-on-plane").unwrap();
    let camera = Camera::look_at(
        Vec3::new(0.0, 0.6, 3.0),
        Vec3::new(0.0, 0.9, 0.0),
        Vec3::Y,
        45.0,
        0.05,
        40.0,
        96,
        72,
    )
    .unwrap();
    let mut params = gtao(&scene, 0.5, GtaoThickness::Layers);
    params.guard_band = 0.0;
    let device = common::validated_device();
    let mut renderer = Renderer::new(&device, &scene, camera.width, camera.height, &params).unwrap();
    let stats = renderer.render(&camera).unwrap();
    let gtao_pass = stats.passes.iter().find(|p| p.name == vkao::PassId::Gtao).expect("the gtao pass ran");
    let front = renderer.read_nd_layer(vkao::passes::NdLayer::Front).unwrap();
    let ao = renderer.read_ao_local().unwrap();
    drop(renderer);
    common::assert_validation_clean(&device);
    let covered = front.depth.pixels.iter().filter(|&&d| d > 0.0).count();
    let total = front.depth.pixels.len();
    assert!(
        covered > total / 10 && covered < total * 9 / 10,
        "the view shows ground and sky ({covered} of {total})"
    );
    for (depth, value) in front.depth.pixels.iter().zip(&ao.pixels) {
        if *depth <= 0.0 {
            assert_eq!(*value, 1.0, "a background pixel is not fully open");
        }
    }
    if let Some(passed) = gtao_pass.samples_passed {
        assert_eq!(
            passed as usize, covered,
            "the gtao pass's depth test let pixels without a surface through"
        );
    }
    // The denoise pass filters the local term the same way, in two directions.
    let denoise =
        stats.passes.iter().find(|p| p.name == vkao::PassId::Denoise).expect("the denoise pass ran");
    if let Some(passed) = denoise.samples_passed {
        assert_eq!(passed as usize, 2 * covered, "the denoise pass filtered pixels without a surface");
    }
}

/// `--pattern-seed` reaches the GTAO term: the same seed gives the same frame bit for bit,
/// another seed another rotation and jitter at every pixel, and frames of several seeds average
/// toward the reference (the noise of different seeds is independent). On the built-in
/// molecule, whose error is mostly that noise: atoms a few pixels wide, AO that changes from
/// pixel to pixel.
#[test]
fn pattern_seeds_give_independent_noise_that_averages_out() {
    if !common::gpu_available() {
        return;
    }
    let (scene, camera) = molecule_at_small_discs();
    // The budget's slices alone: the boost's extra slices leave less noise to measure (and
    // more pixels whose half-float value two seeds round alike).
    let params = AoParams { gtao_slice_boost: 1, ..AoParams::defaults_for(&scene) };
    let (reference, covered) = capped_reference(&scene, &camera, params.r_far);
    let frames: Vec<FloatImage> = [1, 1, 2, 3, 4]
        .map(|seed| render_local(&scene, &camera, &AoParams { pattern_seed: seed, ..params.clone() }))
        .into();
    assert_eq!(frames[0].pixels, frames[1].pixels, "the same seed gave another frame");
    assert!(covered.len() > 2000, "the molecule fills too little of the view ({})", covered.len());
    let changed = covered.iter().filter(|&&i| frames[0].pixels[i] != frames[2].pixels[i]).count();
    assert!(changed * 4 > covered.len() * 3, "seed 2 changed only {changed} of {} pixels", covered.len());
    let single = mean_error(|i| frames[0].pixels[i], &reference, &covered);
    let averaged = mean_error(
        |i| (frames[0].pixels[i] + frames[2].pixels[i] + frames[3].pixels[i] + frames[4].pixels[i]) / 4.0,
        &reference,
        &covered,
    );
    println!("globule: mean |error| of one seed {single:.4}, of four seeds averaged {averaged:.4}");
    assert!(
        averaged < SEED_AVERAGE_ERROR_SHARE * single,
        "four seeds averaged {averaged} against one {single}: their noise is not independent"
    );
}

/// Measured on lavapipe: one seed 0.0255, four averaged 0.0206 (0.81x); identical seeds would
/// give 1x, and so would a seed that left GTAO's noise where it was.
const SEED_AVERAGE_ERROR_SHARE: f32 = 0.9;

/// An `r_far` far larger than the scene is a user's way of asking for uncapped AO. Its disc
/// then spans more than the frame, and spread over it every tap but the first fell off the
/// frame: the local term came out open (GTAO's mean occlusion 0.000 against the reference's 0.200
/// here). The disc is now no wider than the distance to the frame's farthest corner, so the
/// taps stay where the geometry is, for GTAO and for the paper's pass alike.
#[test]
fn r_far_beyond_the_scene_still_occludes() {
    if !common::gpu_available() {
        return;
    }
    let floor = quad("floor", Vec3::new(-3.0, 0.0, 3.0), Vec3::X * 6.0, Vec3::NEG_Z * 6.0);
    let wall = quad("wall", Vec3::new(-3.0, 0.0, -3.0), Vec3::X * 6.0, Vec3::Y * 3.0);
    let scene = Scene { source: "corner".into(), objects: vec![floor, wall] };
    let camera = Camera::look_at(
        Vec3::new(0.0, 2.0, 3.5),
        Vec3::new(0.0, 0.3, -2.0),
        Vec3::Y,
        50.0,
        0.05,
        30.0,
        128,
        96,
    )
    .unwrap();
    let r_far = 1.0e6;
    let reference = render_reference(
        &ReferenceGeometry::Mesh(&scene),
        &camera,
        &ReferenceSettings { rays: 128, r_far: Some(r_far), ..ReferenceSettings::default() },
    )
    .unwrap();
    let mean_occlusion = |ao: &FloatImage| {
        let covered: Vec<f32> =
            ao.pixels.iter().zip(&reference.mask).filter(|(_, &m)| m).map(|(a, _)| 1.0 - a).collect();
        covered.iter().sum::<f32>() / covered.len() as f32
    };
    let expected = mean_occlusion(&reference.accessibility);
    for method in [LocalMethod::Gtao, LocalMethod::Paper] {
        let params = AoParams { r_far, local_method: method, ..AoParams::defaults_for(&scene) };
        let found = mean_occlusion(&render_local(&scene, &camera, &params));
        println!("r_far {r_far:e}, {method:?}: mean occlusion {found:.3}, reference {expected:.3}");
        assert!(
            found > 0.5 * expected,
            "{method:?}: the local term is left open ({found} against {expected})"
        );
    }
}

/// The ray-traced local term's reference for `camera` (512 rays, capped at `r_far`), and its
/// covered pixels.
fn capped_reference(scene: &Scene, camera: &Camera, r_far: f32) -> (FloatImage, Vec<usize>) {
    let reference = render_reference(
        &ReferenceGeometry::Mesh(scene),
        camera,
        &ReferenceSettings { rays: 512, r_far: Some(r_far), ..ReferenceSettings::default() },
    )
    .unwrap();
    let covered = (0..reference.mask.len()).filter(|&i| reference.mask[i]).collect();
    (reference.accessibility, covered)
}

/// Mean |value(i) − reference| over the covered pixels i.
fn mean_error(value: impl Fn(usize) -> f32, reference: &FloatImage, covered: &[usize]) -> f32 {
    covered.iter().map(|&i| (value(i) - reference.pixels[i]).abs()).sum::<f32>() / covered.len() as f32
}

/// The built-in molecule seen whole at 160×120 (the seeds test's view): atoms a few pixels wide,
/// r_far discs of a few pixels, where the denoise filters at its narrowest.
fn molecule_at_small_discs() -> (Scene, Camera) {
    let (scene, _) =
        vkao::scene::load_scene_with_occluders("globule", &vkao::scene::OccluderArgs::default()).unwrap();
    let bounds = scene.bounds();
    let centre = bounds.center();
    let eye = centre + Vec3::new(0.35, 0.3, 1.0).normalize() * 0.9 * bounds.diagonal();
    let camera = Camera::look_at(
        eye,
        centre,
        Vec3::Y,
        45.0,
        0.05 * bounds.diagonal(),
        4.0 * bounds.diagonal(),
        160,
        120,
    )
    .unwrap();
    (scene, camera)
}

/// `--gtao-slice-boost`: where the r_far disc is too small for the denoise to filter at its
/// full width, the pass takes more slices, and the denoised term comes closer to the
/// reference; with the boost planted out (or the extra slices no better than the budget's), the
/// two errors are the same.
#[test]
fn more_slices_where_the_denoise_is_narrow_bring_the_term_closer_to_the_reference() {
    if !common::gpu_available() {
        return;
    }
    let (scene, camera) = molecule_at_small_discs();
    let params = AoParams::defaults_for(&scene);
    let (reference, covered) = capped_reference(&scene, &camera, params.r_far);
    let error = |boost: u32| {
        let ao = render_local(&scene, &camera, &AoParams { gtao_slice_boost: boost, ..params.clone() });
        mean_error(|i| ao.pixels[i], &reference, &covered)
    };
    let (budget, boosted) = (error(1), error(vkao::params::DEFAULT_GTAO_SLICE_BOOST));
    println!("globule at 160x120: mean |error| with the budget's slices {budget:.4}, boosted {boosted:.4}");
    assert!(
        boosted < BOOSTED_ERROR_SHARE * budget,
        "boosted {boosted} against {budget}: the extra slices did not reduce the noise"
    );
}

/// Measured on lavapipe: 0.0255 → 0.0194 (0.76x); without the boost the two are equal.
const BOOSTED_ERROR_SHARE: f32 = 0.85;

/// The boost leaves every pixel whose disc the denoise filters at full width as it was, bit for
/// bit, and changes most occluded pixels with a smaller disc: a floor running from the camera to
/// far away has both.
#[test]
fn slices_are_boosted_only_where_the_disc_is_small() {
    if !common::gpu_available() {
        return;
    }
    let floor = quad("floor", Vec3::new(-20.0, 0.0, 2.0), Vec3::X * 40.0, Vec3::NEG_Z * 60.0);
    let mut objects = vec![floor];
    // Walls standing on the floor, near and far, so every distance has occlusion to estimate.
    for k in 0..12 {
        let z = -1.0 - 4.5 * k as f32;
        let x = if k % 2 == 0 { -1.2 } else { 1.2 };
        objects.push(quad(&format!("wall{k}"), Vec3::new(x - 0.8, 0.0, z), Vec3::X * 1.6, Vec3::Y * 1.2));
    }
    let scene = Scene { source: "receding floor".into(), objects };
    let camera = Camera::look_at(
        Vec3::new(0.0, 1.5, 3.0),
        Vec3::new(0.0, 0.0, -12.0),
        Vec3::Y,
        50.0,
        0.05,
        100.0,
        160,
        120,
    )
    .unwrap();
    let params = AoParams { r_far: 1.0, ..AoParams::defaults_for(&scene) };
    let raw_and_depth = |boost: u32| {
        let device = common::validated_device();
        let params = AoParams { gtao_slice_boost: boost, ..params.clone() };
        let mut renderer = Renderer::new(&device, &scene, camera.width, camera.height, &params).unwrap();
        renderer.render(&camera).unwrap();
        let wanted = vkao::renderer::TargetSet {
            ao_local_raw: true,
            nd_layers: true,
            ..vkao::renderer::TargetSet::NONE
        };
        let frame = renderer.read_back(wanted).unwrap();
        drop(renderer);
        common::assert_validation_clean(&device);
        (frame.ao_local_raw.unwrap(), frame.nd_front.unwrap().depth)
    };
    let (budget, depth) = raw_and_depth(1);
    let (boosted, _) = raw_and_depth(vkao::params::DEFAULT_GTAO_SLICE_BOOST);
    let disc_px = |i: usize| params.r_far * camera.pixel_focal() / depth.pixels[i];
    let full = vkao::passes::gtao::FULL_FILTER_DISC_PX;
    let (mut wide, mut wide_changed, mut small, mut small_changed) = (0, 0, 0, 0);
    // Occluded pixels only: an open one reads 1 whatever its slices.
    for i in (0..depth.pixels.len()).filter(|&i| depth.pixels[i] > 0.0 && budget.pixels[i] < 0.99) {
        let changed = budget.pixels[i] != boosted.pixels[i];
        // Clear of the threshold either way, so the GPU's and the CPU's rounding agree.
        if disc_px(i) > 1.05 * full {
            wide += 1;
            wide_changed += changed as usize;
        } else if disc_px(i) < 0.8 * full {
            small += 1;
            small_changed += changed as usize;
        }
    }
    println!("receding floor, occluded pixels: {wide_changed} of {wide} with a wide disc changed, {small_changed} of {small} with a small one");
    assert!(
        wide > 300 && small > 300,
        "the view lacks occluded pixels of one kind ({wide} wide, {small} small)"
    );
    assert_eq!(wide_changed, 0, "pixels the denoise filters at full width took more slices");
    assert!(small_changed * 2 > small, "only {small_changed} of {small} small-disc pixels took more slices");
}
