//! Scenes generated in code, so the renderer, its tests and benchmarks need no files.
//!
//! Conventions: world y up, right-handed, counter-clockwise front faces seen from
//! outside, unit outward normals. Solids are geometrically closed (every edge is shared
//! by two triangles once coincident positions are merged), so later stages may voxelise
//! them. Everything is deterministic: no randomness, only fixed formulas.

use std::f32::consts::{PI, TAU};

use glam::{Quat, Vec3};

use super::primitives::{add_box, add_fan_cap, append, empty_mesh, smoothstep, wrapped_grid_indices};
use super::{ground_plane, uv_sphere, Mesh, Scene};

/// The built-ins: the showcase, two analytic test scenes, and the evaluation suite's scenes
/// (`super::suite`).
const NAMES: &[&str] = &[
    "default",
    "sphere",
    "sphere-on-plane",
    "slots",
    "poles",
    "stairs",
    "room",
    "courtyard",
    "blocks",
    "cards",
    "shelves",
];

/// Names accepted by [`builtin_scene`].
pub fn builtin_scene_names() -> &'static [&'static str] {
    NAMES
}

/// A built-in scene by name, `None` for an unknown name.
///
/// * `default`: the AO showcase of [`default_scene`].
/// * `sphere`: a unit sphere at the origin (96 × 192), for analytic checks of the
///   normal/depth buffers; its flat facets deviate from the true sphere by at most
///   [`uv_sphere_max_deviation`]`(1.0, 96, 192)` ≈ 2.7e-4.
/// * `sphere-on-plane`: a unit sphere resting on the ground at the origin, the classic
///   contact-shadow test.
pub fn builtin_scene(name: &str) -> Option<Scene> {
    let grey = Vec3::splat(0.8);
    let objects = match name {
        "default" => return Some(default_scene()),
        "sphere" => vec![uv_sphere("sphere", Vec3::ZERO, 1.0, 96, 192, grey)],
        "sphere-on-plane" => vec![
            ground_plane("ground", Vec3::ZERO, 6.0, 48, grey),
            uv_sphere("sphere", Vec3::Y, 1.0, 96, 192, Vec3::new(0.75, 0.75, 0.7)),
        ],
        _ => return super::suite::suite_scene(name),
    };
    Some(Scene { source: name.to_string(), objects })
}

/// The default AO showcase, about 130K triangles on a 10 × 10 ground:
/// a grooved rock with a flat base, a fluted column, a stepped pyramid of separate
/// blocks with gaps, a torus lying on the ground and a pile of touching marbles. Every
/// object stands on the ground (contact occlusion) close to its neighbours
/// (inter-object occlusion), and each has its own albedo.
pub fn default_scene() -> Scene {
    Scene {
        source: "default".to_string(),
        objects: vec![
            ground_plane("ground", Vec3::ZERO, 5.0, 64, Vec3::new(0.72, 0.70, 0.66)),
            grooved_rock(Vec3::new(-2.3, 0.0, -1.3), Vec3::new(0.62, 0.55, 0.48)),
            fluted_column(Vec3::new(0.0, 0.0, -2.3), Vec3::new(0.85, 0.83, 0.78)),
            stepped_pyramid(Vec3::new(2.75, 0.0, -0.9), Vec3::new(0.70, 0.45, 0.35)),
            lying_torus(Vec3::new(-2.2, 0.0, 2.3), Vec3::new(0.35, 0.55, 0.70)),
            marble_pile(Vec3::new(0.3, 0.0, 1.0), Vec3::new(0.80, 0.72, 0.40)),
        ],
    }
}

/// A lumpy, squashed blob cut by three families of deep V-shaped grooves, flattened
/// where it meets the ground so it rests on a base rather than a point.
///
/// The surface is a radial function over the sphere, so it can never fold over itself
/// and every facet faces away from the centre, however deep the grooves.
fn grooved_rock(base: Vec3, albedo: Vec3) -> Mesh {
    const RADIUS: f32 = 1.3;
    const CENTER_HEIGHT: f32 = 0.85;
    const SQUASH: Vec3 = Vec3::new(1.1, 0.8, 0.95);
    let center = base + Vec3::Y * CENTER_HEIGHT;
    let spin = Quat::from_rotation_y(0.6);
    let mut mesh = uv_sphere("rock", Vec3::ZERO, 1.0, 120, 240, albedo);
    for position in &mut mesh.positions {
        let direction = *position;
        let mut offset = direction * (RADIUS * rock_radius(direction)) * SQUASH;
        // Pull points below the ground back along their ray from the centre, which
        // flattens the base while keeping the surface radial.
        if offset.y < -CENTER_HEIGHT {
            offset *= CENTER_HEIGHT / -offset.y;
        }
        *position = center + spin * offset;
    }
    mesh.compute_smooth_normals();
    mesh
}

