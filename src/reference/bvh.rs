//! A bounding volume hierarchy for the CPU reference: binned-SAH build, flattened nodes,
//! iterative traversal with a fixed stack. One BVH type serves triangles and spheres alike;
//! the primitive test is supplied through [`Primitives`].
//!
//! Why our own and not a crate: the reference must be readable next to the paper, and the two
//! queries it needs (closest hit for primary rays, any hit within `t_max` for occlusion) fit in
//! a page. The build returns a permutation so callers store their primitives in leaf order,
//! which keeps each leaf's data contiguous in memory.

use glam::Vec3;

use crate::scene::Aabb;

/// Largest number of primitives in one leaf; the SAH usually stops splitting earlier.
const MAX_LEAF: usize = 8;
/// Bins per axis for the SAH sweep: 16 is within a few percent of a full sweep.
const BINS: usize = 16;
/// Cost of one node visit relative to one primitive test (the usual SAH constants).
const TRAVERSAL_COST: f32 = 1.0;
const INTERSECT_COST: f32 = 1.0;
/// Below this depth SAH picks the split; deeper, splits halve the primitive count, so the
/// tree depth stays under `SAH_DEPTH + log2(n)` and the traversal stack cannot overflow.
const SAH_DEPTH: usize = 40;
const STACK: usize = SAH_DEPTH + 40;

/// A primary-ray hit. Normals are unit length but not yet oriented towards the viewer.
#[derive(Clone, Copy, Debug)]
pub struct SurfaceHit {
    /// Distance along the (unit) ray.
    pub t: f32,
    pub point: Vec3,
    /// The true surface's normal: the face normal of a triangle, the radial one of a sphere.
    pub geometric_normal: Vec3,
    /// Interpolated from the vertex normals (equal to the geometric one for spheres).
    pub shading_normal: Vec3,
}

/// A ray with a precomputed reciprocal direction for the slab test.
#[derive(Clone, Copy, Debug)]
pub struct Ray {
    pub origin: Vec3,
    /// Unit length: every `t` in this module is a distance.
    pub direction: Vec3,
    inverse_direction: Vec3,
}

impl Ray {
    pub fn new(origin: Vec3, direction: Vec3) -> Self {
        // A zero component would give 0 · ∞ = NaN in the slab test when the origin lies on a
        // slab plane; a huge finite reciprocal gives the right answer instead.
        let safe = |d: f32| if d.abs() < 1e-20 { 1e-20f32.copysign(d) } else { d };
        let inverse_direction =
            Vec3::new(1.0 / safe(direction.x), 1.0 / safe(direction.y), 1.0 / safe(direction.z));
        Ray { origin, direction, inverse_direction }
    }
}

/// What a BVH indexes: primitives addressed by their position in leaf order.
pub trait Primitives {
    /// Distance `t` in `(t_min, t_max)` at which `ray` hits primitive `index`, if it does.
    fn intersect(&self, index: usize, ray: &Ray, t_min: f32, t_max: f32) -> Option<f32>;
}

/// 32 bytes, two per cache line. Interior nodes have `count == 0`; their left child follows
/// them directly (depth-first layout) and `first` is the right child. Leaves hold primitives
/// `first .. first + count`.
#[derive(Clone, Copy, Debug)]
#[repr(C)]
struct Node {
    min: Vec3,
    first: u32,
    max: Vec3,
    count: u32,
}

impl Node {
    /// Entry distance of `ray` into the node's box within `[t_min, t_max]`, if it enters.
    #[inline(always)]
    fn enter(&self, ray: &Ray, t_min: f32, t_max: f32) -> Option<f32> {
        let t0 = (self.min - ray.origin) * ray.inverse_direction;
        let t1 = (self.max - ray.origin) * ray.inverse_direction;
        let near = t0.min(t1).max_element().max(t_min);
        let far = t0.max(t1).min_element().min(t_max);
        (near <= far).then_some(near)
    }
}

#[derive(Clone, Debug)]
pub struct Bvh {
    nodes: Vec<Node>,
}

impl Bvh {
    /// Builds over primitives with the given bounds. Returns the tree and the leaf order:
    /// `order[i]` is the input index of the primitive that the tree calls `i`. Callers permute
    /// their data by `order` before querying.
    pub fn build(bounds: &[Aabb]) -> (Bvh, Vec<u32>) {
        let mut items: Vec<Item> = bounds
            .iter()
            .enumerate()
            .map(|(index, b)| Item { bounds: *b, centroid: b.center(), index: index as u32 })
            .collect();
        // An empty input gives a tree without nodes, which every query treats as a miss.
        let mut nodes = Vec::with_capacity(2 * bounds.len());
        if items.is_empty() {
            return (Bvh { nodes }, Vec::new());
        }
        build_node(&mut nodes, &mut items, 0, 0);
        let order = items.iter().map(|item| item.index).collect();
        (Bvh { nodes }, order)
    }

