//! Procedural deformations for animated, non-rigidly deforming meshes (paper Fig. 1b and
//! Fig. 5), so the distant-occluder pass can be shown and timed with spheres that move
//! every frame.
//!
//! Every deformation is a smooth function of position and time, periodic in time, exactly
//! the identity at `time = 0` (and whenever its amplitude is 0), and scaled to the rest
//! mesh's bounds so that the same settings work for a bunny in metres and a molecule in
//! ångström. All of them act about the vertical (y) axis through the bounds' centre,
//! the world's up direction (DESIGN.md §2).
//!
//! Per frame: [`deform_mesh`] writes deformed positions and recomputed normals into
//! reused buffers, then [`reposition_spheres`](super::binding::reposition_spheres) moves
//! the sphere set with its rest-pose binding.

use std::f32::consts::{FRAC_PI_3, FRAC_PI_4, TAU};
use std::str::FromStr;

use glam::{Vec2, Vec3};

use super::{Aabb, Mesh, SceneError};

/// A time-varying deformation of a rest pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Deformation {
    /// Rotation about the vertical axis growing linearly with height: `max_angle` radians
    /// at the top and minus that at the bottom at the peak of the cycle.
    Twist { max_angle: f32, period: f32 },
    /// Bends the vertical axis into a circular arc in the x-y plane, tilting the top by
    /// `max_angle` radians at the peak (Barr 1984's bend, lengths along the axis kept).
    Bend { max_angle: f32, period: f32 },
    /// A sideways (x) ripple travelling up the mesh: `wavelengths` waves over the height,
    /// `amplitude` a fraction of the bounds' diagonal.
    Wave { amplitude: f32, wavelengths: f32, period: f32 },
}

impl Deformation {
    /// Names accepted by [`Deformation::from_name`] (and `str::parse`).
    pub const NAMES: &'static [&'static str] = &["twist", "bend", "wave"];

    /// The named deformation with its default settings (periods of 2–4 s).
    pub fn from_name(name: &str) -> Result<Self, SceneError> {
        match name {
            "twist" => Ok(Self::Twist { max_angle: FRAC_PI_4, period: 4.0 }),
            "bend" => Ok(Self::Bend { max_angle: FRAC_PI_3, period: 4.0 }),
            "wave" => Ok(Self::Wave { amplitude: 0.04, wavelengths: 1.5, period: 2.0 }),
            _ => Err(SceneError::UnknownDeformation { name: name.to_string() }),
        }
    }

    pub fn name(&self) -> &'static str {
        match self {
            Self::Twist { .. } => "twist",
            Self::Bend { .. } => "bend",
            Self::Wave { .. } => "wave",
        }
    }

    /// Where the rest-pose point `p` of a mesh with rest `bounds` is at `time` seconds.
    pub fn at(&self, bounds: &Aabb, time: f32, p: Vec3) -> Vec3 {
        if bounds.is_empty() {
            return p;
        }
        let centre = bounds.center();
        let height = bounds.max.y - bounds.min.y;
        match *self {
            Self::Twist { max_angle, period } => {
                if height <= 0.0 {
                    return p;
                }
                let angle = max_angle * cycle(time, period) * (p.y - centre.y) / (0.5 * height);
                if angle == 0.0 || !angle.is_finite() {
                    return p;
                }
                let rotated = Vec2::from_angle(angle).rotate(Vec2::new(p.x - centre.x, p.z - centre.z));
                Vec3::new(centre.x + rotated.x, p.y, centre.z + rotated.y)
            }
            Self::Bend { max_angle, period } => {
                let curvature = max_angle * cycle(time, period) / height;
                if curvature == 0.0 || !curvature.is_finite() {
                    return p;
                }
                bend(curvature, centre.x, bounds.min.y, p)
            }
            Self::Wave { amplitude, wavelengths, period } => {
                let envelope = amplitude * bounds.diagonal() * cycle(time, period);
                if envelope == 0.0 || !envelope.is_finite() {
                    return p;
                }
                let along = if height > 0.0 { (p.y - bounds.min.y) / height } else { 0.0 };
                let travel = if period > 0.0 { TAU * time / period } else { 0.0 };
                p + Vec3::X * envelope * (TAU * wavelengths * along - travel).sin()
            }
        }
    }
}

impl FromStr for Deformation {
    type Err = SceneError;

    fn from_str(name: &str) -> Result<Self, SceneError> {
        Self::from_name(name)
    }
}

/// `sin(2π·t/period)`: smooth, periodic, 0 at `t = 0`; 0 for a non-positive period.
fn cycle(time: f32, period: f32) -> f32 {
    if period > 0.0 && period.is_finite() {
        (TAU * time / period).sin()
    } else {
        0.0
    }
}