/// Relative radius of the rock in `direction` (unit): broad lumps minus grooves.
fn rock_radius(d: Vec3) -> f32 {
    let lumps = 0.10 * (2.7 * d.x + 0.5).sin() * (3.1 * d.y + 1.3).sin() * (2.3 * d.z + 2.2).sin()
        + 0.05 * (6.1 * d.x - 4.3 * d.z + 0.7).sin() * (5.3 * d.y + 0.2).cos()
        + 0.02 * (13.0 * d.x + 11.0 * d.y).sin() * (12.0 * d.z - 9.0 * d.x).sin();
    // Each family is a set of parallel rings around an axis; the deepest one wins so
    // crossings do not dig twice as deep.
    let families =
        [(Vec3::new(0.3, 1.0, 0.2), 3.0), (Vec3::new(1.0, 0.1, -0.4), 3.5), (Vec3::new(-0.3, 0.4, 1.0), 2.5)];
    let groove = families
        .iter()
        .map(|&(axis, rings)| v_groove((rings * PI * d.dot(axis.normalize())).sin()))
        .fold(0.0, f32::max);
    1.0 + lumps - 0.2 * groove
}

/// 1 at the groove's centre line (`phase` = 0), falling to 0 at |phase| = 0.55, with a
/// sharp crease at the bottom: a crevice, not a gentle dip.
fn v_groove(phase: f32) -> f32 {
    let t = (phase.abs() / 0.55).min(1.0);
    (1.0 - t) * (1.0 - t)
}

/// A Doric-style column: flared base, slightly tapering shaft with 16 concave flutes,
/// flared capital, flat caps. The caps have their own vertices so their normals stay
/// flat while the shaft is smooth.
fn fluted_column(base: Vec3, albedo: Vec3) -> Mesh {
    const HEIGHT: f32 = 3.0;
    const ROWS: u32 = 80;
    const SEGMENTS: u32 = 160;
    const FLUTES: f32 = 16.0;
    let profile = |height: f32, angle: f32| {
        let shaft = 0.38 * (1.0 - 0.08 * height / HEIGHT);
        let base_flare = 0.14 * (1.0 - smoothstep(0.0, 0.35, height));
        let capital_flare = 0.16 * smoothstep(HEIGHT - 0.4, HEIGHT, height);
        let flute_mask =
            smoothstep(0.35, 0.55, height) * (1.0 - smoothstep(HEIGHT - 0.6, HEIGHT - 0.4, height));
        // sqrt gives round-bottomed channels with sharp edges between them.
        let flute = (FLUTES * angle).cos().max(0.0).sqrt();
        shaft + base_flare + capital_flare - 0.05 * flute * flute_mask
    };
    let mut positions = Vec::with_capacity(((ROWS + 1) * SEGMENTS + 2 * (SEGMENTS + 1)) as usize);
    // Rows from top to bottom, so the last row sits exactly at y = 0.
    for row in 0..=ROWS {
        let height = HEIGHT * (1.0 - row as f32 / ROWS as f32);
        for segment in 0..SEGMENTS {
            let angle = TAU * segment as f32 / SEGMENTS as f32;
            let radius = profile(height, angle);
            positions.push(base + Vec3::new(radius * angle.cos(), height, radius * angle.sin()));
        }
    }
    let mut mesh =
        Mesh { name: "column".to_string(), positions, normals: Vec::new(), indices: Vec::new(), albedo };
    wrapped_grid_indices(0, ROWS + 1, SEGMENTS, false, &mut mesh.indices);
    let top_ring: Vec<Vec3> = mesh.positions[..SEGMENTS as usize].to_vec();
    let bottom_ring: Vec<Vec3> = mesh.positions[(ROWS * SEGMENTS) as usize..].to_vec();
    add_fan_cap(&mut mesh, &top_ring, base + Vec3::Y * HEIGHT, Vec3::Y);
    add_fan_cap(&mut mesh, &bottom_ring, base, Vec3::NEG_Y);
    mesh.compute_smooth_normals();
    mesh
}

