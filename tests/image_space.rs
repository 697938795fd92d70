//! Image-space AO pass (paper §4) against analytic and numerically integrated ground truth.

mod common;

use glam::Vec3;
use vkao::float_image::FloatImage;
use vkao::params::{AoParams, LocalMethod, OccluderLayers, PatternMode};
use vkao::renderer::Renderer;
use vkao::scene::camera::Camera;
use vkao::scene::{builtin_scene, Mesh, Scene};

/// A flat grid from `origin` spanned by `u` and `v`, facing `u × v` (counter-clockwise).
fn grid(name: &str, origin: Vec3, u: Vec3, v: Vec3, cells: u32) -> Mesh {
    let normal = u.cross(v).normalize();
    let side = cells + 1;
    let mut positions = Vec::new();
    for j in 0..side {
        for i in 0..side {
            positions.push(origin + u * (i as f32 / cells as f32) + v * (j as f32 / cells as f32));
        }
    }
    let mut indices = Vec::new();
    for j in 0..cells {
        for i in 0..cells {
            let a = j * side + i;
            indices.extend([a, a + 1, a + side, a + 1, a + side + 1, a + side]);
        }
    }
    Mesh {
        name: name.into(),
        normals: vec![normal; positions.len()],
        positions,
        indices,
        albedo: Vec3::splat(0.8),
    }
}

/// Local accessibility and front-layer depth.
fn render_ao_and_depth(scene: &Scene, camera: &Camera, params: &AoParams) -> (FloatImage, FloatImage) {
    let device = common::validated_device();
    let mut renderer = Renderer::new(&device, scene, camera.width, camera.height, params).unwrap();
    renderer.render(camera).unwrap();
    let ao = renderer.read_ao_local().unwrap();
    let depth = renderer.read_nd_layer(vkao::passes::NdLayer::Front).unwrap().depth;
    drop(renderer);
    common::assert_validation_clean(&device);
    (ao, depth)
}

fn render_ao(scene: &Scene, camera: &Camera, params: &AoParams) -> FloatImage {
    render_ao_and_depth(scene, camera, params).0
}

/// The paper's image-space term (this file's subject), with every other parameter default.
/// The paper's term without a guard band: the pinned values here predate the band, whose own
/// effect is tested in tests/guard_band.rs (it moves the per-pixel noise with the frame).
fn params_with(scene: &Scene, r_far: f32) -> AoParams {
    AoParams { r_far, local_method: LocalMethod::Paper, guard_band: 0.0, ..AoParams::defaults_for(scene) }
}

#[test]
fn flat_plane_does_not_occlude_itself() {
    if !common::gpu_available() {
        return;
    }
    let scene = Scene {
        source: "plane".into(),
        objects: vec![grid("floor", Vec3::new(-8.0, 0.0, 8.0), Vec3::X * 16.0, Vec3::NEG_Z * 16.0, 16)],
    };
    // Looking down at an angle, so depth varies across the image.
    let camera =
        Camera::look_at(Vec3::new(0.0, 3.0, 3.0), Vec3::ZERO, Vec3::Y, 50.0, 0.1, 50.0, 128, 96).unwrap();
    // Both placements of the sample spheres: on the surface (default) and tangent (paper).
    for pushback in [0.0, 1.0] {
        let ao = render_ao(&scene, &camera, &AoParams { pushback, ..params_with(&scene, 1.0) });
        let mut worst: f32 = 1.0;
        for row in 4..92 {
            for col in 4..124 {
                worst = worst.min(ao.at(col, row));
            }
        }
        println!("flat plane, pushback {pushback}: lowest accessibility {worst}");
        assert!(worst >= 0.99, "a flat plane occluded itself: {worst}");
    }
}

