//! Procedural scenes of the evaluation suite (`vkao eval`), each built to stress one way an
//! image-space or distant AO term goes wrong: deep narrow slots, thin poles and slats, stairs,
//! an interior room, a courtyard with walls, roofs and eaves, and blocks for a close-up with a
//! large search disc, and pigeonhole shelves of thin boards. They ship with the code (no files), are deterministic, and are also
//! built-in `--scene` names, so `render` and `reference` can be run on them by hand.
//!
//! Every solid is a closed box (counter-clockwise outside, unit outward normals) standing on a
//! ground plane at y = 0; units are metres, y up. `cards` alone is open: single-sided sheets
//! seen from both sides.

use glam::Vec3;

use super::primitives::{add_box, empty_mesh};
use super::{ground_plane, uv_sphere, Mesh, Scene};

/// Names accepted by [`suite_scene`].
pub const SUITE_SCENE_NAMES: &[&str] =
    &["slots", "poles", "stairs", "room", "courtyard", "blocks", "cards", "shelves"];

/// A suite scene by name.
pub fn suite_scene(name: &str) -> Option<Scene> {
    let objects = match name {
        "slots" => slots(),
        "poles" => poles(),
        "stairs" => stairs(),
        "room" => room(),
        "courtyard" => courtyard(),
        "blocks" => blocks(),
        "cards" => cards(),
        "shelves" => shelves(),
        _ => return None,
    };
    Some(Scene { source: name.to_string(), objects })
}

/// One object made of axis-aligned boxes given as (min, max) corners.
fn boxes(name: &str, albedo: Vec3, corners: &[(Vec3, Vec3)]) -> Mesh {
    let mut mesh = empty_mesh(name, albedo);
    for (min, max) in corners {
        add_box(&mut mesh, *min, *max, 1);
    }
    mesh
}

fn ground(half_extent: f32) -> Mesh {
    ground_plane("ground", Vec3::ZERO, half_extent, 16, Vec3::splat(0.8))
}

/// A block cut by deep, narrow slots (2 cm wide, 60 cm deep): occlusion deep in a slot comes
/// from walls a few pixels apart, which a sparse pattern easily misses.
fn slots() -> Vec<Mesh> {
    let mut fins = vec![(Vec3::new(-0.6, 0.0, -0.3), Vec3::new(0.6, 0.1, 0.3))];
    let (fin, gap) = (0.1, 0.02);
    let mut x = -0.6;
    while x + fin <= 0.6 + 1e-4 {
        fins.push((Vec3::new(x, 0.1, -0.3), Vec3::new(x + fin, 0.7, 0.3)));
        x += fin + gap;
    }
    vec![ground(4.0), boxes("slotted block", Vec3::new(0.7, 0.65, 0.55), &fins)]
}

/// Thin square poles (3 cm) and a fence of thin slats: objects much thinner than r_far, whose
/// back faces are close behind their front faces (the halo case of screen-space methods).
fn poles() -> Vec<Mesh> {
    let mut poles = Vec::new();
    for i in 0..5 {
        let x = -0.8 + 0.4 * i as f32;
        poles.push((Vec3::new(x - 0.015, 0.0, -0.4), Vec3::new(x + 0.015, 1.2, -0.37)));
    }
    let mut fence = vec![
        (Vec3::new(-0.9, 0.0, 0.3), Vec3::new(-0.86, 0.8, 0.34)),
        (Vec3::new(0.86, 0.0, 0.3), Vec3::new(0.9, 0.8, 0.34)),
    ];
    for j in 0..6 {
        let y = 0.15 + 0.11 * j as f32;
        fence.push((Vec3::new(-0.86, y, 0.31), Vec3::new(0.86, y + 0.04, 0.33)));
    }
    vec![
        ground(4.0),
        boxes("poles", Vec3::new(0.6, 0.6, 0.65), &poles),
        boxes("fence", Vec3::new(0.7, 0.6, 0.5), &fence),
    ]
}

/// A flight of stairs beside a wall: repeated concave edges at one scale.
fn stairs() -> Vec<Mesh> {
    let steps: Vec<(Vec3, Vec3)> = (0..8)
        .map(|i| {
            let (rise, run) = (0.15, 0.25);
            (
                Vec3::new(-0.5, 0.0, -1.0 + run * i as f32),
                Vec3::new(0.5, rise * (8 - i) as f32, -1.0 + run * (i + 1) as f32),
            )
        })
        .collect();
    let wall = [(Vec3::new(-0.6, 0.0, -1.0), Vec3::new(-0.5, 1.6, 1.0))];
    vec![
        ground(4.0),
        boxes("stairs", Vec3::new(0.75, 0.7, 0.65), &steps),
        boxes("wall", Vec3::splat(0.7), &wall),
    ]
}

