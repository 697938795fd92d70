//! A scene as the CLI names it (`--scene`, `--ground`) loaded together with its distant
//! occluders: a molecule's atoms, a sphere set per mesh object, or the spheres of a file.

use rayon::prelude::*;
use std::path::{Path, PathBuf};

use super::{builtin_scene, builtin_scene_names, load_obj, Scene, Sphere, SphereMotion};
use crate::error::{Error, Result};

/// Loads `--scene`: a built-in name (`default`, ...) or a path to an `.obj` file.
pub fn load_scene(spec: &str) -> Result<Scene> {
    if let Some(scene) = builtin_scene(spec) {
        return Ok(scene);
    }
    let path = Path::new(spec);
    let extension = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    match extension.as_deref() {
        Some("obj") => Ok(load_obj(path)?),
        _ => Err(Error::invalid(
            "--scene",
            format!(
                "{spec:?} is neither a built-in scene ({}, {BUILTIN_MOLECULE}) nor an .obj or .pdb file",
                builtin_scene_names().join(", ")
            ),
        )),
    }
}

/// Where the distant pass's spheres come from.
#[derive(Debug, Clone, Default)]
pub struct OccluderArgs {
    /// Put the scene on a ground plane facing this up direction (`--ground`, `--up`).
    pub ground: Option<glam::Vec3>,
    /// Spheres per mesh object (Lloyd clustering); default: derived from each object.
    pub spheres_per_object: Option<usize>,
    /// A file of `x y z r` lines instead.
    pub spheres_file: Option<PathBuf>,
    /// Grid side of the surfels; default [`SURFEL_SPACING_OF_DIAGONAL`] of the scene's
    /// bounding-box diagonal (the default r_far).
    pub surfel_spacing: Option<f32>,
    /// Which mesh objects get surfels (`--surfels`).
    pub surfels: SurfelObjects,
    /// Subdivisions of each atom's icosphere (`--atom-subdivisions`); default
    /// [`super::ATOM_SUBDIVISIONS`].
    pub atom_subdivisions: Option<u32>,
}

/// Which mesh objects get surfels of their surface (`--surfels`).
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize, clap::ValueEnum,
)]
#[serde(rename_all = "lowercase")]
pub enum SurfelObjects {
    /// Every object (beside the spheres fitted inside its solid).
    #[default]
    All,
    /// Only objects without a volume (ground planes, single walls, sheets): cheaper.
    Flat,
    /// None: fitted spheres only, as in the paper.
    Off,
}

/// Default surfel spacing as a fraction of the scene's diagonal: the default r_far, the scale
/// below which the local term covers occluders.
pub const SURFEL_SPACING_OF_DIAGONAL: f32 = 0.04;

/// Scene-wide cap on surfels: a large scene with a small r_far gets a coarser grid (about one
/// surfel per cell of surface), so the distant pass's cost stays bounded.
pub const MAX_SURFELS: usize = 65_536;

/// Surfel levels per object: level L has cells of 2^L × the spacing and reaches from where
/// the full cells of level L − 1 stop out to its own reach, with a hand-over
/// (`glsl/include/distant_occlusion.glsl`). The reach is d_far for the summed accumulations
/// and [`SURFEL_MASK_REACH`] of it under the union of occluders (about 3.4 cells), where five
/// levels carry a wall's occlusion 55 r_far across a room or a courtyard (three levels at the
/// whole d_far reached 36).
/// Chosen on the suite (README, "Surfel reach"; then four levels at half the d_far): combined
/// MAE 0.0301 → 0.0303 on the tuning cases and 0.0284 → 0.0288 held out, for 2.3× fewer
/// distant fragments; a quarter reach with five levels measured 0.0359 / 0.0389. Five since
/// the reach is 0.38 (README, "Fitted spheres stay in the solid"): four levels there reach
/// only 27 r_far (a wall at 25 r_far: 0.014 against 0.110 uncapped), five for 6% more
/// fragments change the suite by at most 0.0002.
pub const SURFEL_LEVELS: u32 = 5;