/// Pins of the local term (seed 1), measured on lavapipe; the output is deterministic for a
/// seed, and other devices differ from it by rounding only. `_PAPER`: the paper's shared
/// pattern without denoising (`--pattern fixed --denoise off`); the others: the defaults.
const PIN_MAE: f32 = 0.005;
const CREASE_PINNED: &[f32] = &[
    0.5952, 0.5747, 0.5986, 0.6323, 0.6650, 0.7217, 0.7471, 0.7935, 0.8135, 0.8525, 0.8892, 0.9053, 0.9351,
    0.9614, 0.9727, 0.9902, 0.9976, 0.9995, 0.9995, 0.9995, 0.9995, 0.9995, 0.9995, 0.9995,
];
const SPHERE_ON_PLANE_PINNED: &[f32] = &[
    0.4644, 0.4897, 0.6304, 0.7539, 0.4529, 0.5146, 0.7861, 0.4629, 0.6406, 0.8120, 0.6689, 0.7036, 0.7607,
    0.7314, 0.7485, 0.6626, 0.7642, 0.7881, 0.7324, 0.8115, 0.7378, 0.7539, 0.7373, 0.6899, 0.7520, 0.8232,
    0.7085, 0.6572, 0.7661, 0.6968, 0.7446, 0.8579, 0.6836, 0.7095, 0.8247, 0.7422, 0.6855, 0.7539, 0.7729,
    0.6113, 0.7236, 0.7358, 0.6348, 0.6748, 0.7656, 0.7490, 0.6113, 0.7017, 0.6226, 0.6792, 0.7739, 0.7495,
    0.6416, 0.7036, 0.7764, 0.6641, 0.7852, 0.7788, 0.6357, 0.8042, 0.7354, 0.7075, 0.6919, 0.7612, 0.6860,
    0.7090, 0.6577, 0.6538, 0.7422, 0.5151, 0.6597, 0.7710, 0.3821, 0.4419, 0.7603,
];
const CREASE_PINNED_PAPER: &[f32] = &[
    0.4724, 0.4309, 0.6582, 0.6919, 0.6958, 0.7354, 0.7612, 0.8198, 0.8315, 0.8579, 0.8818, 0.8960, 0.9155,
    0.9604, 0.9849, 0.9883, 1.0000, 1.0000, 1.0000, 1.0000, 1.0000, 1.0000, 1.0000, 1.0000,
];
const SPHERE_ON_PLANE_PINNED_PAPER: &[f32] = &[
    0.0000, 0.8008, 0.6519, 0.7402, 0.1917, 0.8589, 0.6401, 0.0134, 0.3411, 0.9482, 0.9380, 0.9370, 0.9561,
    0.9600, 0.9702, 0.0833, 0.9604, 0.9482, 0.9658, 0.8804, 0.9458, 0.1088, 0.9355, 0.9644, 0.7329, 0.7837,
    0.9214, 0.2150, 0.9238, 0.6021, 0.8115, 0.9966, 0.8413, 0.8096, 0.3613, 0.8164, 0.6689, 0.8135, 0.3049,
    0.6948, 0.7749, 0.2766, 0.4326, 0.7168, 0.8208, 0.3313, 0.7622, 0.8892, 0.7085, 0.8862, 0.3435, 0.8608,
    0.6655, 0.8740, 0.9453, 0.5361, 0.2610, 0.9741, 0.3472, 0.9292, 0.8540, 0.9746, 0.9995, 0.9658, 0.9746,
    0.9316, 0.9604, 0.9995, 0.8770, 0.0000, 0.4160, 0.9097, 0.0253, 0.6025, 0.8994,
];

/// Capped AO on a floor at distance `x` from an infinite wall: with cosine-weighted
/// directions projected to the unit disc (uniform), a ray reaches the wall within `r_far` iff
/// its component toward the wall is ≥ x / r_far, a circular segment of the disc.
fn crease_occlusion(x: f32, r_far: f32) -> f32 {
    let a = (x / r_far).min(1.0);
    (a.acos() - a * (1.0 - a * a).sqrt()) / std::f32::consts::PI
}

