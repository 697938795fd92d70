//! Scene data for the renderer: meshes and their invariants, OBJ loading, built-in
//! procedural scenes and the camera.
//!
//! Whatever the source, a [`Scene`] handed to the renderer has passed
//! [`Scene::validate`], so later stages may index and normalise without re-checking.

pub mod camera;
pub mod error;
pub mod mesh;
pub mod obj;
pub mod procedural;
pub mod sphere;

pub use error::SceneError;
pub use mesh::{Aabb, Mesh, Scene};
pub use obj::load_obj;
pub use procedural::{
    builtin_scene, builtin_scene_names, default_scene, ground_plane, uv_sphere, uv_sphere_max_deviation,
};
pub use sphere::Sphere;