/// A surfel's reach under the union of occluders, as a fraction of its d_far (the distant
/// pass's push constant `surfel_mask_reach`). There a surfel is a planar patch whose blocked
/// directions are exact at any distance, so the reach is a level of detail, chosen with
/// [`SURFEL_LEVELS`]: a shorter reach with one more level keeps the whole reach and cuts each
/// level's billboard area by the square of the fraction. 0.38 since flat partial patches reach
/// to the hand-over ([`SURFEL_HANDOVER_FLOOR`]): with them and four levels, 0.5 / 0.42 / 0.38
/// measured combined MAE 0.0246 / 0.0247 / 0.0247 on the tuning cases (0.0237 / 0.0235 /
/// 0.0239 held out) for 19.0 / 14.9 / 13.0 M billboard fragments on the default scene (13.4 M
/// before, at 0.5 without them).
pub const SURFEL_MASK_REACH: f32 = 0.38;

/// How much nearer than a full finer cell's reach a coarser surfel level may take over, where
/// the finer level's surfels in its cell are partly covered cells that reach less (a fraction
/// of the full cell's reach). Nearer, a coarse patch (one plane for a curved or stepped
/// surface) stands in front of receivers that the finer level gets right. A flat patch of a
/// partly covered cell, under the union, reaches at least as far as a patch of this fraction
/// of a full cell's radius (`surfel_reach_radius` in glsl/include/distant_occlusion.glsl): it
/// reached less, so the directions toward it were blocked by neither level in between (thin
/// poles, a table's legs, the edges of walls came out too open). Shared with the shaders
/// (`shader_interface::SURFEL_HANDOVER_FLOOR_BITS`). Chosen on the
/// suite's tuning cases, combined MAE: 1 (the full cell's reach, before) 0.0262, 0.75
/// 0.0247, 0.5 0.0245, 0 (the smallest finer surfel's reach wherever it is) 0.0325; 0.5 and
/// 0.75 tie there, and the more conservative 0.75 is kept (held out: 0.0242, 0.0238, 0.0263,
/// 0.0315).
pub const SURFEL_HANDOVER_FLOOR: f32 = 0.75;

/// The distant occluders of a scene and how they were obtained (recorded in frame.json).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Occluders {
    #[serde(skip)]
    pub spheres: Vec<Sphere>,
    pub count: usize,
    /// "atoms", "lloyd" or "file".
    pub source: String,
    pub build_seconds: f64,
    /// Per mesh object: name, spheres, volume coverage of the sphere set (lloyd only).
    pub objects: Vec<OccluderObject>,
    pub radius_min: f32,
    pub radius_max: f32,
    /// Surfels among the spheres (see [`super::surfels`]).
    #[serde(default)]
    pub surfels: usize,
    /// Their grid's side (world units; raised from r_far where [`MAX_SURFELS`] required it).
    #[serde(default)]
    pub surfel_spacing: f32,
    /// Per sphere: the unit normal of a surfel, zero for a sphere (empty: all spheres).
    #[serde(skip)]
    /// (w: for a coarser surfel level, where its reach starts, as a fraction of its d_far;
    /// see [`SURFEL_LEVELS`]).
    pub facing: Vec<glam::Vec4>,
    /// Per sphere: a surfel's patch rectangle ([`super::surfels::Surfel::patch`]), zero for
    /// a sphere (empty with `facing`).
    #[serde(skip)]
    pub patches: Vec<super::surfels::SurfelPatch>,
    /// How the spheres follow a deforming model (`--animate`).
    #[serde(skip)]
    pub motions: Vec<SphereMotion>,
}

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OccluderObject {
    pub name: String,
    pub spheres: usize,
    /// Surfels of its surface (in `spheres` too).
    #[serde(default)]
    pub surfels: usize,
    pub volume_coverage: f32,
    /// Why the object has no fitted spheres (e.g. a flat ground plane has no volume).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub skipped: Option<String>,
}

