//! Mesh building blocks shared by the generated scenes: spheres, planes, boxes, caps, and the
//! index helpers they are made with. Same conventions as `procedural`: y up, counter-clockwise
//! front faces seen from outside, unit outward normals.

use std::f32::consts::{PI, TAU};

use glam::Vec3;

use super::Mesh;

/// Latitude-longitude sphere with poles on the y axis, exact analytic normals
/// (`(p - center) / radius`) and one welded vertex per pole, so it is closed.
///
/// Vertices lie on the true sphere and the flat triangles inside it; the gap is at most
/// [`uv_sphere_max_deviation`]. `stacks` is raised to at least 2 and `slices` to 3.
pub fn uv_sphere(name: &str, center: Vec3, radius: f32, stacks: u32, slices: u32, albedo: Vec3) -> Mesh {
    let stacks = stacks.max(2);
    let slices = slices.max(3);
    let mut directions = Vec::with_capacity(((stacks - 1) * slices + 2) as usize);
    directions.push(Vec3::Y);
    for stack in 1..stacks {
        let polar = PI * stack as f32 / stacks as f32;
        for slice in 0..slices {
            let azimuth = TAU * slice as f32 / slices as f32;
            directions.push(Vec3::new(polar.sin() * azimuth.cos(), polar.cos(), polar.sin() * azimuth.sin()));
        }
    }
    directions.push(Vec3::NEG_Y);

    let mut indices = Vec::with_capacity(6 * (stacks as usize - 1) * slices as usize);
    let first_ring = 1;
    let last_ring = 1 + (stacks - 2) * slices;
    let south_pole = last_ring + slices;
    for slice in 0..slices {
        let next = (slice + 1) % slices;
        indices.extend([0, first_ring + next, first_ring + slice]);
        indices.extend([last_ring + slice, last_ring + next, south_pole]);
    }
    // Rings run from north to south: "down" along rows and increasing azimuth along
    // columns, whose cross product points outward.
    wrapped_grid_indices(first_ring, stacks - 1, slices, false, &mut indices);

    Mesh {
        name: name.to_string(),
        positions: directions.iter().map(|&d| center + radius * d).collect(),
        normals: directions,
        indices,
        albedo,
    }
}

/// Upper bound on the distance between the true sphere and the facets of
/// [`uv_sphere`]`(_, _, radius, stacks, slices, _)`:
/// `r · (1 − cos(½·√(Δθ² + Δφ²)))` with `Δθ = π/stacks`, `Δφ = 2π/slices`.
///
/// Why it holds: every corner of a lat-long cell lies within angle `½·√(Δθ² + Δφ²)` of
/// the cell's centre (the sphere's metric `dθ² + sin²θ·dφ²` is at most the flat one), so
/// each facet lies in the half-space cut off by the plane at distance `r·cos` of that
/// angle from the centre. For 96 × 192 this is `r · 2.7e-4`; the bound is nearly tight
/// at the equator.
pub fn uv_sphere_max_deviation(radius: f32, stacks: u32, slices: u32) -> f32 {
    let d_polar = PI / stacks.max(2) as f32;
    let d_azimuth = TAU / slices.max(3) as f32;
    let half_diagonal = 0.5 * (d_polar * d_polar + d_azimuth * d_azimuth).sqrt();
    radius * (1.0 - half_diagonal.cos())
}

/// Horizontal square grid at height `center.y`, facing +y, spanning
/// `center ± half_extent` in x and z. A grid rather than one quad so that per-vertex
/// effects and depth precision behave like on the other objects.
pub fn ground_plane(name: &str, center: Vec3, half_extent: f32, subdivisions: u32, albedo: Vec3) -> Mesh {
    let cells = subdivisions.max(1);
    let side = cells + 1;
    let mut positions = Vec::with_capacity((side * side) as usize);
    for row in 0..side {
        let z = center.z - half_extent + 2.0 * half_extent * row as f32 / cells as f32;
        for column in 0..side {
            let x = center.x - half_extent + 2.0 * half_extent * column as f32 / cells as f32;
            positions.push(Vec3::new(x, center.y, z));
        }
    }
    let mut indices = Vec::with_capacity(6 * (cells * cells) as usize);
    for row in 0..cells {
        for column in 0..cells {
            let corner = row * side + column;
            let (plus_x, plus_z) = (corner + 1, corner + side);
            // (+z) × (+x) = +y: counter-clockwise seen from above.
            indices.extend([corner, plus_z, plus_x]);
            indices.extend([plus_x, plus_z, plus_z + 1]);
        }
    }
    Mesh { name: name.to_string(), normals: vec![Vec3::Y; positions.len()], positions, indices, albedo }
}

