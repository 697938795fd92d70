//! Scene data for the renderer: meshes and their invariants, OBJ loading, built-in
//! procedural scenes and the camera.
//!
//! Whatever the source, a [`Scene`] handed to the renderer has passed
//! [`Scene::validate`], so later stages may index and normalise without re-checking.

pub mod animation;
pub mod binding;
pub mod camera;
pub mod lloyd;
pub mod mesh;
pub mod motion;
pub mod obj;
pub mod occluders;
pub mod pdb;
pub mod primitives;
pub mod procedural;
pub mod sphere;
pub mod sphere_file;
pub mod sphere_set;
pub mod suite;
pub mod surfels;
mod text_file;
pub mod voxel;

pub use crate::error::SceneError;
pub use animation::{deform_mesh, Deformation};
pub use binding::{reposition_spheres, BoundSphere, SphereBinding};
pub use mesh::{Aabb, Mesh, Scene};
pub use motion::SphereMotion;
pub use obj::load_obj;
pub use occluders::{
    add_ground, is_molecule, load_scene, load_scene_with_occluders, OccluderArgs, OccluderObject, Occluders,
    SurfelObjects, ATOMS_OBJECT, BUILTIN_MOLECULE, MAX_SPHERES_PER_OBJECT,
};
pub use pdb::{load_pdb, parse_pdb, Atom, Molecule};
pub use primitives::{ground_plane, uv_sphere, uv_sphere_max_deviation};
pub use procedural::{builtin_scene, builtin_scene_names, default_scene};
pub use sphere::Sphere;
pub use sphere_file::{
    load_spheres_file, parse_spheres, spheres_mesh, write_spheres_obj, ATOM_SUBDIVISIONS,
    MAX_ATOM_SUBDIVISIONS,
};
pub use sphere_set::{build_sphere_set, default_sphere_count, SphereSet, SphereSetOptions, SphereSetQuality};
pub use surfels::{surface_surfels, Surfel};
