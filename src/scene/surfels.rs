//! Surfels: the distant occluders of objects without a volume to fill with spheres (walls,
//! floors, roofs, single-sided sheets, triangle soups).
//!
//! The surface is cut into cells of a grid of side `spacing`; the triangles of each cell that
//! face about the same way (one of six normal directions) make one surfel: the area-weighted
//! centroid, the area-weighted mean normal `m`, and the projected area `A = |Σ aᵢ nᵢ|`.
//! The distant pass sizes a surfel *per receiver*, as the image-space pass sizes its samples
//! (paper §4.2): seen from P at angle φ to `m` it is the sphere of radius² `A·cosφ/π`, whose
//! cross-section is the patch's area as seen from P, so far away it occludes the patch's form
//! factor. A receiver behind the patch (cosφ ≤ 0) or in its plane (a receiver on the same
//! wall) gets nothing: a flat surface does not occlude itself, and the two faces of a thin
//! slab occlude only their own sides.
//!
//! The union of occluders (`--distant-accumulation bitmask`) takes a surfel as the planar
//! patch it is: the part of the plane through the centroid (normal `m`) over the rectangle that
//! its triangles cover in the cell, measured along the two world axes across `m`'s dominant
//! axis ([`Surfel::patch`]). Neighbouring cells' patches of a wall then tile it without gaps,
//! and a patch ends where its triangles end, so it never pokes through a nearby surface.

use std::collections::HashMap;

use glam::{Vec2, Vec3, Vec4};

use super::{Mesh, Sphere};

/// One surfel: `sphere.radius` is `sqrt(A/π)` (its size seen head-on), `facing` the unit normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Surfel {
    pub sphere: Sphere,
    pub facing: Vec3,
    pub patch: SurfelPatch,
}

/// The shape of a surfel's patch, as the distant pass's union tests it (GPU layout: std430
/// `{ vec4 rect; uvec4 cell; }`, see `glsl/include/distant_constants.glsl`).
///
/// - `rect`: a rectangle along the world axes (u, v) across the normal's dominant axis
///   ([`patch_axes`]): its centre's offset from the surfel's centre (x, y) and half sizes
///   (z, w);
/// - `cell`: which quarters × quarters of the surfel's grid cell its triangles touch (a 4 × 4
///   occupancy mask, bit 4·row + column, rows along v), so disjoint pieces in one cell do
///   not become one plate: the cell's side (f32 bits), the mask, and the cell's (u, v) corner
///   relative to the surfel's centre (f32 bits). A mask of `0xffff` covers the whole
///   rectangle whatever the cell.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct SurfelPatch {
    pub rect: [f32; 4],
    pub cell: [u32; 4],
}

/// Every quarter of the cell.
pub const FULL_OCCUPANCY: u32 = crate::shader_interface::SURFEL_FULL_OCCUPANCY;

/// Bit of `cell[1]` above the occupancy mask: the patch blocks from both sides (a surfel of an
/// open sheet, which has no other face to block a receiver behind it).
pub const TWO_SIDED: u32 = crate::shader_interface::SURFEL_TWO_SIDED;

/// Bit of `cell[1]`: the patch is flat (its projected area is at least [`SURFEL_FLATNESS`] of
/// its triangles' area), so under the union it reaches at least as far as the surfel levels'
/// hand-over even where it covers a sliver of its cell (see `surfel_reach_radius` in
/// glsl/include/distant_occlusion.glsl).
pub const FLAT: u32 = crate::shader_interface::SURFEL_FLAT;

/// |Σ aᵢnᵢ| / Σ aᵢ from which a patch counts as flat: a box face or a wall's piece is 1, a
/// marble's or a torus's piece of a cell well under it.
pub const SURFEL_FLATNESS: f32 = 0.99;

impl SurfelPatch {
    /// A rectangle with no cell mask (all of it counts).
    pub fn rectangle(rect: Vec4) -> Self {
        SurfelPatch { rect: rect.to_array(), cell: [0, FULL_OCCUPANCY, 0, 0] }
    }

    /// A rectangle within a grid cell of side `side` whose (u, v) corner lies at `corner` from
    /// the surfel's centre, with the cell's quarters in `occupancy` (see the type's docs).
    pub fn in_cell(rect: Vec4, side: f32, corner: Vec2, occupancy: u32) -> Self {
        SurfelPatch {
            rect: rect.to_array(),
            cell: [side.to_bits(), occupancy, corner.x.to_bits(), corner.y.to_bits()],
        }
    }