impl Occluders {
    /// Whether the spheres *are* the scene's surface (a molecule's atoms) rather than stand-ins
    /// fitted inside meshes: then nothing near a receiver is missing from them.
    pub fn are_the_geometry(&self) -> bool {
        self.source == "atoms"
    }

    /// Spheres from a file of `x y z r` lines. They are bound to no vertex, so a deforming
    /// model leaves them where the file puts them.
    pub fn from_file(path: &Path) -> Result<Self> {
        let spheres = super::load_spheres_file(path)?;
        let mut occluders = Occluders::from_spheres(spheres.clone(), "file", 0.0, Vec::new());
        occluders.motions = vec![SphereMotion::Static { rest: spheres }];
        Ok(occluders)
    }

    fn from_spheres(
        spheres: Vec<Sphere>,
        source: &str,
        build_seconds: f64,
        objects: Vec<OccluderObject>,
    ) -> Self {
        let radius_min = spheres.iter().map(|s| s.radius).fold(f32::INFINITY, f32::min);
        let radius_max = spheres.iter().map(|s| s.radius).fold(0.0, f32::max);
        Occluders {
            count: spheres.len(),
            spheres,
            source: source.into(),
            build_seconds,
            objects,
            radius_min: if radius_min.is_finite() { radius_min } else { 0.0 },
            radius_max,
            surfels: 0,
            surfel_spacing: 0.0,
            facing: Vec::new(),
            patches: Vec::new(),
            motions: Vec::new(),
        }
    }
}

/// The grid cell of side `spacing` (corner at `origin`) a surfel's centre lies in, and which of the six axis
/// directions it faces most.
fn cell_and_facing(surfel: &super::Surfel, spacing: f32, origin: glam::Vec3) -> ([i32; 3], u8) {
    let cell = ((surfel.sphere.center() - origin) / spacing).floor().as_ivec3().to_array();
    (cell, super::surfels::normal_bucket(surfel.facing))
}

/// Per cell of side `spacing` (a coarser level's) and facing: the smallest radius among the
/// finer level's surfels there.
fn smallest_radius_per_cell(
    finer: &[super::Surfel],
    spacing: f32,
    origin: glam::Vec3,
) -> std::collections::HashMap<([i32; 3], u8), f32> {
    let mut smallest = std::collections::HashMap::new();
    for surfel in finer {
        let radius = smallest.entry(cell_and_facing(surfel, spacing, origin)).or_insert(f32::INFINITY);
        *radius = radius.min(surfel.sphere.radius);
    }
    smallest
}

/// Whether any part of the scene's bounding box lies behind the plane of `surfel` (by more
/// than a ten-thousandth of the box's diagonal): where none does, no receiver can be behind it.
fn scene_reaches_behind(bounds: &super::Aabb, surfel: &super::Surfel) -> bool {
    let tolerance = 1e-4 * bounds.diagonal();
    bounds.corners().iter().any(|corner| surfel.facing.dot(*corner - surfel.sphere.center()) < -tolerance)
}

/// Adds a ground plane under `scene` facing `up` (touching its lowest point along `up`),
/// three times as wide as the scene, so that any model can be shown standing on the ground
/// (contact occlusion): +y for most meshes, +z for CAD parts.
pub fn add_ground(scene: &mut Scene, up: glam::Vec3) -> Result<()> {
    let (_, up, _) = super::camera::up_frame(up)?;
    let bounds = scene.bounds();
    let extent = (bounds.max - bounds.min).max_element().max(1e-3);
    let ground = if up == glam::Vec3::Y {
        let centre = glam::Vec3::new(bounds.center().x, bounds.min.y, bounds.center().z);
        super::ground_plane("ground", centre, 1.5 * extent, 32, glam::Vec3::splat(0.8))
    } else {
        // The y-up plane built at the origin, turned onto `up`, then moved under the scene.
        let lowest = scene
            .objects
            .iter()
            .flat_map(|mesh| mesh.positions.iter())
            .map(|p| p.dot(up))
            .fold(f32::INFINITY, f32::min);
        let centre = bounds.center() + (lowest - bounds.center().dot(up)) * up;
        let turn = glam::Quat::from_rotation_arc(glam::Vec3::Y, up);
        let mut plane =
            super::ground_plane("ground", glam::Vec3::ZERO, 1.5 * extent, 32, glam::Vec3::splat(0.8));
        plane.positions.iter_mut().for_each(|p| *p = centre + turn * *p);
        plane.normals.iter_mut().for_each(|n| *n = up);
        plane
    };
    scene.objects.push(ground);
    Ok(())
}