/// Four levels of separate cubes (4×4, 3×3, 2×2, 1): each cube straddles the gap
/// between four below it, leaving narrow deep slots between blocks. Turned about y so
/// its edges are not aligned with the camera's likely axes.
fn stepped_pyramid(base: Vec3, albedo: Vec3) -> Mesh {
    const BLOCK: f32 = 0.5;
    const GAP: f32 = 0.06;
    const LEVELS: u32 = 4;
    let pitch = BLOCK + GAP;
    let spin = Quat::from_rotation_y(0.35);
    let mut mesh = empty_mesh("pyramid", albedo);
    for level in 0..LEVELS {
        let per_side = LEVELS - level;
        let y = level as f32 * BLOCK;
        let first = -0.5 * (per_side as f32 * pitch - GAP);
        for i in 0..per_side {
            for k in 0..per_side {
                let min = Vec3::new(first + i as f32 * pitch, y, first + k as f32 * pitch);
                add_box(&mut mesh, min, min + Vec3::splat(BLOCK), 4);
            }
        }
    }
    for (position, normal) in mesh.positions.iter_mut().zip(&mut mesh.normals) {
        *position = base + spin * *position;
        *normal = spin * *normal;
    }
    mesh
}

/// A torus lying flat on the ground (axis y): the hole and the ring's underside make
/// a ring-shaped contact crease.
fn lying_torus(base: Vec3, albedo: Vec3) -> Mesh {
    const MAJOR: f32 = 0.85;
    const MINOR: f32 = 0.28;
    // A multiple of 4, so the tube's lowest line (angle 3π/2) is sampled exactly.
    const TUBE_SEGMENTS: u32 = 48;
    const RING_SEGMENTS: u32 = 96;
    let center = base + Vec3::Y * MINOR;
    let mut mesh = empty_mesh("torus", albedo);
    for ring in 0..RING_SEGMENTS {
        let around = TAU * ring as f32 / RING_SEGMENTS as f32;
        for tube in 0..TUBE_SEGMENTS {
            let across = TAU * tube as f32 / TUBE_SEGMENTS as f32;
            let normal = Vec3::new(across.cos() * around.cos(), across.sin(), across.cos() * around.sin());
            let spine = Vec3::new(MAJOR * around.cos(), 0.0, MAJOR * around.sin());
            mesh.positions.push(center + spine + MINOR * normal);
            mesh.normals.push(normal);
        }
    }
    // Rows advance around the ring, columns around the tube: (tube) × (ring) is outward.
    wrapped_grid_indices(0, RING_SEGMENTS, TUBE_SEGMENTS, true, &mut mesh.indices);
    mesh
}