    pub fn rect(&self) -> Vec4 {
        Vec4::from_array(self.rect)
    }

    pub fn occupancy(&self) -> u32 {
        self.cell[1] & FULL_OCCUPANCY
    }

    /// The same patch, flagged flat ([`FLAT`]): it reaches at least to the surfel levels'
    /// hand-over under the union.
    pub fn flat(mut self) -> Self {
        self.cell[1] |= FLAT;
        self
    }

    pub fn is_flat(&self) -> bool {
        self.cell[1] & FLAT != 0
    }

    /// The same patch, blocking receivers on both of its sides ([`TWO_SIDED`]).
    pub fn two_sided(mut self) -> Self {
        self.cell[1] |= TWO_SIDED;
        self
    }

    pub fn is_two_sided(&self) -> bool {
        self.cell[1] & TWO_SIDED != 0
    }

    /// Whether the point at `uv` (relative to the surfel's centre, along [`patch_axes`]) lies
    /// on the patch: inside the rectangle and in a quarter of the cell its triangles touch.
    pub fn contains(&self, uv: Vec2) -> bool {
        let r = self.rect();
        let inside = (uv.x - r.x).abs() <= r.z && (uv.y - r.y).abs() <= r.w;
        if !inside || self.occupancy() == FULL_OCCUPANCY {
            return inside;
        }
        let side = f32::from_bits(self.cell[0]);
        let corner = Vec2::new(f32::from_bits(self.cell[2]), f32::from_bits(self.cell[3]));
        let quarter = ((uv - corner) / (0.25 * side)).floor().clamp(Vec2::ZERO, Vec2::splat(3.0));
        self.occupancy() & (1 << (quarter.y as u32 * 4 + quarter.x as u32)) != 0
    }
}

/// The world axes a patch's rectangle is measured along: (u, v) = the two axes after the
/// dominant axis of `m` in cyclic order (dominant x: (y, z), y: (z, x), z: (x, y)). Ties go to
/// the earlier axis, as in `glsl/include/distant_mask.glsl`.
pub fn patch_axes(m: Vec3) -> (usize, usize) {
    let axis = dominant_axis(m);
    ((axis + 1) % 3, (axis + 2) % 3)
}

fn dominant_axis(n: Vec3) -> usize {
    let a = n.abs();
    if a.x >= a.y && a.x >= a.z {
        0
    } else if a.y >= a.z {
        1
    } else {
        2
    }
}

struct Cell {
    area: f32,
    weighted_position: Vec3,
    weighted_normal: Vec3,
    /// Bounds of the cell's sub-triangles along its bucket's (u, v, dominant) axes.
    lo: Vec3,
    hi: Vec3,
    /// The quarters × quarters of the cell face (u, v) its sub-triangles touch.
    occupancy: u32,
}

impl Default for Cell {
    fn default() -> Self {
        Cell {
            area: 0.0,
            weighted_position: Vec3::ZERO,
            weighted_normal: Vec3::ZERO,
            lo: Vec3::splat(f32::INFINITY),
            hi: Vec3::splat(f32::NEG_INFINITY),
            occupancy: 0,
        }
    }
}

/// Which of the six axis directions a unit normal is nearest (so a thin slab's two faces, or
/// the two sides of a fold, fall into different surfels of a cell).
pub(crate) fn normal_bucket(n: Vec3) -> u8 {
    let axis = dominant_axis(n);
    axis as u8 * 2 + (n[axis] < 0.0) as u8
}

/// A bucket's (u, v, dominant) world axes: see [`patch_axes`].
fn bucket_axes(bucket: u8) -> [usize; 3] {
    let axis = bucket as usize / 2;
    [(axis + 1) % 3, (axis + 2) % 3, axis]
}