/// Indices for `rows` rings of `columns` vertices each, stored row-major from
/// `first`; columns always wrap, rows wrap if `wrap_rows` (a torus).
/// Triangles are counter-clockwise when viewed from the side that
/// `(next column − vertex) × (next row − vertex)` points to.
pub(crate) fn wrapped_grid_indices(first: u32, rows: u32, columns: u32, wrap_rows: bool, out: &mut Vec<u32>) {
    let row_pairs = if wrap_rows { rows } else { rows.saturating_sub(1) };
    for row in 0..row_pairs {
        let next_row = (row + 1) % rows;
        for column in 0..columns {
            let next_column = (column + 1) % columns;
            let at = |r: u32, c: u32| first + r * columns + c;
            out.extend([at(row, column), at(row, next_column), at(next_row, column)]);
            out.extend([at(row, next_column), at(next_row, next_column), at(next_row, column)]);
        }
    }
}

/// Closes a planar ring with a triangle fan around `center`, on new vertices with the
/// flat normal `facing`; the winding is chosen from the geometry so it faces that way.
pub(crate) fn add_fan_cap(mesh: &mut Mesh, ring: &[Vec3], center: Vec3, facing: Vec3) {
    let Some((&first, &second)) = ring.first().zip(ring.get(1)) else {
        return;
    };
    let ring_forward_faces_out = (first - center).cross(second - center).dot(facing) > 0.0;
    let hub = mesh.positions.len() as u32;
    mesh.positions.push(center);
    mesh.positions.extend_from_slice(ring);
    mesh.normals.resize(mesh.positions.len(), facing);
    let count = ring.len() as u32;
    for k in 0..count {
        let (a, b) = (hub + 1 + k, hub + 1 + (k + 1) % count);
        if ring_forward_faces_out {
            mesh.indices.extend([hub, a, b]);
        } else {
            mesh.indices.extend([hub, b, a]);
        }
    }
}

/// Appends an axis-aligned box with flat-shaded faces, each an `n × n` grid. Corner and
/// edge positions are computed from integer lattice coordinates, so the faces meet
/// bit-exactly and the box is closed.
pub(crate) fn add_box(mesh: &mut Mesh, min: Vec3, max: Vec3, n: u32) {
    let n = n.max(1);
    let size = max - min;
    let lattice = |l: [u32; 3]| min + size * Vec3::new(l[0] as f32, l[1] as f32, l[2] as f32) / n as f32;
    // (fixed axis, fixed at max?, u axis, v axis) with u × v pointing outward.
    let faces = [
        (0, true, 1, 2),
        (0, false, 2, 1),
        (1, true, 2, 0),
        (1, false, 0, 2),
        (2, true, 0, 1),
        (2, false, 1, 0),
    ];
    for (axis, at_max, u_axis, v_axis) in faces {
        let mut normal = Vec3::ZERO;
        normal[axis] = if at_max { 1.0 } else { -1.0 };
        let start = mesh.positions.len() as u32;
        for j in 0..=n {
            for i in 0..=n {
                let mut l = [0; 3];
                l[axis] = if at_max { n } else { 0 };
                l[u_axis] = i;
                l[v_axis] = j;
                mesh.positions.push(lattice(l));
                mesh.normals.push(normal);
            }
        }
        let stride = n + 1;
        for j in 0..n {
            for i in 0..n {
                let at = start + j * stride + i;
                mesh.indices.extend([at, at + 1, at + stride]);
                mesh.indices.extend([at + 1, at + stride + 1, at + stride]);
            }
        }
    }
}

pub(crate) fn empty_mesh(name: &str, albedo: Vec3) -> Mesh {
    Mesh { name: name.to_string(), positions: Vec::new(), normals: Vec::new(), indices: Vec::new(), albedo }
}

pub(crate) fn append(dst: &mut Mesh, src: &Mesh) {
    let offset = dst.positions.len() as u32;
    dst.positions.extend_from_slice(&src.positions);
    dst.normals.extend_from_slice(&src.normals);
    dst.indices.extend(src.indices.iter().map(|&i| i + offset));
}

pub(crate) fn smoothstep(edge0: f32, edge1: f32, x: f32) -> f32 {
    let t = ((x - edge0) / (edge1 - edge0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}
