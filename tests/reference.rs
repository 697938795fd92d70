//! The CPU reference against closed forms, and the image metrics against hand-computed values.
//! No GPU and no files from outside the repository: every scene is generated here, and images
//! stay small so the suite runs in seconds in a debug build.

use std::path::Path;

use glam::Vec3;
use vkao::output::images::{write_exr, FloatImage};
use vkao::reference::{
    compare, compare_files, read_mask_png, render_reference, write_error_image, write_reference_outputs,
    Metrics, NormalMode, ReferenceGeometry, ReferenceImage, ReferenceSettings,
};
use vkao::scene::camera::Camera;
use vkao::scene::{ground_plane, uv_sphere, uv_sphere_max_deviation, Scene, Sphere};
use vkao::Error;

const GREY: Vec3 = Vec3::splat(0.8);

fn scene(objects: Vec<vkao::scene::Mesh>) -> Scene {
    Scene { source: "test".into(), objects }
}

fn settings(rays: u32) -> ReferenceSettings {
    ReferenceSettings { rays, ..ReferenceSettings::default() }
}

/// A 1×1 camera at height `eye_height` looking straight down at the origin: its only pixel
/// centre is the image centre, so its ray hits (0, 0, 0) exactly.
fn camera_looking_down(eye_height: f32) -> Camera {
    Camera::look_at(
        Vec3::Y * eye_height,
        Vec3::ZERO,
        Vec3::Z,
        30.0,
        0.01 * eye_height,
        10.0 * eye_height,
        1,
        1,
    )
    .unwrap()
}

/// Binomial standard error of a fraction estimated from `n` rays (an upper bound for the
/// stratified estimator, whose variance is lower).
fn standard_error(p: f64, n: u32) -> f64 {
    (p * (1.0 - p) / n as f64).sqrt()
}

/// Accessibility of the point below a sphere of radius `r` whose centre is `h` above it: the
/// sphere covers a cone of half-angle asin(r/h) around the normal, whose cosine-weighted
/// share of the hemisphere is sin² = (r/h)².
fn below_sphere(r: f64, h: f64) -> f64 {
    1.0 - (r / h) * (r / h)
}

#[test]
fn analytic_sphere_over_plane_matches_the_closed_form() {
    let (radius, height) = (1.0f32, 2.0f32);
    let plane = scene(vec![ground_plane("ground", Vec3::ZERO, 10.0, 1, GREY)]);
    let spheres = [Sphere::new(Vec3::Y * height, radius)];
    let geometry = ReferenceGeometry::Mixed { scene: &plane, spheres: &spheres };
    let camera = camera_looking_down(0.5);
    let rays = 1 << 16;
    let image = render_reference(&geometry, &camera, &settings(rays)).unwrap();
    assert!(image.mask[0]);
    assert!((image.depth.pixels[0] - 0.5).abs() < 1e-5, "depth {}", image.depth.pixels[0]);
    // Hemisphere rays start `ray_offset` above the plane; the closed form is for that point.
    let expected = below_sphere(radius as f64, (height - image.ray_offset) as f64);
    let got = image.accessibility.pixels[0] as f64;
    let tolerance = 3.0 * standard_error(expected, rays);
    assert!((got - expected).abs() <= tolerance, "got {got}, expected {expected} ± {tolerance}");

    // A cap short of the sphere's nearest point leaves nothing to hit: exactly open.
    let capped = ReferenceSettings { r_far: Some(0.9 * (height - radius)), ..settings(4096) };
    let image = render_reference(&geometry, &camera, &capped).unwrap();
    assert_eq!(image.accessibility.pixels[0], 1.0);
}