/// An interior: floor, three walls and a ceiling (open at the front), with a table and a box.
/// Everything is occluded by something; the uncapped reference is dark in the corners.
fn room() -> Vec<Mesh> {
    let (w, d, h, t) = (2.0, 2.0, 1.4, 0.08);
    let shell = [
        (Vec3::new(-w, -t, -d), Vec3::new(w, 0.0, d)),
        (Vec3::new(-w, 0.0, -d - t), Vec3::new(w, h, -d)),
        (Vec3::new(-w - t, 0.0, -d - t), Vec3::new(-w, h, d)),
        (Vec3::new(w, 0.0, -d - t), Vec3::new(w + t, h, d)),
        (Vec3::new(-w - t, h, -d - t), Vec3::new(w + t, h + t, 0.4 * d)),
    ];
    let mut table = vec![(Vec3::new(-0.6, 0.45, -1.0), Vec3::new(0.4, 0.5, -0.4))];
    for (x, z) in [(-0.58, -0.98), (0.34, -0.98), (-0.58, -0.46), (0.34, -0.46)] {
        table.push((Vec3::new(x, 0.0, z), Vec3::new(x + 0.04, 0.45, z + 0.04)));
    }
    let crate_box = [(Vec3::new(1.2, 0.0, -1.9), Vec3::new(1.9, 0.5, -1.3))];
    vec![
        boxes("room", Vec3::splat(0.8), &shell),
        boxes("table", Vec3::new(0.6, 0.45, 0.3), &table),
        boxes("crate", Vec3::new(0.7, 0.6, 0.4), &crate_box),
    ]
}

/// Four wings around a square courtyard, with roofs that overhang as eaves: large walls,
/// roofs and undersides, the occluders a distant term exists for.
fn courtyard() -> Vec<Mesh> {
    let (outer, inner, h, eave) = (6.0, 3.0, 2.5, 0.5);
    let wings = [
        (Vec3::new(-outer, 0.0, -outer), Vec3::new(outer, h, -inner)),
        (Vec3::new(-outer, 0.0, inner), Vec3::new(outer, h, outer)),
        (Vec3::new(-outer, 0.0, -inner), Vec3::new(-inner, h, inner)),
        (Vec3::new(inner, 0.0, -inner), Vec3::new(outer, h, inner)),
    ];
    let roofs: Vec<(Vec3, Vec3)> = wings
        .iter()
        .map(|(min, max)| {
            let grow = Vec3::new(eave, 0.0, eave);
            (Vec3::new(min.x, h, min.z) - grow, Vec3::new(max.x, h + 0.15, max.z) + grow)
        })
        .collect();
    let well = [(Vec3::new(-0.4, 0.0, -0.4), Vec3::new(0.4, 0.6, 0.4))];
    vec![
        ground(14.0),
        boxes("wings", Vec3::new(0.8, 0.75, 0.7), &wings),
        boxes("roofs", Vec3::new(0.6, 0.35, 0.3), &roofs),
        boxes("well", Vec3::splat(0.6), &well),
    ]
}

/// A few blocks and a ball on the ground, for close-ups with a search disc of hundreds of
/// pixels (where a shared sampling pattern draws ghost copies of edges).
fn blocks() -> Vec<Mesh> {
    let stack = [
        (Vec3::new(-0.5, 0.0, -0.5), Vec3::new(0.5, 0.5, 0.5)),
        (Vec3::new(-0.3, 0.5, -0.3), Vec3::new(0.3, 0.9, 0.3)),
        (Vec3::new(0.7, 0.0, -0.2), Vec3::new(1.0, 1.0, 0.1)),
    ];
    vec![
        ground(5.0),
        boxes("blocks", Vec3::new(0.75, 0.7, 0.6), &stack),
        uv_sphere("ball", Vec3::new(-0.9, 0.3, 0.5), 0.3, 48, 96, Vec3::new(0.7, 0.7, 0.75)),
    ]
}

/// One single-sided quad (corners counter-clockwise seen from its front), its face normal at
/// every corner.
fn sheet(name: &str, albedo: Vec3, corners: [Vec3; 4]) -> Mesh {
    let normal = (corners[1] - corners[0]).cross(corners[2] - corners[0]).normalize();
    Mesh {
        name: name.into(),
        positions: corners.to_vec(),
        normals: vec![normal; 4],
        indices: vec![0, 1, 2, 0, 2, 3],
        albedo,
    }
}

