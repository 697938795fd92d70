//! The distant pass at reduced resolution (`--distant-resolution half|quarter`): one receiver
//! per block, then the edge-aware upsample. Measured against the full-resolution term of the
//! same frame: close over surfaces, no leaks across silhouettes, and scatter equal to gather
//! (the rasterised block is the receiver evaluated).

mod common;

use glam::Vec3;
use vkao::float_image::FloatImage;
use vkao::params::{
    AoOverrides, AoParams, AoTerms, DistantAccumulation, DistantMode, DistantResolution, LocalMethod,
};
use vkao::renderer::Renderer;
use vkao::scene::camera::Camera;
use vkao::scene::{load_scene_with_occluders, OccluderArgs, Occluders, Scene};

const W: u32 = 256;
const H: u32 = 192;

fn scene() -> (Scene, Occluders, Camera) {
    let (scene, occluders) = load_scene_with_occluders("sphere-on-plane", &OccluderArgs::default()).unwrap();
    // Low and to the side: the sphere's silhouette stands against the floor far behind it.
    let bounds = scene.bounds();
    let eye = bounds.center() + Vec3::new(0.35, 0.12, 0.5) * bounds.diagonal();
    let (near, far) = Camera::planes_for(&bounds, eye);
    let camera = Camera::look_at(eye, bounds.center(), Vec3::Y, 45.0, near, far, W, H).unwrap();
    (scene, occluders, camera)
}

fn params(scene: &Scene, occluders: &Occluders, overrides: AoOverrides) -> AoParams {
    AoParams::resolve(&overrides, scene, occluders).unwrap()
}

struct Frame {
    distant: FloatImage,
    depth: FloatImage,
}

fn render(renderer: &mut Renderer, camera: &Camera, params: &AoParams) -> Frame {
    renderer.set_params(params).unwrap();
    renderer.render(camera).unwrap();
    let [front, _] = renderer.read_nd_layers().unwrap();
    Frame { distant: renderer.read_ao_distant().unwrap(), depth: front.depth }
}

/// Pixels with a surface, and those of them within 2 px of a depth step of more than 10%.
fn masks(depth: &FloatImage) -> (Vec<bool>, Vec<bool>) {
    let at = |x: i64, y: i64| {
        depth.pixels[(y.clamp(0, H as i64 - 1) * W as i64 + x.clamp(0, W as i64 - 1)) as usize]
    };
    let covered: Vec<bool> = depth.pixels.iter().map(|d| *d > 0.0).collect();
    let mut edge = vec![false; covered.len()];
    for y in 0..H as i64 {
        for x in 0..W as i64 {
            let d = at(x, y);
            if d <= 0.0 {
                continue;
            }
            'near: for dy in -2..=2 {
                for dx in -2..=2 {
                    let e = at(x + dx, y + dy);
                    if e > 0.0 && (e - d).abs() > 0.1 * d.min(e) {
                        edge[(y * W as i64 + x) as usize] = true;
                        break 'near;
                    }
                }
            }
        }
    }
    (covered, edge)
}

fn mae(a: &FloatImage, b: &FloatImage, mask: &[bool]) -> f32 {
    let (sum, n) = a
        .pixels
        .iter()
        .zip(&b.pixels)
        .zip(mask)
        .filter(|(_, m)| **m)
        .fold((0.0f64, 0u32), |(s, n), ((x, y), _)| (s + (x - y).abs() as f64, n + 1));
    assert!(n > 100, "too few pixels ({n})");
    (sum / n as f64) as f32
}

#[test]
fn reduced_resolution_follows_the_full_term_and_keeps_silhouettes() {
    if !common::gpu_available() {
        return;
    }
    let (scene, occluders, camera) = scene();
    let device = common::validated_device();
    let base = params(&scene, &occluders, AoOverrides::default());
    let mut renderer = Renderer::new(&device, &scene, W, H, &base).unwrap();
    renderer.set_occluders(&occluders.spheres, &occluders.facing, &occluders.patches).unwrap();
    for accumulation in [DistantAccumulation::Multiply, DistantAccumulation::Bitmask] {
        let with = |resolution| {
            params(
                &scene,
                &occluders,
                AoOverrides {
                    distant_accumulation: Some(accumulation),
                    distant_resolution: Some(resolution),
                    ..Default::default()
                },
            )
        };
        let full = render(&mut renderer, &camera, &with(DistantResolution::Full));
        let (covered, edge) = masks(&full.depth);
        assert!(edge.iter().filter(|e| **e).count() > 200, "the view has silhouettes");
        let occluded = full.distant.pixels.iter().zip(&covered).filter(|(a, c)| **c && **a < 0.95).count();
        assert!(occluded > 1000, "the distant term is not trivially open ({occluded} px)");
        for (resolution, surface_bound, edge_bound) in
            [(DistantResolution::Half, 0.006, 0.02), (DistantResolution::Quarter, 0.012, 0.04)]
        {
            let reduced = render(&mut renderer, &camera, &with(resolution));
            let (surface, silhouette) =
                (mae(&reduced.distant, &full.distant, &covered), mae(&reduced.distant, &full.distant, &edge));
            println!(
                "{accumulation:?} {resolution:?}: MAE vs full {surface:.5}, at silhouettes {silhouette:.5}"
            );
            assert!(surface < surface_bound, "{accumulation:?} {resolution:?}: MAE {surface}");
            assert!(
                silhouette < edge_bound,
                "{accumulation:?} {resolution:?}: MAE at silhouettes {silhouette}"
            );
        }
    }
    drop(renderer);
    common::assert_validation_clean(&device);
}