#[test]
fn floor_wall_crease_matches_integrated_ao() {
    if !common::gpu_available() {
        return;
    }
    // Floor y = 0 for x in [0, 6]; wall x = 0 facing +x, 6 high; both 12 deep in z.
    let floor = grid("floor", Vec3::new(0.0, 0.0, 6.0), Vec3::X * 6.0, Vec3::NEG_Z * 12.0, 24);
    let wall = grid("wall", Vec3::new(0.0, 0.0, -6.0), Vec3::Y * 6.0, Vec3::Z * 12.0, 24);
    let scene = Scene { source: "crease".into(), objects: vec![floor, wall] };
    let r_far = 0.5;
    let (w, h) = (256, 192);
    let camera =
        Camera::look_at(Vec3::new(2.2, 1.6, 0.0), Vec3::new(0.3, 0.0, 0.0), Vec3::Y, 50.0, 0.05, 30.0, w, h)
            .unwrap();
    // Along the floor, across r_far and beyond: x from 0.02 to 0.71.
    let profile = |params: &AoParams| -> (Vec<f32>, Vec<f32>) {
        let ao = render_ao(&scene, &camera, params);
        (0..24)
            .map(|i| {
                let x = 0.02 + i as f32 * 0.03;
                let (col, row, _) = camera.project(Vec3::new(x, 0.0, 0.0));
                let gpu = ao.at(col as u32, row as u32);
                (gpu, (gpu - (1.0 - crease_occlusion(x, r_far))).abs())
            })
            .unzip()
    };
    let defaults = params_with(&scene, r_far);
    let paper = AoParams { pattern: PatternMode::Fixed, denoise: false, ..defaults.clone() };
    let raw = AoParams { denoise: false, ..defaults.clone() };
    let (values, errors) = profile(&defaults);
    let (paper_values, paper_errors) = profile(&paper);
    let (_, raw_errors) = profile(&raw);
    common::assert_pinned("crease", &values, CREASE_PINNED, PIN_MAE);
    common::assert_pinned("crease (paper)", &paper_values, CREASE_PINNED_PAPER, PIN_MAE);
    let mean = |e: &[f32]| e.iter().sum::<f32>() / e.len() as f32;
    let max = |e: &[f32]| e.iter().cloned().fold(0.0, f32::max);
    // The crease itself: the 8 points within 0.25 of the wall, where AO changes fastest.
    let near = |e: &[f32]| mean(&e[..8]);
    println!(
        "crease: mean |error| default {:.3} (near the edge {:.3}, max {:.3}); undenoised {:.3} (near {:.3}); paper {:.3} (near {:.3}, max {:.3})",
        mean(&errors),
        near(&errors),
        max(&errors),
        mean(&raw_errors),
        near(&raw_errors),
        mean(&paper_errors),
        near(&paper_errors),
        max(&paper_errors)
    );
    // Paper's term, measured on lavapipe: mean 0.019, max 0.133, the max at the crease itself,
    // where 36 samples resolve the nearest wall coarsely (256 samples: mean 0.006, max 0.036).
    assert!(mean(&paper_errors) < 0.04, "paper: mean error {}", mean(&paper_errors));
    assert!(max(&paper_errors) < 0.27, "paper: max error {}", max(&paper_errors));
    assert!(mean(&errors) < 0.012, "default: mean error {} (measured 0.007)", mean(&errors));
    // The denoise pass must keep the crease sharp: its error at the edge does not grow.
    assert!(
        near(&errors) <= near(&raw_errors) + 0.01,
        "denoising blurred the crease: {} vs {}",
        near(&errors),
        near(&raw_errors)
    );
}

/// Capped AO of a plane point under a sphere, by cosine-weighted ray casting on a fine grid.
fn plane_point_ao(p: Vec3, centre: Vec3, radius: f32, r_far: f32) -> f32 {
    let cells = 200;
    let mut visible = 0;
    for i in 0..cells {
        for j in 0..cells {
            let (u, v) = ((i as f32 + 0.5) / cells as f32, (j as f32 + 0.5) / cells as f32);
            let (r, phi) = (u.sqrt(), v * std::f32::consts::TAU);
            let dir = Vec3::new(r * phi.cos(), (1.0 - u).sqrt(), r * phi.sin());
            let oc = p - centre;
            let b = oc.dot(dir);
            let disc = b * b - (oc.length_squared() - radius * radius);
            let hit = disc >= 0.0 && {
                let t = -b - disc.sqrt();
                t > 0.0 && t <= r_far
            };
            visible += (!hit) as u32;
        }
    }
    visible as f32 / (cells * cells) as f32
}