#[test]
fn tessellated_sphere_over_plane_stays_within_the_tessellation_bound() {
    let (radius, height, stacks, slices) = (1.0f32, 2.0f32, 48, 96);
    let geometry_scene = scene(vec![
        ground_plane("ground", Vec3::ZERO, 10.0, 5, GREY),
        uv_sphere("sphere", Vec3::Y * height, radius, stacks, slices, GREY),
    ]);
    let camera = camera_looking_down(0.5);
    let rays = 1 << 14;
    let image =
        render_reference(&ReferenceGeometry::Mesh(&geometry_scene), &camera, &settings(rays)).unwrap();
    // The facets lie between the true sphere and one shrunk by the deviation bound, so the
    // occluded cone lies between those two spheres' cones.
    let deviation = uv_sphere_max_deviation(radius, stacks, slices) as f64;
    let h = (height - image.ray_offset) as f64;
    let (lowest, highest) = (below_sphere(radius as f64, h), below_sphere(radius as f64 - deviation, h));
    let margin = 3.0 * standard_error(lowest, rays);
    let got = image.accessibility.pixels[0] as f64;
    assert!(
        got >= lowest - margin && got <= highest + margin,
        "got {got}, expected [{lowest}, {highest}] ± {margin}"
    );
}

#[test]
fn flat_plane_is_exactly_open_and_depth_reconstructs_it() {
    let plane = scene(vec![ground_plane("ground", Vec3::ZERO, 1.0, 8, GREY)]);
    let camera =
        Camera::look_at(Vec3::new(0.4, 1.2, 1.8), Vec3::ZERO, Vec3::Y, 60.0, 0.05, 10.0, 32, 24).unwrap();
    for normals in [NormalMode::Interpolated, NormalMode::Geometric] {
        let settings = ReferenceSettings { normals, ..settings(64) };
        let image = render_reference(&ReferenceGeometry::Mesh(&plane), &camera, &settings).unwrap();
        let hits = image.mask.iter().filter(|&&m| m).count();
        assert!(hits > 100 && hits < 32 * 24, "{hits} hits: the plane should cover part of the view");
        assert!(image.accessibility.pixels.iter().all(|&a| a == 1.0), "{normals:?}");
        let inverse_view = camera.view.inverse();
        for (i, &hit) in image.mask.iter().enumerate() {
            let depth = image.depth.pixels[i];
            if !hit {
                assert_eq!(depth, 0.0);
                continue;
            }
            // Unprojecting the stored depth through the same pixel lands back on the plane.
            let (col, row) = ((i % 32) as f32, (i / 32) as f32);
            let world = inverse_view.transform_point3(camera.unproject(col, row, depth));
            assert!(world.y.abs() < 1e-5 && world.x.abs() <= 1.0 + 1e-5, "pixel {i}: {world}");
        }
    }
}

#[test]
fn convex_meshes_and_single_spheres_are_exactly_open() {
    // Interpolated normals lean away from the facets; directions below a facet count as open
    // (the documented convention), so a convex polyhedron is unoccluded everywhere.
    let ball = scene(vec![uv_sphere("ball", Vec3::ZERO, 1.0, 12, 24, GREY)]);
    let camera =
        Camera::look_at(Vec3::new(0.0, 1.0, 3.5), Vec3::ZERO, Vec3::Y, 45.0, 0.1, 10.0, 24, 24).unwrap();
    let image = render_reference(&ReferenceGeometry::Mesh(&ball), &camera, &settings(64)).unwrap();
    assert!(image.mask.iter().filter(|&&m| m).count() > 100);
    assert!(image.accessibility.pixels.iter().all(|&a| a == 1.0));

    let atom = [Sphere::new(Vec3::ZERO, 1.0)];
    let image = render_reference(&ReferenceGeometry::Spheres(&atom), &camera, &settings(64)).unwrap();
    assert!(image.mask.iter().filter(|&&m| m).count() > 100);
    assert!(image.accessibility.pixels.iter().all(|&a| a == 1.0));
}