#[test]
fn reduced_scatter_equals_reduced_gather() {
    if !common::gpu_available() {
        return;
    }
    let (scene, occluders, camera) = scene();
    let device = common::validated_device();
    // Without the falloff a sphere still occludes ε at the edge of its billboard, so a
    // billboard that covered other blocks than those evaluated would show there.
    let with = |distant, accumulation| {
        params(
            &scene,
            &occluders,
            AoOverrides {
                distant: Some(distant),
                distant_accumulation: Some(accumulation),
                distant_resolution: Some(DistantResolution::Quarter),
                falloff: Some(false),
                denoise: Some(false),
                ..Default::default()
            },
        )
    };
    let mut renderer =
        Renderer::new(&device, &scene, W, H, &with(DistantMode::Scatter, DistantAccumulation::Bitmask))
            .unwrap();
    renderer.set_occluders(&occluders.spheres, &occluders.facing, &occluders.patches).unwrap();
    for accumulation in [DistantAccumulation::Bitmask, DistantAccumulation::Add] {
        let scatter = render(&mut renderer, &camera, &with(DistantMode::Scatter, accumulation)).distant;
        let gather = render(&mut renderer, &camera, &with(DistantMode::Gather, accumulation)).distant;
        let worst =
            scatter.pixels.iter().zip(&gather.pixels).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
        // Bitmask: the same bits; a sum: the same terms, added in another order.
        let bound = if accumulation == DistantAccumulation::Bitmask { 0.0 } else { 1e-5 };
        assert!(worst <= bound, "{accumulation:?}: scatter and gather differ by {worst}");
    }
    drop(renderer);
    common::assert_validation_clean(&device);
}

#[test]
fn surfel_planes_bound_the_billboards_in_depth_without_changing_a_bit() {
    if !common::gpu_available() {
        return;
    }
    let (scene, occluders, camera) = scene();
    let params = params(
        &scene,
        &occluders,
        AoOverrides {
            distant_accumulation: Some(DistantAccumulation::Bitmask),
            distant_resolution: Some(DistantResolution::Quarter),
            denoise: Some(false),
            ..Default::default()
        },
    );
    // The same frame with the surfels' planes as their billboards' depth bound (depthClamp)
    // and with every billboard at its far side, as on a device without depthClamp.
    let frame = |options: vkao::gpu::DeviceOptions| {
        let device = vkao::gpu::Device::new(&options).unwrap();
        let mut renderer = Renderer::new(&device, &scene, W, H, &params).unwrap();
        renderer.set_occluders(&occluders.spheres, &occluders.facing, &occluders.patches).unwrap();
        let stats = renderer.render(&camera).unwrap();
        let distant = stats.passes.iter().find(|p| p.name.name() == "distant").unwrap().samples_passed;
        let image = renderer.read_ao_distant().unwrap();
        drop(renderer);
        common::assert_validation_clean(&device);
        (device.info.depth_clamp, distant, image)
    };
    let validated = vkao::gpu::DeviceOptions { validation: true, ..Default::default() };
    let (clamped, planes_passed, planes) = frame(validated.clone());
    let (unclamped, far_passed, far) = frame(vkao::gpu::DeviceOptions { no_depth_clamp: true, ..validated });
    assert!(!unclamped, "no_depth_clamp leaves depthClamp unused");
    assert_eq!(planes.pixels, far.pixels, "the depth bound changed the distant term");
    if let (true, Some(planes_passed), Some(far_passed)) = (clamped, planes_passed, far_passed) {
        // The floor's surfels no longer pass the depth test over the floor's own receivers.
        println!("fragments passing the depth test: planes {planes_passed}, far sides {far_passed}");
        assert!(
            (planes_passed as f64) < 0.8 * far_passed as f64,
            "the planes rejected too little: {planes_passed} against {far_passed}"
        );
    }
}