#[test]
fn back_layer_reduces_error_under_a_sphere() {
    if !common::gpu_available() {
        return;
    }
    let scene = builtin_scene("sphere-on-plane").unwrap();
    let r_far = 1.0;
    let (w, h) = (160, 120);
    // Oblique view: much of the sphere's underside, which occludes the plane, is hidden.
    let camera =
        Camera::look_at(Vec3::new(0.0, 2.2, 4.5), Vec3::new(0.0, 0.5, 0.0), Vec3::Y, 45.0, 0.1, 30.0, w, h)
            .unwrap();
    let base = params_with(&scene, r_far);
    let (both, depth) = render_ao_and_depth(&scene, &camera, &base);
    let front = render_ao(&scene, &camera, &AoParams { layers: OccluderLayers::Front, ..base.clone() });

    // Plane points on a ring around the contact point, on the camera's side and beside it.
    let (mut err_both, mut err_front, mut n, mut values, mut ring) = (0.0, 0.0, 0, Vec::new(), Vec::new());
    for k in 0..24 {
        let angle = k as f32 / 24.0 * std::f32::consts::PI; // the half facing the camera
        for radius in [0.5f32, 0.7, 0.9, 1.1] {
            let p = Vec3::new(radius * angle.cos(), 0.0, radius * angle.sin());
            let (col, row, view_depth) = camera.project(p);
            let (col, row) = (col as u32, row as u32);
            // Only plane points the camera sees (not hidden behind the sphere).
            if col >= w || row >= h || (depth.at(col, row) - view_depth).abs() > 0.02 {
                continue;
            }
            let truth = plane_point_ao(p, Vec3::Y, 1.0, r_far);
            err_both += (both.at(col, row) - truth).abs();
            values.push(both.at(col, row));
            ring.push((col, row));
            err_front += (front.at(col, row) - truth).abs();
            n += 1;
        }
    }
    let (err_both, err_front) = (err_both / n as f32, err_front / n as f32);
    println!(
        "sphere on plane, {n} points: mean |error| both layers {err_both:.3}, front only {err_front:.3}"
    );
    assert!(n > 30, "too few visible plane points: {n}");
    assert!(err_both < err_front, "the back layer did not help: {err_both} vs {err_front}");
    common::assert_pinned("sphere on plane", &values, SPHERE_ON_PLANE_PINNED, PIN_MAE);
    // The paper's term at the same points.
    let paper =
        render_ao(&scene, &camera, &AoParams { pattern: PatternMode::Fixed, denoise: false, ..base.clone() });
    let paper_values: Vec<f32> = ring.iter().map(|(col, row)| paper.at(*col, *row)).collect();
    common::assert_pinned("sphere on plane (paper)", &paper_values, SPHERE_ON_PLANE_PINNED_PAPER, PIN_MAE);
}

#[test]
fn more_samples_converge_monotonically_and_seeds_reproduce() {
    if !common::gpu_available() {
        return;
    }
    let scene = builtin_scene("sphere-on-plane").unwrap();
    let camera = Camera::look_at(
        Vec3::new(0.0, 2.2, 4.5),
        Vec3::new(0.0, 0.5, 0.0),
        Vec3::Y,
        45.0,
        0.1,
        30.0,
        128,
        96,
    )
    .unwrap();
    let device = common::validated_device();
    let base = params_with(&scene, 1.0);
    let mut renderer = Renderer::new(&device, &scene, 128, 96, &base).unwrap();
    let mut render = |params: &AoParams| {
        renderer.set_params(params).unwrap();
        renderer.render(&camera).unwrap();
        renderer.read_ao_local().unwrap()
    };
    let converged = render(&AoParams { max_samples: 256, ..base.clone() });
    let mut previous = f32::INFINITY;
    for m in [4, 8, 16, 36, 64, 128] {
        let ao = render(&AoParams { max_samples: m, ..base.clone() });
        let mae = ao.pixels.iter().zip(&converged.pixels).map(|(a, b)| (a - b).abs()).sum::<f32>()
            / ao.pixels.len() as f32;
        println!("max_samples {m}: MAE to 256 samples {mae:.4}");
        assert!(mae < previous, "max_samples {m}: error {mae} did not decrease from {previous}");
        previous = mae;
    }
    let first = render(&AoParams { pattern_seed: 42, ..base.clone() });
    let again = render(&AoParams { pattern_seed: 42, ..base.clone() });
    let other = render(&AoParams { pattern_seed: 43, ..base.clone() });
    assert!(
        first.pixels.iter().zip(&again.pixels).all(|(a, b)| a.to_bits() == b.to_bits()),
        "same seed, different image"
    );
    assert_ne!(first.pixels, other.pixels, "the seed changed nothing");
    drop(renderer);
    common::assert_validation_clean(&device);
}