/// The built-in molecule (`--scene globule`): a synthetic protein-like globule of 417 atoms
/// (`scripts/make_test_molecule.py`), embedded so the evaluation suite and the tests have a
/// molecule without any files.
pub const BUILTIN_MOLECULE: &str = "globule";
const BUILTIN_MOLECULE_PDB: &str = include_str!("../../assets/globule.pdb");

/// Name of the object that draws a molecule's atoms.
pub const ATOMS_OBJECT: &str = "atoms";

/// Lloyd fitting grows with spheres × voxels; beyond this a fit takes minutes.
pub const MAX_SPHERES_PER_OBJECT: usize = 2048;

/// Whether `--scene` names a molecule: a `.pdb` file (any case) or the built-in one. Its atoms
/// are its occluders, drawn as icospheres (`--atom-subdivisions`); `--spheres` is for meshes.
pub fn is_molecule(spec: &str) -> bool {
    is_pdb_file(spec) || spec == BUILTIN_MOLECULE
}

fn is_pdb_file(spec: &str) -> bool {
    Path::new(spec).extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("pdb"))
}

/// Loads `--scene` with its distant occluders: a PDB molecule is rendered as one icosphere per
/// atom and occludes with its exact atom spheres; a mesh gets a sphere set per object (or the
/// spheres of `--spheres-file`).
pub fn load_scene_with_occluders(spec: &str, args: &OccluderArgs) -> Result<(Scene, Occluders)> {
    if is_molecule(spec) {
        if args.spheres_per_object.is_some() {
            return Err(Error::invalid("--spheres", "applies to meshes; a molecule's atoms are its spheres"));
        }
        let molecule = if is_pdb_file(spec) {
            super::load_pdb(Path::new(spec))?
        } else {
            super::parse_pdb(BUILTIN_MOLECULE_PDB, BUILTIN_MOLECULE)?
        };
        let subdivisions = args.atom_subdivisions.unwrap_or(super::ATOM_SUBDIVISIONS);
        let mesh = super::spheres_mesh(
            ATOMS_OBJECT,
            &molecule.spheres,
            subdivisions,
            glam::Vec3::new(0.85, 0.8, 0.7),
        )?;
        let mut scene = Scene { source: molecule.source.clone(), objects: vec![mesh] };
        if let Some(up) = args.ground {
            add_ground(&mut scene, up)?;
        }
        let occluders = match &args.spheres_file {
            Some(path) => Occluders::from_file(path)?,
            None => {
                let mut occluders =
                    Occluders::from_spheres(molecule.spheres.clone(), "atoms", 0.0, Vec::new());
                occluders.motions = vec![SphereMotion::Field { object: 0, rest: molecule.spheres }];
                occluders
            }
        };
        return Ok((scene, occluders));
    }
    if args.atom_subdivisions.is_some() {
        return Err(Error::invalid(
            "--atom-subdivisions",
            "applies to molecules (.pdb); a mesh is drawn as it is",
        ));
    }
    let mut scene = load_scene(spec)?;
    if let Some(up) = args.ground {
        add_ground(&mut scene, up)?;
    }
    let occluders = mesh_occluders(&scene, args)?;
    Ok((scene, occluders))
}

