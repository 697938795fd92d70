//! Binding spheres to mesh vertices so that they follow a deforming mesh (paper §5, Fig. 5:
//! "the rest pose provides us the initial position of these spheres due to Lloyd
//! clustering, and we use this to reposition the spheres based on the new vertex
//! positions").
//!
//! Each sphere is tied to a few rest-pose vertices near its centre. Its centre is stored
//! as their weighted centroid plus a fixed offset, and every frame the same weighted
//! centroid of the deformed vertices plus that offset gives the new centre:
//! `c' = Σ wᵢ·pᵢ' + (c − Σ wᵢ·pᵢ)`, exact for translations and O(K × bound vertices).
//!
//! The vertices are picked so that they surround the centre: first the nearest vertex in
//! each of the eight octants around it (within a few radii), then the nearest remaining
//! ones. Surrounding vertices put the centroid close to the centre, which keeps the
//! offset (the part that does not rotate or stretch with the mesh) small. Weights are
//! inverse distances, normalised. Radii stay those of the rest pose.

use glam::Vec3;
use rayon::prelude::*;

use super::{SceneError, Sphere};

/// The vertices one sphere follows.
#[derive(Clone, Debug, PartialEq)]
pub struct BoundSphere {
    /// Indices into the mesh's positions.
    pub vertices: Vec<u32>,
    /// One per vertex, summing to 1.
    pub weights: Vec<f32>,
    /// Rest centre minus the weighted centroid of the rest vertices.
    pub offset: Vec3,
}

/// The binding of a whole sphere set to the mesh it was fitted to.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SphereBinding {
    /// One per sphere, in the sphere set's order.
    pub spheres: Vec<BoundSphere>,
    /// Vertex count of the mesh bound to; deformed positions must have as many.
    pub vertex_count: usize,
}

/// Binds each sphere to up to `max_vertices` (at least 1) of `rest_positions`.
pub fn bind_spheres(rest_positions: &[Vec3], spheres: &[Sphere], max_vertices: usize) -> SphereBinding {
    let max_vertices = max_vertices.max(1);
    let bound = spheres
        .par_iter()
        .map_init(Vec::new, |scratch, sphere| bind_one(rest_positions, sphere, max_vertices, scratch))
        .collect();
    SphereBinding { spheres: bound, vertex_count: rest_positions.len() }
}

fn bind_one(
    positions: &[Vec3],
    sphere: &Sphere,
    max_vertices: usize,
    by_distance: &mut Vec<(f32, u32)>,
) -> BoundSphere {
    let centre = sphere.center();
    by_distance.clear();
    by_distance.extend(positions.iter().enumerate().map(|(i, p)| (p.distance_squared(centre), i as u32)));
    let order = |a: &(f32, u32), b: &(f32, u32)| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1));
    let Some(&(nearest, _)) = by_distance.iter().min_by(|a, b| order(a, b)) else {
        return BoundSphere { vertices: Vec::new(), weights: Vec::new(), offset: centre };
    };
    // Octant representatives only from nearby: a vertex across the model would tie the
    // sphere to unrelated motion.
    let reach = 3.0 * nearest.sqrt().max(sphere.radius);
    let mut octant_best: [Option<(f32, u32)>; 8] = [None; 8];
    for &(d, i) in by_distance.iter() {
        if d > reach * reach {
            continue;
        }
        let delta = positions[i as usize] - centre;
        let octant =
            usize::from(delta.x >= 0.0) | usize::from(delta.y >= 0.0) << 1 | usize::from(delta.z >= 0.0) << 2;
        let slot = &mut octant_best[octant];
        if slot.map_or(true, |best| order(&(d, i), &best).is_lt()) {
            *slot = Some((d, i));
        }
    }
    let mut chosen: Vec<(f32, u32)> = octant_best.iter().flatten().copied().collect();
    chosen.sort_unstable_by(order);
    chosen.truncate(max_vertices);
    if chosen.len() < max_vertices {
        // Fill up with the nearest vertices not yet chosen.
        let wanted = (max_vertices + chosen.len()).min(by_distance.len());
        if wanted < by_distance.len() {
            by_distance.select_nth_unstable_by(wanted, order);
            by_distance.truncate(wanted);
        }
        by_distance.sort_unstable_by(order);
        for &candidate in by_distance.iter() {
            if chosen.len() == max_vertices {
                break;
            }
            if !chosen.iter().any(|c| c.1 == candidate.1) {
                chosen.push(candidate);
            }
        }
    }

    // Inverse-distance weights; the floor keeps a vertex at the centre from dividing by 0.
    let floor = 1e-6 * (nearest.sqrt() + sphere.radius).max(f32::MIN_POSITIVE);
    let raw: Vec<f32> = chosen.iter().map(|&(d, _)| 1.0 / d.sqrt().max(floor)).collect();
    let total: f32 = raw.iter().sum();
    let weights: Vec<f32> = raw.iter().map(|w| w / total).collect();
    let vertices: Vec<u32> = chosen.iter().map(|&(_, i)| i).collect();
    let centroid = weighted_centroid(&vertices, &weights, positions);
    BoundSphere { vertices, weights, offset: centre - centroid }
}