/// The patch's rectangle ([`Surfel::patch`]): the bounds of the cell's triangles along
/// (u, v), shrunk about its centre where it is larger than the patch's area (a curved or
/// ragged patch does not fill its bounds) or where the plane over it would leave the
/// triangles' extent along the dominant axis (a tilted plane over a wide rectangle pokes out
/// of the cell, through whatever surface lies beside it).
#[allow(clippy::too_many_arguments)]
fn patch_rectangle(
    cell: &Cell,
    corner: Vec2,
    spacing: f32,
    centre: Vec3,
    m: Vec3,
    axes: [usize; 3],
    projected: f32,
) -> Vec4 {
    let centre = Vec3::from(axes.map(|axis| centre[axis]));
    let m = Vec3::from(axes.map(|axis| m[axis]));
    let middle = 0.5 * (cell.lo + cell.hi).truncate() - centre.truncate();
    let mut half = 0.5 * (cell.hi - cell.lo).truncate();
    let dominant = m.z.abs().max(1e-6);
    // What the patch covers on its plane: the occupied quarters of the cell within the bounds.
    let (lo, hi) = (cell.lo.truncate(), cell.hi.truncate());
    let quarter = 0.25 * spacing;
    let covered: f32 = (0..16)
        .filter(|bit| cell.occupancy & (1 << bit) != 0)
        .map(|bit| {
            let q_lo = corner + Vec2::new((bit % 4) as f32, (bit / 4) as f32) * quarter;
            let overlap = (hi.min(q_lo + quarter) - lo.max(q_lo)).max(Vec2::ZERO);
            overlap.x * overlap.y
        })
        .sum();
    let rect_area = covered / dominant;
    if rect_area > projected {
        half *= (projected / rect_area).sqrt();
    }
    // The plane's height along the dominant axis (from the centroid) at the rectangle's
    // centre, and how much it changes out to the corners.
    let height = -(m.x * middle.x + m.y * middle.y) / m.z;
    let slope = (m.x.abs() * half.x + m.y.abs() * half.y) / dominant;
    let (below, above) = (cell.lo.z - centre.z, cell.hi.z - centre.z);
    if slope > 0.0 {
        let fits = ((above - height) / slope).min((height - below) / slope);
        half *= fits.clamp(0.0, 1.0);
    }
    Vec4::new(middle.x, middle.y, half.x, half.y)
}

/// Total triangle area of `mesh`.
pub fn surface_area(mesh: &Mesh) -> f32 {
    mesh.indices
        .chunks_exact(3)
        .map(|t| {
            let [a, b, c] = [t[0], t[1], t[2]].map(|i| mesh.positions[i as usize]);
            0.5 * (b - a).cross(c - a).length()
        })
        .sum()
}

/// How far (as a fraction of the cell's side) a piece of surface may lie off its cell's mean
/// plane before it makes a surfel of its own (a layer). Two parallel faces in one cell (a box
/// in front of another, the treads of a stair, a CAD part's stacked plates) otherwise merge
/// into one patch on a plane between them: in front of the farther face, it blocks most of
/// its receivers' sky. Chosen on the evaluation suite (README, "Surfel layers").
pub const SURFEL_LAYER_TOLERANCE: f32 = 0.25;

/// A piece of a triangle at most half a cell across: what a cell accumulates.
struct Piece {
    corners: [Vec3; 3],
    centroid: Vec3,
    area: f32,
    normal: Vec3,
    bucket: u8,
}

/// Every triangle of `mesh` split into n² pieces with edges at most half of `spacing`, so
/// every cell a triangle crosses gets its share of the area (degenerate triangles skipped).
fn for_each_piece(mesh: &Mesh, spacing: f32, mut visit: impl FnMut(&Piece)) {
    for t in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|i| mesh.positions[i as usize]);
        let cross = (b - a).cross(c - a);
        let area = 0.5 * cross.length();
        // Degenerate (zero-area or non-finite) triangles stand for no surface.
        if area.is_nan() || area <= 0.0 {
            continue;
        }
        let normal = cross / (2.0 * area);
        let bucket = normal_bucket(normal);
        let longest = (b - a).length().max((c - b).length()).max((a - c).length());
        let n = ((2.0 * longest / spacing).ceil() as usize).clamp(1, 256);
        let share = area / (n * n) as f32;
        let at = |u: f32, v: f32| a + (b - a) * (u / n as f32) + (c - a) * (v / n as f32);
        for i in 0..n {
            for j in 0..n - i {
                let (i, j) = (i as f32, j as f32);
                // The upward sub-triangle and (where present) the downward one beside it.
                let upward = [at(i, j), at(i + 1.0, j), at(i, j + 1.0)];
                let downward = [at(i + 1.0, j), at(i, j + 1.0), at(i + 1.0, j + 1.0)];
                let pieces = if i + j + 1.0 < n as f32 { &[upward, downward][..] } else { &[upward][..] };
                for &corners in pieces {
                    let centroid = (corners[0] + corners[1] + corners[2]) / 3.0;
                    visit(&Piece { corners, centroid, area: share, normal, bucket });
                }
            }
        }
    }
}