/// Eleven touching spheres: a hexagon of six around one on the ground, three nested
/// in alternate hollows on top (they touch each other too), and one on the summit.
/// Sphere-sphere contacts are the sharpest small-scale occluders in the scene.
fn marble_pile(base: Vec3, albedo: Vec3) -> Mesh {
    const R: f32 = 0.32;
    // Height gained by resting on three mutually touching spheres.
    let rise = 2.0 * R * (2.0_f32 / 3.0).sqrt();
    let hollow_distance = 2.0 * R / 3.0_f32.sqrt();
    let mut centers = vec![Vec3::new(0.0, R, 0.0)];
    for k in 0..6 {
        let angle = k as f32 * TAU / 6.0;
        centers.push(Vec3::new(2.0 * R * angle.cos(), R, 2.0 * R * angle.sin()));
    }
    for k in 0..3 {
        let angle = (2 * k) as f32 * TAU / 6.0 + TAU / 12.0;
        centers.push(Vec3::new(hollow_distance * angle.cos(), R + rise, hollow_distance * angle.sin()));
    }
    centers.push(Vec3::new(0.0, R + 2.0 * rise, 0.0));

    let mut mesh = empty_mesh("marbles", albedo);
    for center in centers {
        append(&mut mesh, &uv_sphere("", base + center, R, 24, 48, albedo));
    }
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::uv_sphere_max_deviation;
    use std::collections::HashMap;

    fn face_normals(mesh: &Mesh) -> impl Iterator<Item = ([usize; 3], Vec3)> + '_ {
        mesh.indices.chunks_exact(3).map(|t| {
            let c = [t[0] as usize, t[1] as usize, t[2] as usize];
            let [a, b, d] = c.map(|i| mesh.positions[i]);
            (c, (b - a).cross(d - a))
        })
    }

    /// Every vertex normal agrees with the faces around it: the area-weighted sum of
    /// their unit normals has a positive dot product with it.
    fn assert_normals_agree_with_faces(mesh: &Mesh) {
        let mut sums = vec![0.0f32; mesh.positions.len()];
        for (corners, normal) in face_normals(mesh) {
            let Some(unit) = normal.try_normalize() else {
                continue;
            };
            for c in corners {
                sums[c] += mesh.normals[c].dot(unit);
            }
        }
        for (vertex, &sum) in sums.iter().enumerate() {
            assert!(sum > 0.0, "{}: vertex {vertex} normal disagrees ({sum})", mesh.name);
        }
        for n in &mesh.normals {
            assert!((n.length() - 1.0).abs() < 1e-4, "{}: non-unit normal {n}", mesh.name);
        }
    }

    /// Closed surface: after merging vertices with identical positions, every directed
    /// edge is matched by exactly one opposite edge.
    fn assert_closed(mesh: &Mesh) {
        let mut ids = HashMap::new();
        let welded: Vec<usize> = mesh
            .positions
            .iter()
            .map(|p| {
                let key = p.to_array().map(f32::to_bits);
                let next = ids.len();
                *ids.entry(key).or_insert(next)
            })
            .collect();
        let mut edges: HashMap<(usize, usize), i32> = HashMap::new();
        for t in mesh.indices.chunks_exact(3) {
            let w = [welded[t[0] as usize], welded[t[1] as usize], welded[t[2] as usize]];
            for k in 0..3 {
                let (a, b) = (w[k], w[(k + 1) % 3]);
                if a == b {
                    continue;
                }
                *edges.entry((a, b)).or_default() += 1;
            }
        }
        for (&(a, b), &count) in &edges {
            let opposite = edges.get(&(b, a)).copied().unwrap_or(0);
            assert!(
                count == 1 && opposite == 1,
                "{}: edge {a}->{b} used {count} times, opposite {opposite}",
                mesh.name
            );
        }
    }

    #[test]
    fn sphere_is_closed_outward_and_analytic() {
        let center = Vec3::new(1.0, 2.0, -3.0);
        let mesh = uv_sphere("s", center, 2.0, 12, 24, Vec3::ONE);
        assert!(mesh.validate().is_ok());
        assert_eq!(mesh.triangle_count(), 2 * 24 * 11);
        for (corners, normal) in face_normals(&mesh) {
            let centroid = corners.iter().map(|&c| mesh.positions[c]).sum::<Vec3>() / 3.0;
            assert!(normal.dot(centroid - center) > 0.0, "inward facet {corners:?}");
        }
        for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
            assert!(((*p - center) / 2.0 - *n).length() < 1e-5);
        }
        assert_closed(&mesh);
        assert_normals_agree_with_faces(&mesh);
        assert!((mesh.bounds().min.y - 0.0).abs() < 1e-6);
    }

    #[test]
    fn sphere_deviation_bound_holds_and_is_tight() {
        let (stacks, slices) = (16, 32);
        let mesh = uv_sphere("s", Vec3::ZERO, 1.0, stacks, slices, Vec3::ONE);
        let bound = uv_sphere_max_deviation(1.0, stacks, slices);
        let mut worst = 0.0f32;
        for t in mesh.indices.chunks_exact(3) {
            let [a, b, c] = [t[0], t[1], t[2]].map(|i| mesh.positions[i as usize]);
            for i in 0..=8 {
                for j in 0..=(8 - i) {
                    let (u, v) = (i as f32 / 8.0, j as f32 / 8.0);
                    let p = a + u * (b - a) + v * (c - a);
                    worst = worst.max(1.0 - p.length());
                }
            }
        }
        assert!(worst <= bound * 1.001 + 1e-6, "worst {worst} > bound {bound}");
        assert!(worst >= 0.5 * bound, "bound {bound} is loose (worst {worst})");
        let builtin = uv_sphere_max_deviation(1.0, 96, 192);
        assert!((builtin - 2.68e-4).abs() < 1e-5, "{builtin}");
    }

    #[test]
    fn ground_plane_faces_up_at_its_height() {
        let mesh = ground_plane("g", Vec3::new(0.0, -1.0, 0.0), 3.0, 5, Vec3::ONE);
        assert!(mesh.validate().is_ok());
        assert_eq!(mesh.triangle_count(), 50);
        for (_, normal) in face_normals(&mesh) {
            assert!(normal.normalize().dot(Vec3::Y) > 0.999);
        }
        let bounds = mesh.bounds();
        assert_eq!(bounds.min, Vec3::new(-3.0, -1.0, -3.0));
        assert_eq!(bounds.max, Vec3::new(3.0, -1.0, 3.0));
    }

    #[test]
    fn default_scene_is_valid_detailed_and_grounded() {
        let scene = default_scene();
        assert_eq!(scene.source, "default");
        assert!(scene.validate().is_ok());
        let triangles = scene.triangle_count();
        assert!((60_000..=150_000).contains(&triangles), "{triangles} triangles");
        assert!(scene.objects.len() >= 5);

        let bounds = scene.bounds();
        assert!(bounds.min.y.abs() < 1e-6);
        assert!(bounds.max.max_element() <= 5.0 && bounds.min.min_element() >= -5.0);
        assert!(bounds.center().x.abs() < 1.0 && bounds.center().z.abs() < 1.0);

        let standing: Vec<&Mesh> = scene.objects.iter().filter(|o| o.name != "ground").collect();
        for object in &standing {
            let min_y = object.bounds().min.y;
            assert!(min_y.abs() < 1e-3, "{} floats or sinks: {min_y}", object.name);
        }
        // Disjoint footprints: objects are near each other but never interpenetrate.
        for (i, a) in standing.iter().enumerate() {
            for b in &standing[i + 1..] {
                let (ba, bb) = (a.bounds(), b.bounds());
                let overlap_x = ba.min.x < bb.max.x && bb.min.x < ba.max.x;
                let overlap_z = ba.min.z < bb.max.z && bb.min.z < ba.max.z;
                assert!(!(overlap_x && overlap_z), "{} overlaps {}", a.name, b.name);
            }
        }
        for (i, a) in scene.objects.iter().enumerate() {
            for b in &scene.objects[i + 1..] {
                assert_ne!(a.albedo, b.albedo, "{} and {} share an albedo", a.name, b.name);
                assert_ne!(a.name, b.name);
            }
        }
    }

    #[test]
    fn default_scene_normals_are_smooth_outward_and_solids_closed() {
        for object in default_scene().objects {
            assert_normals_agree_with_faces(&object);
            if object.name != "ground" {
                assert_closed(&object);
            }
        }
    }

    #[test]
    fn default_scene_is_deterministic() {
        let (a, b) = (default_scene(), default_scene());
        assert_eq!(a.objects.len(), b.objects.len());
        for (x, y) in a.objects.iter().zip(&b.objects) {
            assert_eq!(x.positions, y.positions);
            assert_eq!(x.normals, y.normals);
            assert_eq!(x.indices, y.indices);
        }
    }

    #[test]
    fn builtin_scenes_resolve_by_name() {
        for &name in builtin_scene_names() {
            let scene = builtin_scene(name).expect("listed name resolves");
            assert_eq!(scene.source, name);
            assert!(scene.validate().is_ok(), "{name}");
        }
        assert!(builtin_scene("no-such-scene").is_none());

        let sphere = builtin_scene("sphere").expect("sphere");
        assert_eq!(sphere.objects.len(), 1);
        assert_eq!(sphere.triangle_count(), 2 * 192 * 95);
        let bounds = sphere.bounds();
        assert!((bounds.max - Vec3::ONE).length() < 1e-5 && (bounds.min + Vec3::ONE).length() < 1e-5);

        let on_plane = builtin_scene("sphere-on-plane").expect("sphere-on-plane");
        let ball = on_plane.objects.iter().find(|o| o.name == "sphere").expect("ball");
        assert!(ball.bounds().min.y.abs() < 1e-6);
        assert!((ball.bounds().center() - Vec3::Y).length() < 1e-5);
        let ground = on_plane.objects.iter().find(|o| o.name == "ground").expect("ground");
        assert_eq!(ground.bounds().max.x, 6.0);
        assert_closed(ball);
    }
}