    /// Nearest primitive hit in `(t_min, t_max)`: its leaf-order index and distance.
    pub fn closest_hit<P: Primitives>(
        &self,
        primitives: &P,
        ray: &Ray,
        t_min: f32,
        t_max: f32,
    ) -> Option<(usize, f32)> {
        let mut best: Option<(usize, f32)> = None;
        let mut t_best = t_max;
        let t_root = self.nodes.first()?.enter(ray, t_min, t_best)?;
        // Entries are (node, entry distance); nodes entered beyond the best hit are skipped.
        let mut stack = [(0u32, 0f32); STACK];
        stack[0] = (0, t_root);
        let mut depth = 1;
        while depth > 0 {
            depth -= 1;
            let (index, t_enter) = stack[depth];
            if t_enter > t_best {
                continue;
            }
            let node = &self.nodes[index as usize];
            if node.count > 0 {
                for primitive in node.first as usize..(node.first + node.count) as usize {
                    if let Some(t) = primitives.intersect(primitive, ray, t_min, t_best) {
                        t_best = t;
                        best = Some((primitive, t));
                    }
                }
                continue;
            }
            let (left, right) = (index + 1, node.first);
            let hit_left = self.nodes[left as usize].enter(ray, t_min, t_best);
            let hit_right = self.nodes[right as usize].enter(ray, t_min, t_best);
            // Push the farther child first so the nearer one is popped next.
            match (hit_left, hit_right) {
                (Some(l), Some(r)) => {
                    let (near, far) = if l <= r { ((left, l), (right, r)) } else { ((right, r), (left, l)) };
                    stack[depth] = far;
                    stack[depth + 1] = near;
                    depth += 2;
                }
                (Some(l), None) => {
                    stack[depth] = (left, l);
                    depth += 1;
                }
                (None, Some(r)) => {
                    stack[depth] = (right, r);
                    depth += 1;
                }
                (None, None) => {}
            }
        }
        best
    }

    /// Whether any primitive is hit in `(t_min, t_max)`; stops at the first hit found.
    pub fn any_hit<P: Primitives>(&self, primitives: &P, ray: &Ray, t_min: f32, t_max: f32) -> bool {
        match self.nodes.first() {
            Some(root) if root.enter(ray, t_min, t_max).is_some() => {}
            _ => return false,
        }
        let mut stack = [0u32; STACK];
        let mut depth = 1;
        while depth > 0 {
            depth -= 1;
            let node = &self.nodes[stack[depth] as usize];
            if node.count > 0 {
                let mut leaf = node.first as usize..(node.first + node.count) as usize;
                if leaf.any(|primitive| primitives.intersect(primitive, ray, t_min, t_max).is_some()) {
                    return true;
                }
                continue;
            }
            let (left, right) = (stack[depth] + 1, node.first);
            let hit_left = self.nodes[left as usize].enter(ray, t_min, t_max);
            let hit_right = self.nodes[right as usize].enter(ray, t_min, t_max);
            // Nearer first: an occluder close to the origin is the likeliest early exit.
            match (hit_left, hit_right) {
                (Some(l), Some(r)) => {
                    let (near, far) = if l <= r { (left, right) } else { (right, left) };
                    stack[depth] = far;
                    stack[depth + 1] = near;
                    depth += 2;
                }
                (Some(_), None) => {
                    stack[depth] = left;
                    depth += 1;
                }
                (None, Some(_)) => {
                    stack[depth] = right;
                    depth += 1;
                }
                (None, None) => {}
            }
        }
        false
    }

    /// Depth of the deepest leaf (the root alone has depth 1; an empty tree 0).
    #[cfg(test)]
    fn depth(&self) -> usize {
        fn walk(nodes: &[Node], index: usize) -> usize {
            let node = &nodes[index];
            if node.count > 0 {
                1
            } else {
                1 + walk(nodes, index + 1).max(walk(nodes, node.first as usize))
            }
        }
        if self.nodes.is_empty() {
            0
        } else {
            walk(&self.nodes, 0)
        }
    }
}

