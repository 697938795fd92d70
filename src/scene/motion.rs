//! How distant spheres follow a deforming model (`--animate`), recorded when the sphere set is
//! built and replayed every frame by the animator.

use super::{Sphere, SphereBinding};

/// The spheres of one object and what moves them.
#[derive(Debug, Clone, PartialEq)]
pub enum SphereMotion {
    /// Lloyd sphere set of object `object`, bound to its rest-pose vertices.
    Bound { object: usize, rest: Vec<Sphere>, binding: SphereBinding },
    /// Spheres that move with the deformation field itself (atoms, surfels: their centres are
    /// deformed like any point of the object).
    Field { object: usize, rest: Vec<Sphere> },
    /// Spheres bound to no vertex (read from a file): they stay where the file puts them.
    Static { rest: Vec<Sphere> },
}