#[test]
fn off_axis_sphere_occludes_cos_theta_r_over_d_squared() {
    // DESIGN §1: a sphere wholly above the horizon occludes exactly cosθ·(r/d)². A small atom at
    // 40° from the normal of the top point of a big one, its cone (17.5°) clear of the horizon.
    let (radius, distance, angle) = (0.3f32, 1.0f32, 40f32.to_radians());
    let top = Vec3::Y;
    let centre = top + distance * Vec3::new(angle.sin(), angle.cos(), 0.0);
    let atoms = [Sphere::new(Vec3::ZERO, 1.0), Sphere::new(centre, radius)];
    let camera = Camera::look_at(top + Vec3::Y * 0.2, top, Vec3::Z, 30.0, 0.01, 5.0, 1, 1).unwrap();
    let rays = 1 << 16;
    let image = render_reference(&ReferenceGeometry::Spheres(&atoms), &camera, &settings(rays)).unwrap();
    assert!(image.mask[0]);
    let origin = top + Vec3::Y * image.ray_offset;
    let to_centre = (centre - origin).as_dvec3();
    let d = to_centre.length();
    let expected = 1.0 - to_centre.y / d * (radius as f64 / d).powi(2);
    let got = image.accessibility.pixels[0] as f64;
    let tolerance = 3.0 * standard_error(expected, rays);
    assert!((got - expected).abs() <= tolerance, "got {got}, expected {expected} ± {tolerance}");
}

fn bits(image: &ReferenceImage) -> Vec<u32> {
    image.accessibility.pixels.iter().chain(&image.depth.pixels).map(|v| v.to_bits()).collect()
}

#[test]
fn same_seed_gives_bit_identical_images_whatever_the_thread_count() {
    let geometry_scene = scene(vec![
        ground_plane("ground", Vec3::ZERO, 2.0, 4, GREY),
        uv_sphere("sphere", Vec3::Y * 0.6, 0.5, 16, 32, GREY),
    ]);
    let geometry = ReferenceGeometry::Mesh(&geometry_scene);
    let camera =
        Camera::look_at(Vec3::new(1.5, 1.5, 2.0), Vec3::Y * 0.3, Vec3::Y, 50.0, 0.1, 10.0, 32, 32).unwrap();
    let settings = ReferenceSettings { seed: 42, r_far: Some(1.0), ..settings(64) };
    let run_with = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| render_reference(&geometry, &camera, &settings).unwrap())
    };
    let single = run_with(1);
    let many = run_with(4);
    assert_eq!(bits(&single), bits(&many));
    assert_eq!(single.mask, many.mask);
    // Some pixels are actually occluded, so the comparison means something...
    assert!(single.accessibility.pixels.iter().any(|&a| a < 0.9));
    // ...and another seed gives another estimate.
    let other =
        render_reference(&geometry, &camera, &ReferenceSettings { seed: 43, ..settings.clone() }).unwrap();
    assert_ne!(bits(&single), bits(&other));
}

#[test]
fn invalid_settings_and_geometry_are_rejected() {
    let plane = scene(vec![ground_plane("ground", Vec3::ZERO, 1.0, 1, GREY)]);
    let camera = camera_looking_down(1.0);
    let mesh = ReferenceGeometry::Mesh(&plane);
    for bad in [
        ReferenceSettings { rays: 0, ..settings(1) },
        ReferenceSettings { rays: 2_000_000, ..settings(1) },
        ReferenceSettings { r_far: Some(f32::NAN), ..settings(1) },
        ReferenceSettings { r_far: Some(-1.0), ..settings(1) },
    ] {
        assert!(
            matches!(render_reference(&mesh, &camera, &bad), Err(Error::InvalidParameter { .. })),
            "{bad:?}"
        );
    }
    let empty: [Sphere; 0] = [];
    let bad_radius = [Sphere::new(Vec3::ZERO, -1.0)];
    for spheres in [&empty[..], &bad_radius[..]] {
        let result = render_reference(&ReferenceGeometry::Spheres(spheres), &camera, &settings(1));
        assert!(matches!(result, Err(Error::InvalidParameter { .. })));
    }
    let nothing = scene(Vec::new());
    assert!(matches!(
        render_reference(&ReferenceGeometry::Mesh(&nothing), &camera, &settings(1)),
        Err(Error::Scene(_))
    ));
}