/// Surfels of `mesh` on a grid of side `spacing` (world units). Each triangle is split into
/// points a cell or less apart, so large triangles spread over the cells they cross. The
/// pieces of a cell that face about the same way make one surfel per layer: a first pass
/// finds each cell's mean plane, a second sorts the pieces by their distance off it in steps
/// of [`SURFEL_LAYER_TOLERANCE`] × `spacing` (a flat or gently curved patch stays one layer).
/// The grid's corner is at `origin` (the scene's lowest corner): moving the scene moves the
/// grid with it, so its surfels, and the distant term, do not depend on where it stands.
pub fn surface_surfels(mesh: &Mesh, spacing: f32, origin: Vec3) -> Vec<Surfel> {
    let cell_of = |p: Vec3| ((p - origin) / spacing).floor().as_ivec3().to_array();
    let mut planes: HashMap<([i32; 3], u8), (f32, Vec3, Vec3)> = HashMap::new();
    for_each_piece(mesh, spacing, |piece| {
        let plane =
            planes.entry((cell_of(piece.centroid), piece.bucket)).or_insert((0.0, Vec3::ZERO, Vec3::ZERO));
        plane.0 += piece.area;
        plane.1 += piece.centroid * piece.area;
        plane.2 += piece.normal * piece.area;
    });
    let step = SURFEL_LAYER_TOLERANCE * spacing;
    let mut cells: HashMap<([i32; 3], u8, i32), Cell> = HashMap::new();
    for_each_piece(mesh, spacing, |piece| {
        let key = cell_of(piece.centroid);
        let (area, weighted_position, weighted_normal) = planes[&(key, piece.bucket)];
        let off_plane = (piece.centroid - weighted_position / area).dot(weighted_normal.normalize_or_zero());
        let layer = (off_plane / step).round() as i32;
        let axes = bucket_axes(piece.bucket);
        let cell = cells.entry((key, piece.bucket, layer)).or_default();
        cell.area += piece.area;
        cell.weighted_position += piece.centroid * piece.area;
        cell.weighted_normal += piece.normal * piece.area;
        // Clipped to the cell: a sub-triangle may reach a little into the next.
        let cell_lo = Vec3::from(axes.map(|axis| key[axis] as f32 * spacing + origin[axis]));
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for corner in piece.corners {
            let local = Vec3::from(axes.map(|axis| corner[axis])).clamp(cell_lo, cell_lo + spacing);
            lo = lo.min(local);
            hi = hi.max(local);
        }
        cell.lo = cell.lo.min(lo);
        cell.hi = cell.hi.max(hi);
        // The quarters of the cell face its bounds touch.
        let quarter = |x: f32| ((x / (0.25 * spacing)).floor() as i32).clamp(0, 3) as u32;
        let (lo, hi) = ((lo - cell_lo).truncate(), (hi - cell_lo).truncate());
        for row in quarter(lo.y)..=quarter(hi.y) {
            for column in quarter(lo.x)..=quarter(hi.x) {
                cell.occupancy |= 1 << (row * 4 + column);
            }
        }
    });
    let mut keys: Vec<_> = cells.keys().copied().collect();
    keys.sort_unstable();
    keys.into_iter()
        .filter_map(|key| {
            let cell = &cells[&key];
            let projected = cell.weighted_normal.length();
            (projected > 0.0).then(|| {
                let centre = cell.weighted_position / cell.area;
                let facing = cell.weighted_normal / projected;
                let (cell_key, bucket, _) = key;
                let axes = bucket_axes(bucket);
                let patch = if patch_axes(facing) == (axes[0], axes[1]) {
                    let cell_corner = Vec2::new(
                        cell_key[axes[0]] as f32 * spacing + origin[axes[0]],
                        cell_key[axes[1]] as f32 * spacing + origin[axes[1]],
                    );
                    let rect = patch_rectangle(cell, cell_corner, spacing, centre, facing, axes, projected);
                    let corner = cell_corner - Vec2::new(centre[axes[0]], centre[axes[1]]);
                    SurfelPatch::in_cell(rect, spacing, corner, cell.occupancy)
                } else {
                    // The mean normal leans to another axis than its triangles' (a tie): a
                    // square of the patch's area about the centroid.
                    SurfelPatch::rectangle(Vec4::new(
                        0.0,
                        0.0,
                        0.5 * projected.sqrt(),
                        0.5 * projected.sqrt(),
                    ))
                };
                let patch = if projected >= SURFEL_FLATNESS * cell.area { patch.flat() } else { patch };
                Surfel {
                    sphere: Sphere::new(centre, (projected / std::f32::consts::PI).sqrt()),
                    facing,
                    patch,
                }
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_square_becomes_one_surfel_per_cell_with_its_area() {
        let plane = super::super::ground_plane("floor", Vec3::ZERO, 2.0, 4, Vec3::ONE);
        let surfels = surface_surfels(&plane, 1.0, Vec3::ZERO);
        // A 4 × 4 square on a grid of side 1: 16 cells (the plane lies on a cell boundary in y,
        // so all in one layer).
        assert_eq!(surfels.len(), 16);
        let area: f32 =
            surfels.iter().map(|s| std::f32::consts::PI * s.sphere.radius * s.sphere.radius).sum();
        assert!((area - 16.0).abs() < 1e-3, "area {area}");
        for s in &surfels {
            assert!((s.facing - Vec3::Y).length() < 1e-5);
            assert!((s.sphere.radius - (1.0 / std::f32::consts::PI).sqrt()).abs() < 1e-4);
            assert!(s.sphere.center().y.abs() < 1e-6);
            // The patch is the cell's face: it tiles the square with its neighbours.
            assert!(
                (s.patch.rect() - Vec4::new(0.0, 0.0, 0.5, 0.5)).abs().max_element() < 1e-4,
                "{:?}",
                s.patch
            );
            assert_eq!(s.patch.occupancy(), FULL_OCCUPANCY);
        }
    }

    #[test]
    fn a_patch_covers_only_what_its_triangles_cover() {
        // A strip 0.4 wide (x in 0.1..0.5) across one cell of side 1 (z in 0..1), facing up:
        // (u, v) = (z, x).
        let mut strip = super::super::ground_plane("strip", Vec3::new(0.3, 0.25, 0.5), 0.5, 8, Vec3::ONE);
        for p in &mut strip.positions {
            p.x = 0.3 + (p.x - 0.3) * 0.4;
        }
        let surfels = surface_surfels(&strip, 1.0, Vec3::ZERO);
        assert_eq!(surfels.len(), 1);
        let s = surfels[0];
        assert!((s.sphere.center() - Vec3::new(0.3, 0.25, 0.5)).length() < 1e-4);
        assert!((s.patch.rect() - Vec4::new(0.0, 0.0, 0.5, 0.2)).abs().max_element() < 1e-4, "{:?}", s.patch);
    }

    #[test]
    fn a_curved_patch_shrinks_to_its_area() {
        // A cap of a sphere of radius 2 through one cell: it spans the cell in x and z but
        // its area seen along y is less, and the tangent plane at its centroid would leave
        // the cap's height range over the full cell.
        let sphere = super::super::uv_sphere("ball", Vec3::new(0.5, -1.5, 0.5), 2.0, 64, 128, Vec3::ONE);
        let surfels = surface_surfels(&sphere, 1.0, Vec3::ZERO);
        let top = surfels
            .iter()
            .find(|s| {
                (s.sphere.center().x - 0.5).abs() < 0.05
                    && (s.sphere.center().z - 0.5).abs() < 0.05
                    && s.facing.y > 0.99
            })
            .expect("the cell at the top of the ball");
        let area = std::f32::consts::PI * top.sphere.radius * top.sphere.radius;
        let rect = top.patch.rect();
        let rect_area = 4.0 * rect.z * rect.w / top.facing.y;
        assert!(rect_area <= area * 1.001, "rectangle {rect_area} vs patch {area}");
        assert!(rect.z > 0.4 && rect.w > 0.4, "a nearly flat cap keeps most of the cell: {rect}");
    }

    #[test]
    fn disjoint_pieces_in_a_cell_do_not_become_one_plate() {
        // Two 0.2 × 0.2 squares facing up in opposite corners of the cell [0, 1]² (x, z). (The
        // rectangle shrinks to their area over the quarters they touch: 0.08 of 0.125.)
        let mut pieces = super::super::ground_plane("a", Vec3::new(0.1, 0.3, 0.1), 0.1, 2, Vec3::ONE);
        let other = super::super::ground_plane("b", Vec3::new(0.9, 0.3, 0.9), 0.1, 2, Vec3::ONE);
        let offset = pieces.positions.len() as u32;
        pieces.positions.extend(other.positions.iter().copied());
        pieces.normals.extend(other.normals.iter().copied());
        pieces.indices.extend(other.indices.iter().map(|i| i + offset));
        let surfels = surface_surfels(&pieces, 1.0, Vec3::ZERO);
        assert_eq!(surfels.len(), 1);
        let s = surfels[0];
        // (u, v) = (z, x), relative to the centroid (0.5, 0.3, 0.5).
        let at = |x: f32, z: f32| s.patch.contains(Vec2::new(z - 0.5, x - 0.5));
        assert!(at(0.15, 0.15) && at(0.85, 0.85), "the pieces are on the patch: {:?}", s.patch);
        assert!(
            !at(0.5, 0.5) && !at(0.1, 0.9) && !at(0.9, 0.1),
            "the gap between them is not: {:?}",
            s.patch
        );
    }

    #[test]
    fn a_thin_slabs_faces_make_separate_surfels() {
        // Within one grid cell (x, z in 0.5..1.5, spacing 2).
        let mut top = super::super::ground_plane("top", Vec3::new(1.0, 0.01, 1.0), 0.5, 1, Vec3::ONE);
        let bottom = super::super::ground_plane("bottom", Vec3::new(1.0, 0.0, 1.0), 0.5, 1, Vec3::ONE);
        // The bottom face looks down.
        let offset = top.positions.len() as u32;
        top.positions.extend(bottom.positions.iter().copied());
        top.normals.extend(bottom.normals.iter().map(|n| -*n));
        top.indices.extend(
            bottom.indices.chunks_exact(3).flat_map(|t| [t[0] + offset, t[2] + offset, t[1] + offset]),
        );
        let surfels = surface_surfels(&top, 2.0, Vec3::ZERO);
        assert_eq!(surfels.len(), 2);
        let ups = surfels.iter().filter(|s| s.facing.y > 0.99).count();
        let downs = surfels.iter().filter(|s| s.facing.y < -0.99).count();
        assert_eq!((ups, downs), (1, 1));
    }

    /// Two parallel plates in one cell, facing the same way (a step, a box in front of
    /// another): one surfel each, on its own plane, not one on a plane between them, which
    /// would stand in front of the lower plate and block its receivers' sky.
    #[test]
    fn parallel_plates_in_a_cell_keep_their_own_planes() {
        let spacing = 2.0;
        let gap = 0.6 * spacing;
        // Both within the cell x, z in 0..2, y in 0..2, facing +y.
        let mut plates = super::super::ground_plane("low", Vec3::new(1.0, 0.2, 1.0), 0.5, 1, Vec3::ONE);
        let high = super::super::ground_plane("high", Vec3::new(1.0, 0.2 + gap, 1.0), 0.5, 1, Vec3::ONE);
        let offset = plates.positions.len() as u32;
        plates.positions.extend(high.positions.iter().copied());
        plates.normals.extend(high.normals.iter().copied());
        plates.indices.extend(high.indices.iter().map(|i| i + offset));
        let surfels = surface_surfels(&plates, spacing, Vec3::ZERO);
        let mut heights: Vec<f32> = surfels.iter().map(|s| s.sphere.center().y).collect();
        heights.sort_by(f32::total_cmp);
        assert_eq!(heights.len(), 2, "{surfels:?}");
        assert!((heights[0] - 0.2).abs() < 1e-4 && (heights[1] - 0.2 - gap).abs() < 1e-4, "{heights:?}");
        // A tilted plate spans most of the cell along its dominant axis but lies on one
        // plane: one surfel (layers follow the distance off the plane, not the axis).
        let mut tilted = super::super::ground_plane("tilted", Vec3::new(1.0, 0.0, 1.0), 0.9, 4, Vec3::ONE);
        for p in &mut tilted.positions {
            p.y = 0.05 + 0.9 * (p.x - 0.1);
        }
        let surfels = surface_surfels(&tilted, spacing, Vec3::ZERO);
        assert_eq!(surfels.len(), 1, "{surfels:?}");
    }
}