#[derive(Clone, Copy)]
struct Item {
    bounds: Aabb,
    centroid: Vec3,
    index: u32,
}

fn bounds_of(items: &[Item]) -> Aabb {
    items.iter().fold(Aabb::empty(), |b, item| b.union(&item.bounds))
}

fn half_area(b: &Aabb) -> f32 {
    if b.is_empty() {
        return 0.0;
    }
    let d = b.max - b.min;
    d.x * d.y + d.y * d.z + d.z * d.x
}

/// Appends the subtree over `items` (which starts at leaf-order position `offset`) in
/// depth-first order, reordering `items` in place so each leaf's primitives are contiguous.
fn build_node(nodes: &mut Vec<Node>, items: &mut [Item], offset: usize, depth: usize) {
    let bounds = bounds_of(items);
    let this = nodes.len();
    nodes.push(Node { min: bounds.min, first: offset as u32, max: bounds.max, count: items.len() as u32 });
    if items.len() <= 2 {
        return;
    }
    let split = if depth < SAH_DEPTH { sah_split(items, &bounds) } else { None };
    let mid = match split {
        Some(mid) => mid,
        None if items.len() <= MAX_LEAF => return,
        // SAH found no useful split of a big node (or we are too deep for it): halve it.
        None => median_split(items),
    };
    if mid == 0 || mid == items.len() {
        return;
    }
    let (left, right) = items.split_at_mut(mid);
    build_node(nodes, left, offset, depth + 1);
    let right_index = nodes.len() as u32;
    build_node(nodes, right, offset + mid, depth + 1);
    nodes[this].first = right_index;
    nodes[this].count = 0;
}

/// Best binned-SAH split over the three axes, partitioning `items` and returning the size of
/// the left part; `None` when a leaf is cheaper (or the centroids cannot be separated).
fn sah_split(items: &mut [Item], bounds: &Aabb) -> Option<usize> {
    let centroids = items.iter().fold(Aabb::empty(), |mut b, item| {
        b.extend(item.centroid);
        b
    });
    let extent = centroids.max - centroids.min;
    let mut best: Option<(f32, usize, usize)> = None; // (cost, axis, bins on the left)
    for axis in 0..3 {
        if extent[axis] <= 0.0 {
            continue;
        }
        let scale = BINS as f32 / extent[axis];
        let bin_of = |c: Vec3| (((c[axis] - centroids.min[axis]) * scale) as usize).min(BINS - 1);
        let mut bin_bounds = [Aabb::empty(); BINS];
        let mut bin_counts = [0usize; BINS];
        for item in items.iter() {
            let bin = bin_of(item.centroid);
            bin_bounds[bin] = bin_bounds[bin].union(&item.bounds);
            bin_counts[bin] += 1;
        }
        // Sweep from the right to get the cost of every right part, then from the left.
        let mut right_area = [0.0f32; BINS];
        let mut right_count = [0usize; BINS];
        let (mut acc, mut count) = (Aabb::empty(), 0);
        for bin in (1..BINS).rev() {
            acc = acc.union(&bin_bounds[bin]);
            count += bin_counts[bin];
            right_area[bin] = half_area(&acc);
            right_count[bin] = count;
        }
        let (mut acc, mut count) = (Aabb::empty(), 0);
        for split in 1..BINS {
            acc = acc.union(&bin_bounds[split - 1]);
            count += bin_counts[split - 1];
            if count == 0 || right_count[split] == 0 {
                continue;
            }
            let cost = half_area(&acc) * count as f32 + right_area[split] * right_count[split] as f32;
            if best.map_or(true, |(c, _, _)| cost < c) {
                best = Some((cost, axis, split));
            }
        }
    }
    let (cost, axis, split) = best?;
    let parent_area = half_area(bounds).max(f32::MIN_POSITIVE);
    let split_cost = TRAVERSAL_COST + INTERSECT_COST * cost / parent_area;
    let leaf_cost = INTERSECT_COST * items.len() as f32;
    if items.len() <= MAX_LEAF && split_cost >= leaf_cost {
        return None;
    }
    let scale = BINS as f32 / extent[axis];
    let min = centroids.min[axis];
    let goes_left = |item: &Item| ((((item.centroid[axis] - min) * scale) as usize).min(BINS - 1)) < split;
    Some(partition(items, goes_left))
}