#[test]
fn reference_outputs_round_trip_through_compare_files() {
    let geometry_scene = scene(vec![uv_sphere("ball", Vec3::ZERO, 1.0, 8, 16, GREY)]);
    let camera =
        Camera::look_at(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, Vec3::Y, 45.0, 0.1, 10.0, 16, 12).unwrap();
    let image = render_reference(&ReferenceGeometry::Mesh(&geometry_scene), &camera, &settings(4)).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("nested/out");
    let written = write_reference_outputs(&image, &out).unwrap();
    let names: Vec<_> =
        written.iter().map(|p| p.file_name().unwrap().to_string_lossy().into_owned()).collect();
    assert_eq!(names, ["ao.exr", "depth.exr", "mask.png", "ao.png"]);
    assert_eq!(vkao::output::images::read_exr(&out.join("ao.exr")).unwrap(), image.accessibility);
    let mask = read_mask_png(&out.join("mask.png")).unwrap();
    assert_eq!((mask.width, mask.height, &mask.pixels), (16, 12, &image.mask));

    let ao = out.join("ao.exr");
    let diff = dir.path().join("diff.png");
    let m = compare_files(&ao, &ao, Some(&out.join("mask.png")), None, 1, Some(&diff)).unwrap();
    assert_eq!((m.mae, m.ssim, m.psnr), (0.0, 1.0, f64::INFINITY));
    assert!(m.pixels > 0 && m.pixels < image.mask.iter().filter(|&&v| v).count());
    assert!(diff.exists());
}

// ---- metrics ----

fn image(width: u32, height: u32, f: impl Fn(u32, u32) -> f32) -> FloatImage {
    FloatImage::new(width, height, (0..width * height).map(|i| f(i % width, i / width)).collect())
}

#[test]
fn identical_images_are_perfect() {
    let a = image(24, 20, |x, y| ((x * 7 + y * 3) % 11) as f32 / 10.0);
    let m = compare(&a, &a, None, 0).unwrap();
    assert_eq!(
        m,
        Metrics {
            pixels: 480,
            mae: 0.0,
            rmse: 0.0,
            psnr: f64::INFINITY,
            ssim: 1.0,
            max_abs: 0.0,
            mean_signed: 0.0
        }
    );
    // Serialises for --json; JSON has no infinity, so the PSNR becomes null.
    let json = serde_json::to_value(&m).unwrap();
    assert_eq!(json["pixels"], 480);
    assert!(json["psnr"].is_null());
}

#[test]
fn constant_offset_gives_the_textbook_numbers() {
    let b = image(16, 16, |_, _| 0.0);
    let a = image(16, 16, |_, _| 0.1);
    let m = compare(&a, &b, None, 0).unwrap();
    // The images hold f32, so the offset is 0.1f32 = 0.100000001490116...; exact to that, and
    // within 2e-7 dB of the decimal 20 dB.
    let offset = 0.1f32 as f64;
    assert!((m.mae - offset).abs() < 1e-12 && (m.rmse - offset).abs() < 1e-12);
    assert!((m.max_abs - offset).abs() < 1e-12 && (m.mean_signed - offset).abs() < 1e-12);
    assert!((m.psnr - -20.0 * offset.log10()).abs() < 1e-9 && (m.psnr - 20.0).abs() < 2e-7, "{}", m.psnr);
    let reversed = compare(&b, &a, None, 0).unwrap();
    assert!((reversed.mean_signed + offset).abs() < 1e-12);
    assert!(m.ssim < 1.0);
}