/// A thin pole on a plane, with an r_far that makes the search disc hundreds of pixels wide.
/// By symmetry the plane's AO is the same all along a circle centred on the pole; with one
/// pattern shared by every pixel each offset copies the pole's silhouette elsewhere (ghost
/// copies), so the AO along the circle varies. Decorrelated sampling with denoising must keep
/// that variation small where the paper's shared pattern does not.
#[test]
fn large_disc_around_a_thin_pole_has_no_ghost_copies() {
    if !common::gpu_available() {
        return;
    }
    let floor = grid("floor", Vec3::new(-4.0, 0.0, 4.0), Vec3::X * 8.0, Vec3::NEG_Z * 8.0, 16);
    let mut pole = grid("pole", Vec3::ZERO, Vec3::X, Vec3::Y, 1);
    pole.positions.clear();
    pole.normals.clear();
    pole.indices.clear();
    let (half, height) = (0.03f32, 1.5f32);
    // A closed square pole: four side quads and a top.
    let corners = [
        Vec3::new(-half, 0.0, -half),
        Vec3::new(half, 0.0, -half),
        Vec3::new(half, 0.0, half),
        Vec3::new(-half, 0.0, half),
    ];
    for k in 0..4 {
        let (a, b) = (corners[k], corners[(k + 1) % 4]);
        let normal = (a + b).normalize();
        let base = pole.positions.len() as u32;
        pole.positions.extend([a, b, b + Vec3::Y * height, a + Vec3::Y * height]);
        pole.normals.extend([normal; 4]);
        pole.indices.extend([base, base + 2, base + 1, base, base + 3, base + 2]);
    }
    let base = pole.positions.len() as u32;
    pole.positions.extend(corners.iter().map(|c| *c + Vec3::Y * height));
    pole.normals.extend([Vec3::Y; 4]);
    pole.indices.extend([base, base + 2, base + 1, base, base + 3, base + 2]);
    let scene = Scene { source: "pole".into(), objects: vec![floor, pole] };
    let (w, h) = (256, 192);
    // From high above, so the circle around the pole's foot is seen whole.
    let camera =
        Camera::look_at(Vec3::new(0.0, 3.0, 1.2), Vec3::ZERO, Vec3::Y, 50.0, 0.05, 30.0, w, h).unwrap();
    let defaults = params_with(&scene, 1.2);
    let variation = |params: &AoParams| -> (f32, f32) {
        let ao = render_ao(&scene, &camera, params);
        let values: Vec<f32> = (0..64)
            .filter_map(|k| {
                let angle = k as f32 / 64.0 * std::f32::consts::TAU;
                let p = Vec3::new(0.25 * angle.cos(), 0.0, 0.25 * angle.sin());
                let (col, row, _) = camera.project(p);
                // The part of the circle hidden behind the pole is skipped.
                (angle.sin() < 0.0 && angle.cos().abs() < 0.3)
                    .then_some(())
                    .map_or(Some((col as u32, row as u32)), |_| None)
            })
            .map(|(col, row)| ao.at(col, row))
            .collect();
        let mean = values.iter().sum::<f32>() / values.len() as f32;
        let spread = (values.iter().map(|v| (v - mean).powi(2)).sum::<f32>() / values.len() as f32).sqrt();
        (mean, spread)
    };
    let (mean, spread) = variation(&defaults);
    let (paper_mean, paper_spread) =
        variation(&AoParams { pattern: PatternMode::Fixed, denoise: false, ..defaults.clone() });
    println!("circle around the pole: default mean {mean:.3} spread {spread:.4}; paper mean {paper_mean:.3} spread {paper_spread:.4}");
    assert!(
        paper_spread > 1.5 * GHOST_SPREAD_BOUND,
        "the shared pattern shows no ghosts here: the test has no teeth ({paper_spread})"
    );
    assert!(spread < GHOST_SPREAD_BOUND, "AO varies along the circle by {spread} (ghost copies)");
}

/// Standard deviation of AO along the circle that counts as ghost-free (see the test above).
/// Measured on lavapipe: 0.014 with the defaults, 0.037 with the paper's shared pattern.
const GHOST_SPREAD_BOUND: f32 = 0.02;