/// The distant term of a frame is the same bit for bit whichever local term ran before it (or
/// none): the passes share no image, so anything else is a pass reading state it does not own.
/// The upsample's fallback (every block on another surface) once compared similarities that
/// underflow (cos⁸ of nearly perpendicular normals) and picked another block after a local
/// pass with an early depth test: 39 of the default render's pixels moved by up to 0.5.
#[test]
fn the_distant_term_does_not_depend_on_the_local_pass() {
    if !common::gpu_available() {
        return;
    }
    let (scene, occluders) = load_scene_with_occluders("default", &OccluderArgs::default()).unwrap();
    let (width, height) = (512, 384);
    let camera = Camera::framing(&scene.bounds(), width, height, 45.0).unwrap();
    let device = common::validated_device();
    let with = |local: bool, method: LocalMethod| {
        let terms = AoTerms { local, distant: true };
        params(
            &scene,
            &occluders,
            AoOverrides { terms: Some(terms), local_method: Some(method), ..Default::default() },
        )
    };
    let alone = with(false, LocalMethod::Gtao);
    assert_ne!(alone.distant_resolution, DistantResolution::Full, "the default scene's term is reduced");
    let mut renderer = Renderer::new(&device, &scene, width, height, &alone).unwrap();
    renderer.set_occluders(&occluders.spheres, &occluders.facing, &occluders.patches).unwrap();
    let distant = |renderer: &mut Renderer, params: &AoParams| {
        renderer.set_params(params).unwrap();
        renderer.render(&camera).unwrap();
        renderer.read_ao_distant().unwrap().pixels
    };
    let reference = distant(&mut renderer, &alone);
    for method in [LocalMethod::Gtao, LocalMethod::Paper] {
        let after_local = distant(&mut renderer, &with(true, method));
        let moved = reference.iter().zip(&after_local).filter(|(a, b)| a != b).count();
        assert_eq!(moved, 0, "after the {method:?} local term, {moved} pixels of the distant term moved");
    }
    drop(renderer);
    common::assert_validation_clean(&device);
}

/// The upsample and the distant term's denoise shade only pixels with a surface (an early depth
/// test against the front layer, as the local term's passes do): on a SIMD rasteriser a group
/// of background pixels would still run their loops once, and they had cost about as much again
/// as the covered pixels on the default scene (upsample 89 → 46 ms, denoise 87 → 44 ms at
/// 1024×768). Where the device counts the samples passing the test, they are the covered
/// pixels (twice for the denoise's two directions); the background reads fully open.
#[test]
fn reduced_resolution_passes_shade_only_pixels_with_a_surface() {
    if !common::gpu_available() {
        return;
    }
    let (scene, occluders, camera) = scene();
    let device = common::validated_device();
    let quarter = params(
        &scene,
        &occluders,
        AoOverrides { distant_resolution: Some(DistantResolution::Quarter), ..Default::default() },
    );
    assert!(quarter.denoise, "the denoise runs by default");
    let mut renderer = Renderer::new(&device, &scene, W, H, &quarter).unwrap();
    renderer.set_occluders(&occluders.spheres, &occluders.facing, &occluders.patches).unwrap();
    let stats = renderer.render(&camera).unwrap();
    let [front, _] = renderer.read_nd_layers().unwrap();
    let frame = Frame { distant: renderer.read_ao_distant().unwrap(), depth: front.depth };
    drop(renderer);
    common::assert_validation_clean(&device);
    let covered = frame.depth.pixels.iter().filter(|&&d| d > 0.0).count();
    let total = frame.depth.pixels.len();
    assert!(
        covered > total / 10 && covered < total * 9 / 10,
        "the view shows ground and sky ({covered} of {total})"
    );
    for (depth, value) in frame.depth.pixels.iter().zip(&frame.distant.pixels) {
        if *depth <= 0.0 {
            assert_eq!(*value, 1.0, "a background pixel's distant term is not fully open");
        }
    }
    for (pass, directions) in [(vkao::PassId::DistantUpsample, 1), (vkao::PassId::DistantDenoise, 2)] {
        let timing = stats.passes.iter().find(|p| p.name == pass).unwrap_or_else(|| panic!("{pass:?} ran"));
        if let Some(passed) = timing.samples_passed {
            assert_eq!(passed as usize, directions * covered, "{pass:?} shaded pixels without a surface");
        }
    }
}