#[test]
fn masks_and_erosion_choose_the_pixels_compared() {
    let a = image(10, 10, |x, _| x as f32 / 10.0);
    let b = image(10, 10, |x, y| if x == 0 || y == 9 { 5.0 } else { x as f32 / 10.0 });
    // Without erosion the bad left column and bottom row count; eroding by 1 drops the border.
    assert!(compare(&a, &b, None, 0).unwrap().mae > 0.0);
    let eroded = compare(&a, &b, None, 1).unwrap();
    assert_eq!((eroded.pixels, eroded.mae), (64, 0.0));
    assert_eq!(compare(&a, &b, None, 2).unwrap().pixels, 36);
    // A masked-out square in the middle grows by the radius.
    let mut mask = vec![true; 100];
    for (y, x) in [(4, 4), (4, 5), (5, 4), (5, 5)] {
        mask[y * 10 + x] = false;
    }
    assert_eq!(compare(&a, &a, Some(&mask), 0).unwrap().pixels, 96);
    assert_eq!(compare(&a, &a, Some(&mask), 1).unwrap().pixels, 64 - 16);
}

#[test]
fn bad_inputs_give_typed_errors() {
    let a = image(8, 8, |_, _| 0.5);
    let wide = image(9, 8, |_, _| 0.5);
    assert!(matches!(compare(&a, &wide, None, 0), Err(Error::InvalidParameter { name: "images", .. })));
    assert!(matches!(
        compare(&a, &a, Some(&[false; 64]), 0),
        Err(Error::InvalidParameter { name: "mask", .. })
    ));
    assert!(matches!(
        compare(&a, &a, Some(&[true; 63]), 0),
        Err(Error::InvalidParameter { name: "mask", .. })
    ));
    // Erosion that eats everything is an empty mask too.
    assert!(matches!(compare(&a, &a, None, 4), Err(Error::InvalidParameter { name: "mask", .. })));
    let nan = image(8, 8, |x, _| if x == 3 { f32::NAN } else { 0.5 });
    assert!(matches!(compare(&a, &nan, None, 0), Err(Error::InvalidParameter { name: "images", .. })));

    let dir = tempfile::tempdir().unwrap();
    let (pa, pw) = (dir.path().join("a.exr"), dir.path().join("wide.exr"));
    write_exr(&pa, &a).unwrap();
    write_exr(&pw, &wide).unwrap();
    let missing = dir.path().join("missing.exr");
    assert!(matches!(compare_files(&pa, &missing, None, None, 0, None), Err(Error::Io { .. })));
    assert!(matches!(compare_files(&pa, &pw, None, None, 0, None), Err(Error::InvalidParameter { .. })));
    let missing_mask = dir.path().join("missing.png");
    assert!(matches!(compare_files(&pa, &pa, Some(&missing_mask), None, 0, None), Err(Error::Io { .. })));
    // Not an image at all, and a mask of the wrong size.
    let junk = dir.path().join("junk.png");
    std::fs::write(&junk, b"not a png").unwrap();
    assert!(matches!(compare_files(&pa, &pa, Some(&junk), None, 0, None), Err(Error::Image { .. })));
    let small_mask = dir.path().join("small.png");
    vkao::output::images::write_png8_grey(&small_mask, 4, 4, vec![255; 16]).unwrap();
    assert!(matches!(
        compare_files(&pa, &pa, Some(&small_mask), None, 0, None),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(matches!(compare_files(&pa, &junk, None, None, 0, None), Err(Error::Image { .. })));
}

#[test]
fn mask_files_intersect() {
    let dir = tempfile::tempdir().unwrap();
    let a = image(4, 1, |x, _| x as f32);
    let path = dir.path().join("a.exr");
    write_exr(&path, &a).unwrap();
    let (left, right) = (dir.path().join("l.png"), dir.path().join("r.png"));
    vkao::output::images::write_png8_grey(&left, 4, 1, vec![255, 255, 255, 0]).unwrap();
    vkao::output::images::write_png8_grey(&right, 4, 1, vec![0, 200, 255, 255]).unwrap();
    let m = compare_files(&path, &path, Some(&left), Some(&right), 0, None).unwrap();
    assert_eq!(m.pixels, 2);
}

#[test]
fn error_image_is_signed_and_greys_the_background() {
    let a = image(4, 1, |x, _| [0.5, 0.75, 0.25, 0.9][x as usize]);
    let b = image(4, 1, |_, _| 0.5);
    let mask = [true, true, true, false];
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("diff.png");
    write_error_image(&a, &b, Some(&mask), &path, 0.25).unwrap();
    let png = image::open(&path).unwrap().to_rgb8();
    let px = |x: u32| png.get_pixel(x, 0).0;
    assert_eq!(px(0), [255, 255, 255], "equal: white");
    assert_eq!(px(1), [255, 0, 0], "a > b by the scale: red");
    assert_eq!(px(2), [0, 0, 255], "a < b by the scale: blue");
    assert_eq!(px(3), [128, 128, 128], "outside the mask: grey");
    assert!(write_error_image(&a, &b, None, &path, 0.0).is_err());
    assert!(write_error_image(&a, &image(3, 1, |_, _| 0.0), None, &path, 1.0).is_err());
}

/// The performance target: the Stanford bunny at 512×512, 256 rays, within 20 s in a release
/// build on two cores. Needs the shared model folder, so it is ignored by default:
/// `cargo test --release --test reference -- --ignored --nocapture bunny`.
#[test]
#[ignore]
fn bunny_timing() {
    let path = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/models/bunny.obj"));
    if !path.exists() {
        eprintln!("skipped: {} not found", path.display());
        return;
    }
    let bunny = vkao::scene::load_obj(path).unwrap();
    let camera = Camera::framing(&bunny.bounds(), 512, 512, 45.0).unwrap();
    let settings = ReferenceSettings { rays: 256, progress: true, ..ReferenceSettings::default() };
    let image = render_reference(&ReferenceGeometry::Mesh(&bunny), &camera, &settings).unwrap();
    let hits = image.mask.iter().filter(|&&m| m).count();
    let rays = hits as f64 * 256.0;
    let mean = image
        .accessibility
        .pixels
        .iter()
        .zip(&image.mask)
        .filter(|(_, &m)| m)
        .map(|(&a, _)| a as f64)
        .sum::<f64>()
        / hits as f64;
    eprintln!(
        "bunny: {} triangles, {hits} covered pixels, {:.2} s, {:.2} M rays/s on {} threads, mean accessibility {mean:.4}",
        bunny.triangle_count(),
        image.seconds,
        rays / image.seconds / 1e6,
        rayon::current_num_threads()
    );
    if let Ok(dir) = std::env::var("VKAO_REFERENCE_OUT") {
        write_reference_outputs(&image, Path::new(&dir)).unwrap();
    }
}

/// A surface seen from behind, with interpolated normals: the shading normal (which faces
/// away from the viewer, like the geometric one before orientation) must be flipped to the
/// viewer's side, or the hemisphere is built on the wrong side of the surface. Here the plane
/// is seen from below with a sphere under it: accessibility 1 − (r/h)², not an open 1.
#[test]
fn back_faces_with_interpolated_normals_are_shaded_on_the_viewer_side() {
    let (radius, depth) = (1.0f32, 2.0f32);
    let plane = scene(vec![ground_plane("ground", Vec3::ZERO, 10.0, 1, GREY)]);
    let spheres = [Sphere::new(Vec3::NEG_Y * depth, radius)];
    let geometry = ReferenceGeometry::Mixed { scene: &plane, spheres: &spheres };
    let camera = Camera::look_at(Vec3::NEG_Y * 0.5, Vec3::ZERO, Vec3::Z, 30.0, 0.005, 5.0, 1, 1).unwrap();
    let rays = 1 << 14;
    let interpolated = ReferenceSettings { normals: NormalMode::Interpolated, ..settings(rays) };
    let image = render_reference(&geometry, &camera, &interpolated).unwrap();
    assert!(image.mask[0]);
    let expected = below_sphere(radius as f64, (depth - image.ray_offset) as f64);
    let got = image.accessibility.pixels[0] as f64;
    let tolerance = 3.0 * standard_error(expected, rays);
    assert!((got - expected).abs() <= tolerance, "got {got}, expected {expected} ± {tolerance}");
}