/// Bends the line `x = axis_x` (from `base_y` up) into an arc of the given curvature
/// towards +x, keeping arc length along the axis. Written with `sinc` so that it stays
/// accurate as the curvature goes to 0 (the textbook form divides by it).
fn bend(curvature: f32, axis_x: f32, base_y: f32, p: Vec3) -> Vec3 {
    let (x, y) = (p.x - axis_x, p.y - base_y);
    let phi = curvature * y;
    let half = 0.5 * phi;
    Vec3::new(
        axis_x + x * phi.cos() + y * half.sin() * sinc(half),
        base_y - x * phi.sin() + y * sinc(phi),
        p.z,
    )
}

fn sinc(x: f32) -> f32 {
    if x.abs() < 1e-4 {
        1.0 - x * x / 6.0
    } else {
        x.sin() / x
    }
}

/// Deforms `rest` to `time`, writing positions and area-weighted smooth normals into the
/// output buffers. The buffers are cleared and refilled, so after the first frame no
/// memory is allocated. Triangles with out-of-range indices are skipped, and vertices
/// without a usable face get +y, as in [`Mesh::compute_smooth_normals`].
pub fn deform_mesh(
    rest: &Mesh,
    deformation: &Deformation,
    bounds: &Aabb,
    time: f32,
    out_positions: &mut Vec<Vec3>,
    out_normals: &mut Vec<Vec3>,
) {
    out_positions.clear();
    out_positions.extend(rest.positions.iter().map(|&p| deformation.at(bounds, time, p)));
    out_normals.clear();
    out_normals.resize(out_positions.len(), Vec3::ZERO);
    for triangle in rest.indices.chunks_exact(3) {
        let corners = [triangle[0] as usize, triangle[1] as usize, triangle[2] as usize];
        let (Some(&a), Some(&b), Some(&c)) =
            (out_positions.get(corners[0]), out_positions.get(corners[1]), out_positions.get(corners[2]))
        else {
            continue;
        };
        let weighted_normal = (b - a).cross(c - a); // Length = twice the area: the weight.
        if !weighted_normal.is_finite() {
            continue;
        }
        for corner in corners {
            out_normals[corner] += weighted_normal;
        }
    }
    for normal in out_normals.iter_mut() {
        *normal = normal.try_normalize().unwrap_or(Vec3::Y);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_bounds() -> Aabb {
        Aabb { min: Vec3::new(-1.0, 0.0, -1.0), max: Vec3::new(1.0, 2.0, 1.0) }
    }

    #[test]
    fn every_deformation_is_identity_at_time_zero_and_continuous() {
        let bounds = unit_bounds();
        let p = Vec3::new(0.3, 1.7, -0.4);
        for name in Deformation::NAMES {
            let d: Deformation = name.parse().expect("known name");
            assert_eq!(d.name(), *name);
            assert_eq!(d.at(&bounds, 0.0, p), p, "{name}");
            let a = d.at(&bounds, 0.7, p);
            let b = d.at(&bounds, 0.7 + 1e-3, p);
            assert!((a - b).length() < 1e-2, "{name}: {a} vs {b}");
            assert!((a - p).length() > 1e-3, "{name} does not move");
        }
        assert!(matches!("spin".parse::<Deformation>(), Err(SceneError::UnknownDeformation { .. })));
    }

    #[test]
    fn bend_keeps_axis_length_and_tilts_the_top() {
        let bounds = unit_bounds();
        let d = Deformation::Bend { max_angle: FRAC_PI_3, period: 4.0 };
        // At t = 1 s the cycle peaks: the top of the axis turns by π/3.
        let top = d.at(&bounds, 1.0, Vec3::new(0.0, 2.0, 0.0));
        let near_top = d.at(&bounds, 1.0, Vec3::new(0.0, 1.999, 0.0));
        let tangent = (top - near_top).normalize();
        assert!((tangent.angle_between(Vec3::Y) - FRAC_PI_3).abs() < 1e-2, "{tangent}");
        // Arc of length 2 and angle π/3: chord 2·R·sin(π/6) with R = 2/(π/3).
        let chord = 2.0 * (2.0 / FRAC_PI_3) * (FRAC_PI_3 / 2.0).sin();
        assert!((top.length() - chord).abs() < 1e-4, "{top}");
        assert!((sinc(1e-5) - 1.0).abs() < 1e-6 && (sinc(1.0) - 1f32.sin()).abs() < 1e-7);
    }

    #[test]
    fn twist_preserves_distance_to_axis() {
        let bounds = unit_bounds();
        let d = Deformation::Twist { max_angle: 1.0, period: 4.0 };
        let p = Vec3::new(0.8, 2.0, 0.0);
        let q = d.at(&bounds, 1.0, p);
        assert!((Vec2::new(q.x, q.z).length() - 0.8).abs() < 1e-6);
        assert!((Vec2::new(q.x, q.z).to_angle().abs() - 1.0).abs() < 1e-5);
        assert_eq!(q.y, p.y);
    }
}