fn weighted_centroid(vertices: &[u32], weights: &[f32], positions: &[Vec3]) -> Vec3 {
    vertices.iter().zip(weights).map(|(&v, &w)| w * positions[v as usize]).sum()
}

/// Moves `rest_spheres` with their bound vertices to `deformed_positions` (same vertex
/// order as the rest mesh), writing into `out`, which keeps its allocation across frames.
pub fn reposition_spheres(
    binding: &SphereBinding,
    deformed_positions: &[Vec3],
    rest_spheres: &[Sphere],
    out: &mut Vec<Sphere>,
) -> Result<(), SceneError> {
    if deformed_positions.len() != binding.vertex_count {
        return Err(SceneError::BindingMismatch {
            what: "vertices",
            expected: binding.vertex_count,
            actual: deformed_positions.len(),
        });
    }
    if rest_spheres.len() != binding.spheres.len() {
        return Err(SceneError::BindingMismatch {
            what: "spheres",
            expected: binding.spheres.len(),
            actual: rest_spheres.len(),
        });
    }
    // Indices were taken from a mesh with `vertex_count` vertices, so they are in range.
    out.clear();
    out.extend(binding.spheres.iter().zip(rest_spheres).map(|(bound, rest)| {
        let centre = weighted_centroid(&bound.vertices, &bound.weights, deformed_positions) + bound.offset;
        Sphere::new(centre, rest.radius)
    }));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn surrounded_centre_has_small_offset_and_follows_translation() {
        let mut positions = Vec::new();
        for &x in &[-1.0, 1.0] {
            for &y in &[-1.0, 1.0] {
                for &z in &[-1.0, 1.0] {
                    positions.push(Vec3::new(x, y, z));
                }
            }
        }
        positions.push(Vec3::splat(30.0)); // Far away: must not be bound.
        let spheres = [Sphere::new(Vec3::new(0.1, 0.0, 0.0), 0.5)];
        let binding = bind_spheres(&positions, &spheres, 8);
        let bound = &binding.spheres[0];
        assert_eq!(bound.vertices.len(), 8);
        assert!(!bound.vertices.contains(&8));
        assert!((bound.weights.iter().sum::<f32>() - 1.0).abs() < 1e-6);
        assert!(bound.offset.length() < 0.1, "{}", bound.offset);

        let moved: Vec<Vec3> = positions.iter().map(|&p| p + Vec3::new(2.0, -1.0, 0.5)).collect();
        let mut out = Vec::new();
        reposition_spheres(&binding, &moved, &spheres, &mut out).expect("matching sizes");
        assert!((out[0].center() - Vec3::new(2.1, -1.0, 0.5)).length() < 1e-5);
        assert_eq!(out[0].radius, 0.5);

        assert!(matches!(
            reposition_spheres(&binding, &moved[..3], &spheres, &mut out),
            Err(SceneError::BindingMismatch { what: "vertices", expected: 9, actual: 3 })
        ));
        assert!(reposition_spheres(&binding, &moved, &[], &mut out).is_err());
    }

    #[test]
    fn few_vertices_and_no_vertices_are_handled() {
        let spheres = [Sphere::new(Vec3::ZERO, 1.0)];
        let binding = bind_spheres(&[Vec3::X], &spheres, 8);
        assert_eq!(binding.spheres[0].vertices, vec![0]);
        assert_eq!(binding.spheres[0].offset, -Vec3::X);

        let binding = bind_spheres(&[], &spheres, 8);
        let mut out = Vec::new();
        reposition_spheres(&binding, &[], &spheres, &mut out).expect("empty mesh");
        assert_eq!(out, spheres);
    }
}