/// Open geometry: a folded card standing like a tent (two single-sided sheets, fronts
/// outward, open at both ends) and a partition of one sheet turned away from the usual
/// camera. The inside of the card and the partition's back are seen from behind: the front ND
/// layer must show them, and their distant patches must block from both sides.
fn cards() -> Vec<Mesh> {
    let paper = Vec3::new(0.85, 0.85, 0.8);
    let (ridge, foot) = (Vec3::new(0.0, 0.8, 0.0), 0.5);
    vec![
        ground(4.0),
        sheet(
            "card front",
            paper,
            [
                Vec3::new(-1.0, 0.0, foot),
                Vec3::new(1.0, 0.0, foot),
                Vec3::new(1.0, ridge.y, 0.0),
                Vec3::new(-1.0, ridge.y, 0.0),
            ],
        ),
        sheet(
            "card back",
            paper,
            [
                Vec3::new(1.0, 0.0, -foot),
                Vec3::new(-1.0, 0.0, -foot),
                Vec3::new(-1.0, ridge.y, 0.0),
                Vec3::new(1.0, ridge.y, 0.0),
            ],
        ),
        // Faces −x, away from a camera on the +x side.
        sheet(
            "partition",
            Vec3::new(0.7, 0.75, 0.8),
            [
                Vec3::new(-1.6, 0.0, -1.2),
                Vec3::new(-1.6, 0.0, 1.2),
                Vec3::new(-1.6, 0.9, 1.2),
                Vec3::new(-1.6, 0.9, -1.2),
            ],
        ),
    ]
}

/// Pigeonhole shelves of thin boards (1.5 cm) on four thin legs: three by three cells 30 cm
/// wide and 35 cm deep. Seen from the front, a board is as thin along the camera's rays as a
/// pole, but it goes on, hidden, to the back panel and the next board: the deep cells are dark
/// although the ND-buffer's two layers show only thin slabs in front of them.
fn shelves() -> Vec<Mesh> {
    let (board, cell, rows, columns) = (0.015, 0.3, 3, 3);
    let (back, front, bottom) = (-0.2, 0.15, 0.12);
    let width = columns as f32 * cell + (columns + 1) as f32 * board;
    let height = rows as f32 * cell + (rows + 1) as f32 * board;
    let (left, top) = (-0.5 * width, bottom + height);
    let mut boards = vec![(Vec3::new(left, bottom, back), Vec3::new(-left, top, back + board))];
    for i in 0..=columns {
        let x = left + i as f32 * (cell + board);
        boards.push((Vec3::new(x, bottom, back + board), Vec3::new(x + board, top, front)));
    }
    for j in 0..=rows {
        let y = bottom + j as f32 * (cell + board);
        boards.push((Vec3::new(left + board, y, back + board), Vec3::new(-left - board, y + board, front)));
    }
    let leg = 0.03;
    let legs: Vec<(Vec3, Vec3)> =
        [(left, back), (-left - leg, back), (left, front - leg), (-left - leg, front - leg)]
            .iter()
            .map(|&(x, z)| (Vec3::new(x, 0.0, z), Vec3::new(x + leg, bottom, z + leg)))
            .collect();
    vec![
        ground(4.0),
        boxes("shelves", Vec3::new(0.75, 0.7, 0.6), &boards),
        boxes("legs", Vec3::new(0.5, 0.5, 0.55), &legs),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_suite_scene_builds_closed_finite_geometry() {
        for name in SUITE_SCENE_NAMES {
            let scene = suite_scene(name).unwrap_or_else(|| panic!("{name}"));
            assert!(scene.triangle_count() > 0, "{name}");
            for mesh in &scene.objects {
                assert!(mesh.positions.iter().all(|p| p.is_finite()), "{name}/{}", mesh.name);
                assert_eq!(mesh.positions.len(), mesh.normals.len());
                assert!(mesh.indices.iter().all(|&i| (i as usize) < mesh.positions.len()));
            }
            // Nothing below the ground but the room's own floor slab.
            assert!(scene.bounds().min.y >= -0.081, "{name}: {:?}", scene.bounds());
        }
        assert!(suite_scene("nope").is_none());
        for name in SUITE_SCENE_NAMES {
            assert!(crate::scene::builtin_scene_names().contains(name), "{name} is not a --scene name");
            assert!(crate::scene::builtin_scene(name).is_some());
        }
    }
}