/// The distant occluders of a mesh scene: `args.spheres_file`'s, or fitted spheres and surfels
/// per object.
pub fn mesh_occluders(scene: &Scene, args: &OccluderArgs) -> Result<Occluders> {
    if let Some(path) = &args.spheres_file {
        return Occluders::from_file(path);
    }
    if args.spheres_per_object == Some(0)
        || args.spheres_per_object.is_some_and(|k| k > MAX_SPHERES_PER_OBJECT)
    {
        return Err(Error::invalid(
            "--spheres",
            format!("must be 1..={MAX_SPHERES_PER_OBJECT} spheres per object"),
        ));
    }
    let start = std::time::Instant::now();
    let options = super::SphereSetOptions::default();
    let spacing = args.surfel_spacing.unwrap_or(SURFEL_SPACING_OF_DIAGONAL * scene.bounds().diagonal());
    if !(spacing.is_finite() && spacing > 0.0) {
        return Err(Error::invalid("--r-far", format!("{spacing}: must be a positive, finite distance")));
    }
    // A flat surface gives about one surfel per spacing² of area; curved ones a few more.
    let area: f32 = scene.objects.iter().map(super::surfels::surface_area).sum();
    // The levels add a quarter, a sixteenth, ... of the finest level's count.
    let levels_sum: f32 = (0..SURFEL_LEVELS).map(|level| 0.25f32.powi(level as i32)).sum();
    let spacing = spacing.max((2.0 * levels_sum * area / MAX_SURFELS as f32).sqrt());
    let bounds = scene.bounds();
    let mut spheres = Vec::new();
    let mut facing = Vec::new();
    let mut patches = Vec::new();
    let mut surfel_count = 0;
    let mut objects = Vec::new();
    let mut motions = Vec::new();
    for (object, mesh) in scene.objects.iter().enumerate() {
        // Spheres fitted inside the solid (where it has one) ...
        let k = args.spheres_per_object.unwrap_or_else(|| super::default_sphere_count(mesh));
        let mut record = OccluderObject {
            name: mesh.name.clone(),
            spheres: 0,
            surfels: 0,
            volume_coverage: 0.0,
            skipped: None,
        };
        match super::build_sphere_set(mesh, k, &options) {
            Ok(set) => {
                record.spheres = set.spheres.len();
                record.volume_coverage = set.quality.volume_coverage;
                facing.resize(spheres.len() + set.spheres.len(), glam::Vec4::ZERO);
                patches.resize(spheres.len() + set.spheres.len(), Default::default());
                spheres.extend_from_slice(&set.spheres);
                motions.push(SphereMotion::Bound { object, rest: set.spheres, binding: set.binding });
            }
            // Objects without volume (a ground plane, walls of one sheet) have no spheres;
            // their surfels stand for them.
            Err(e) => record.skipped = Some(e.to_string()),
        }
        // ... and surfels of its surface: walls, floors and sheets that a few spheres inside a
        // solid cannot stand for. Under deformation their centres follow the deformation field
        // (as atoms do); their normals keep the rest pose.
        let wanted = match args.surfels {
            SurfelObjects::All => true,
            SurfelObjects::Flat => record.skipped.is_some(),
            SurfelObjects::Off => false,
        };
        if wanted {
            let mut surfels = Vec::new();
            let mut inner = Vec::new();
            // The levels are independent: built in parallel, kept in level order.
            let levels: Vec<Vec<super::Surfel>> = (0..SURFEL_LEVELS)
                .into_par_iter()
                .map(|level| super::surface_surfels(mesh, spacing * (1u32 << level) as f32, bounds.min))
                .collect();
            for (level, level_surfels) in levels.iter().enumerate() {
                let level_spacing = spacing * (1u32 << level) as f32;
                // Level L takes over where the surfels of level L − 1 in its cell stop
                // reaching: its reach starts at the d_far of the smallest of them (r/√ε; a
                // full cell's r is spacing/√π), but no nearer than SURFEL_HANDOVER_FLOOR of a
                // full cell's. A partly covered cell (a wall's edge, one of a cell's layers)
                // reaches less than a full one, and a hand-over at the full cell's reach left
                // a ring of directions that no level covered.
                let full_finer_radius =
                    if level == 0 { 0.0 } else { 0.5 * level_spacing / std::f32::consts::PI.sqrt() };
                let smallest_finer = if level == 0 {
                    std::collections::HashMap::new()
                } else {
                    smallest_radius_per_cell(&levels[level - 1], level_spacing, bounds.min)
                };
                for surfel in level_surfels {
                    let finer_radius = smallest_finer
                        .get(&cell_and_facing(surfel, level_spacing, bounds.min))
                        .map_or(full_finer_radius, |r: &f32| {
                            r.clamp(SURFEL_HANDOVER_FLOOR * full_finer_radius, full_finer_radius)
                        });
                    inner.push((finer_radius / surfel.sphere.radius).min(1.0));
                    surfels.push(*surfel);
                }
            }
            let rest: Vec<Sphere> = surfels.iter().map(|s| s.sphere).collect();
            record.spheres += surfels.len();
            record.surfels = surfels.len();
            surfel_count += surfels.len();
            spheres.extend_from_slice(&rest);
            facing.extend(surfels.iter().zip(&inner).map(|(s, w)| s.facing.extend(*w)));
            // A closed surface's patches block from their front only: a receiver behind one
            // faces the solid's other side, whose own patches block it (and its own merged
            // coarse patch must not). An open sheet has no other side: under the union its
            // patches block from both (the inside of a folded card, the room behind a wall
            // of one sheet) wherever the scene reaches behind them, which a ground plane's
            // do not (its billboards then keep their half-space bound). The additive and
            // multiplicative modes keep every patch one-sided.
            let open = record.skipped.is_some();
            patches.extend(surfels.iter().map(|s| {
                if open && scene_reaches_behind(&bounds, s) {
                    s.patch.two_sided()
                } else {
                    s.patch
                }
            }));
            motions.push(SphereMotion::Field { object, rest });
        }
        objects.push(record);
    }
    let mut occluders = Occluders::from_spheres(spheres, "lloyd", start.elapsed().as_secs_f64(), objects);
    occluders.motions = motions;
    occluders.surfels = surfel_count;
    occluders.surfel_spacing = if surfel_count > 0 { spacing } else { 0.0 };
    if surfel_count > 0 {
        occluders.facing = facing;
        occluders.patches = patches;
    }
    Ok(occluders)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ground_faces_the_up_direction_under_the_lowest_point() {
        let sphere = || Scene {
            source: "test".into(),
            objects: vec![crate::scene::uv_sphere(
                "s",
                glam::Vec3::new(1.0, 2.0, 3.0),
                0.5,
                8,
                16,
                glam::Vec3::ONE,
            )],
        };
        for up in [glam::Vec3::Y, glam::Vec3::Z, glam::Vec3::new(1.0, 1.0, 0.0)] {
            let mut scene = sphere();
            add_ground(&mut scene, up).unwrap();
            let (ground, unit) = (&scene.objects[1], up.normalize());
            let lowest = scene.objects[0].positions.iter().map(|p| p.dot(unit)).fold(f32::INFINITY, f32::min);
            for p in &ground.positions {
                assert!((p.dot(unit) - lowest).abs() < 1e-4, "{up}: a ground vertex off the plane");
            }
            assert!(ground.normals.iter().all(|n| (*n - unit).length() < 1e-6));
            // Wound to face up, and centred under the object.
            let [a, b, c] = [0, 1, 2].map(|i| ground.positions[ground.indices[i] as usize]);
            assert!((b - a).cross(c - a).dot(unit) > 0.0, "{up}: wound facing down");
            let centre = ground.positions.iter().sum::<glam::Vec3>() / ground.positions.len() as f32;
            let offset = centre - glam::Vec3::new(1.0, 2.0, 3.0);
            assert!((offset - offset.dot(unit) * unit).length() < 1e-4, "{up}: off centre by {offset}");
        }
        assert!(add_ground(&mut sphere(), glam::Vec3::ZERO).is_err());
        assert!(add_ground(&mut sphere(), glam::Vec3::NAN).is_err());
    }

    /// A plate whose edges cut the grid's cells: a coarser level takes over nearer over the
    /// edges, whose finer cells are partly covered and reach less, than over the middle, and
    /// never nearer than the floor.
    #[test]
    fn the_shaders_hand_over_floor_is_the_hosts() {
        // The shaders read the floor as f32 bits from the shared interface.
        assert_eq!(
            f32::from_bits(crate::shader_interface::SURFEL_HANDOVER_FLOOR_BITS),
            SURFEL_HANDOVER_FLOOR
        );
    }

    #[test]
    fn coarser_surfels_take_over_where_partial_finer_cells_stop() {
        // 2.35 wide: the grid starts at its corner, so its far finer cells are 40% covered.
        let plate =
            crate::scene::ground_plane("plate", glam::Vec3::new(0.3, 0.0, 0.3), 1.175, 8, glam::Vec3::ONE);
        let scene = Scene { source: "test".into(), objects: vec![plate] };
        let spacing = 0.25;
        let args = OccluderArgs { surfel_spacing: Some(spacing), ..Default::default() };
        let occluders = mesh_occluders(&scene, &args).unwrap();
        // A full cell's radius at level L (its side spacing·2^L, its area that squared).
        let full_radius = |level: u32| spacing * (1u32 << level) as f32 / std::f32::consts::PI.sqrt();
        let (mut edge, mut middle) = (Vec::new(), Vec::new());
        for (sphere, facing) in occluders.spheres.iter().zip(&occluders.facing) {
            if facing.w == 0.0 {
                continue;
            }
            // Where it takes over, as a fraction of the finer level's full cell's reach. (A
            // coarse surfel smaller than that starts where its own reach would: skipped.)
            let start = facing.w * sphere.radius;
            if start >= 0.9999 * sphere.radius {
                continue;
            }
            let level =
                (1..SURFEL_LEVELS).find(|&l| start <= full_radius(l - 1) * 1.0001).expect("a coarser level");
            let fraction = start / full_radius(level - 1);
            assert!(fraction >= SURFEL_HANDOVER_FLOOR * 0.9999, "level {level} starts at {fraction}");
            // Level 1: its cells on the plate's edges are partly covered, the others whole.
            if level == 1 && sphere.radius < 0.8 * full_radius(1) {
                edge.push(fraction);
            } else if level == 1 && sphere.radius > 0.95 * full_radius(1) {
                middle.push(fraction);
            }
        }
        // (A whole cell can hold a finer sliver, a piece of a triangle whose centroid fell in
        // it, and then starts at the floor too: most whole cells do not.)
        middle.sort_by(f32::total_cmp);
        let largest_edge = edge.iter().copied().fold(0.0, f32::max);
        assert!(!edge.is_empty() && !middle.is_empty());
        assert!(largest_edge < 0.85 && middle[middle.len() / 2] > 0.9, "edges {edge:?}, middle {middle:?}");
    }

    #[test]
    fn mesh_objects_get_surfels_and_a_scene_wide_cap_holds() {
        let args = OccluderArgs::default();
        let (scene, occluders) = load_scene_with_occluders("sphere-on-plane", &args).unwrap();
        assert!(occluders.surfels > 0 && occluders.facing.len() == occluders.count);
        let flat = occluders.objects.iter().find(|o| o.skipped.is_some()).expect("the ground has no volume");
        assert!(flat.surfels > 0 && flat.spheres == flat.surfels, "{flat:?}");
        let expected = SURFEL_SPACING_OF_DIAGONAL * scene.bounds().diagonal();
        assert!((occluders.surfel_spacing - expected).abs() < 1e-6);
        // A tiny spacing would ask for millions: the grid coarsens to stay under the cap.
        let tiny = OccluderArgs { surfel_spacing: Some(1e-4), ..Default::default() };
        let capped = load_scene_with_occluders("sphere-on-plane", &tiny).unwrap().1;
        assert!(capped.surfels <= MAX_SURFELS && capped.surfels > MAX_SURFELS / 8, "{}", capped.surfels);
        let flat = OccluderArgs { surfels: SurfelObjects::Flat, ..Default::default() };
        let flat_only = load_scene_with_occluders("sphere-on-plane", &flat).unwrap().1;
        assert!(flat_only.surfels > 0 && flat_only.surfels < occluders.surfels);
        assert!(flat_only.objects.iter().all(|o| (o.surfels > 0) == o.skipped.is_some()));
        let off = OccluderArgs { surfels: SurfelObjects::Off, ..Default::default() };
        let spheres_only = load_scene_with_occluders("sphere-on-plane", &off).unwrap().1;
        assert_eq!((spheres_only.surfels, spheres_only.facing.len()), (0, 0));
    }

    #[test]
    fn a_molecules_atoms_are_drawn_with_the_subdivisions_asked_for() {
        let triangles = |atom_subdivisions| {
            let args = OccluderArgs { atom_subdivisions, ..Default::default() };
            let (scene, occluders) = load_scene_with_occluders(BUILTIN_MOLECULE, &args).unwrap();
            (scene.triangle_count(), occluders.spheres.len())
        };
        let (default, atoms) = triangles(None);
        assert_eq!(default, 320 * atoms);
        assert_eq!(triangles(Some(0)), (20 * atoms, atoms));
        assert_eq!(triangles(Some(3)).0, 1280 * atoms);
        let too_fine = OccluderArgs { atom_subdivisions: Some(4), ..Default::default() };
        assert!(load_scene_with_occluders(BUILTIN_MOLECULE, &too_fine).is_err());
        let on_a_mesh = OccluderArgs { atom_subdivisions: Some(1), ..Default::default() };
        assert!(load_scene_with_occluders("blocks", &on_a_mesh).is_err());
    }

    #[test]
    fn coarser_surfel_levels_reach_on_from_where_the_finer_ones_stop() {
        let (_, occluders) = load_scene_with_occluders("room", &OccluderArgs::default()).unwrap();
        let surfels: Vec<(&Sphere, &glam::Vec4)> = occluders
            .spheres
            .iter()
            .zip(&occluders.facing)
            .filter(|(_, f)| f.truncate() != glam::Vec3::ZERO)
            .collect();
        assert_eq!(surfels.len(), occluders.surfels);
        let finest: Vec<_> = surfels.iter().filter(|(_, f)| f.w == 0.0).collect();
        let coarser: Vec<_> = surfels.iter().filter(|(_, f)| f.w > 0.0).collect();
        assert!(!finest.is_empty() && !coarser.is_empty());
        assert!(coarser.len() < finest.len(), "coarser cells are fewer");
        assert!(coarser.iter().all(|(_, f)| f.w <= 1.0));
        // A full level-1 cell (radius spacing·2/√π) starts reaching at most at half its own
        // d_far, where a full level-0 cell (radius spacing/√π) stops, and no nearer than
        // SURFEL_HANDOVER_FLOOR of that (nearer where its level-0 cells are partial).
        let full_level1 = 2.0 * occluders.surfel_spacing / std::f32::consts::PI.sqrt();
        let (sphere, facing) = coarser
            .iter()
            .min_by(|a, b| (a.0.radius - full_level1).abs().total_cmp(&(b.0.radius - full_level1).abs()))
            .unwrap();
        assert!(
            (sphere.radius - full_level1).abs() < 0.05 * full_level1,
            "{} vs {full_level1}",
            sphere.radius
        );
        let start = facing.w * sphere.radius;
        assert!(
            start <= 0.5 * full_level1 + 1e-5 && start >= SURFEL_HANDOVER_FLOOR * 0.5 * full_level1 - 1e-5
        );
    }
}