/// Splits at the median centroid along the widest centroid axis: always halves the count.
fn median_split(items: &mut [Item]) -> usize {
    let centroids = items.iter().fold(Aabb::empty(), |mut b, item| {
        b.extend(item.centroid);
        b
    });
    let extent = centroids.max - centroids.min;
    let axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    let mid = items.len() / 2;
    items.select_nth_unstable_by(mid, |a, b| a.centroid[axis].total_cmp(&b.centroid[axis]));
    mid
}

/// In-place partition; returns how many items satisfy `left` (they come first).
fn partition(items: &mut [Item], left: impl Fn(&Item) -> bool) -> usize {
    let mut boundary = 0;
    for i in 0..items.len() {
        if left(&items[i]) {
            items.swap(i, boundary);
            boundary += 1;
        }
    }
    boundary
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Points on a line as tiny boxes; "intersect" is a hit when the ray passes within the box.
    struct Boxes(Vec<Aabb>);

    impl Primitives for Boxes {
        fn intersect(&self, index: usize, ray: &Ray, t_min: f32, t_max: f32) -> Option<f32> {
            let b = self.0[index];
            let node = Node { min: b.min, first: 0, max: b.max, count: 1 };
            node.enter(ray, t_min, t_max).filter(|&t| t > t_min)
        }
    }

    fn grid_boxes(n: usize) -> Vec<Aabb> {
        let mut boxes = Vec::new();
        for i in 0..n {
            for j in 0..n {
                let c = Vec3::new(i as f32, j as f32, ((i * 7 + j * 3) % 5) as f32);
                boxes.push(Aabb { min: c - 0.25, max: c + 0.25 });
            }
        }
        boxes
    }

    #[test]
    fn closest_and_any_hit_match_brute_force() {
        let boxes = grid_boxes(12);
        let (bvh, order) = Bvh::build(&boxes);
        let mut sorted = order.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..boxes.len() as u32).collect::<Vec<_>>());
        let leaf_order = Boxes(order.iter().map(|&i| boxes[i as usize]).collect());
        for k in 0..200 {
            let a = k as f32 * 0.37;
            let origin = Vec3::new(5.5 + 8.0 * a.cos(), 5.5 + 8.0 * a.sin(), 2.0 + (a * 3.1).sin());
            let target = Vec3::new((k % 12) as f32, ((k / 12) % 12) as f32, (k % 5) as f32);
            let ray = Ray::new(origin, (target - origin).normalize());
            let brute = (0..leaf_order.0.len())
                .filter_map(|i| leaf_order.intersect(i, &ray, 0.0, f32::INFINITY).map(|t| (i, t)))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            let found = bvh.closest_hit(&leaf_order, &ray, 0.0, f32::INFINITY);
            assert_eq!(found.map(|h| h.1), brute.map(|h| h.1), "ray {k}");
            let t_cap = brute.map_or(1.0, |h| h.1 * 0.999);
            assert!(!bvh.any_hit(&leaf_order, &ray, 0.0, t_cap), "ray {k}: hit before the nearest");
            assert_eq!(bvh.any_hit(&leaf_order, &ray, 0.0, f32::INFINITY), brute.is_some());
        }
    }

    #[test]
    fn degenerate_input_keeps_the_tree_shallow() {
        // Thousands of identical boxes: no split separates them, so the median fallback must.
        let boxes = vec![Aabb { min: Vec3::ZERO, max: Vec3::ONE }; 5000];
        let (bvh, order) = Bvh::build(&boxes);
        assert_eq!(order.len(), 5000);
        assert!(bvh.depth() < STACK, "depth {}", bvh.depth());
        let ray = Ray::new(Vec3::new(0.5, 0.5, -1.0), Vec3::Z);
        assert!(bvh.any_hit(&Boxes(boxes.clone()), &ray, 0.0, f32::INFINITY));

        let (empty, order) = Bvh::build(&[]);
        assert!(order.is_empty());
        assert!(!empty.any_hit(&Boxes(Vec::new()), &ray, 0.0, f32::INFINITY));
        assert!(empty.closest_hit(&Boxes(Vec::new()), &ray, 0.0, f32::INFINITY).is_none());
    }

    #[test]
    fn axis_parallel_rays_on_slab_planes_do_not_produce_nan_misses() {
        let boxes = vec![Aabb { min: Vec3::ZERO, max: Vec3::ONE }];
        let (bvh, _) = Bvh::build(&boxes);
        // The origin lies exactly on the box's x = 0 plane and the ray has no x component.
        let ray = Ray::new(Vec3::new(0.0, 0.5, -1.0), Vec3::Z);
        assert!(bvh.any_hit(&Boxes(boxes), &ray, 0.0, f32::INFINITY));
    }
}
