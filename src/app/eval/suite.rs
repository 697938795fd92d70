//! The cases of the evaluation suite: a scene, a camera, and whether the case may be used to
//! choose defaults (`tuning`) or is kept out of tuning to check that a choice generalises
//! (`held out`). The procedural cases ship with the code; the model cases are added when the
//! development models (`../shared/models/` of a checkout, or `--models DIR`) are present.

use glam::Vec3;
use std::path::{Path, PathBuf};

/// Where a case's scene comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum CaseScene {
    /// A built-in `--scene` name.
    Builtin(&'static str),
    /// A file of the models folder (relative path).
    Model(PathBuf),
}

/// How a case's camera is placed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CaseView {
    /// The scene's automatic 3/4 framing (as `vkao render` without a camera).
    Framed,
    /// An explicit look-at (45° vertical field of view).
    LookAt { eye: Vec3, target: Vec3, up: Vec3 },
}

#[derive(Clone, Debug, PartialEq)]
pub struct EvalCase {
    pub name: &'static str,
    pub scene: CaseScene,
    /// Put the scene on a ground plane (`--ground`).
    pub ground: bool,
    pub view: CaseView,
    /// r_far of this case (world units); `None`: the scene's default.
    pub r_far: Option<f32>,
    /// Kept out of tuning: defaults are chosen on the other cases and checked on these.
    pub held_out: bool,
}

impl EvalCase {
    /// The ground plane's up direction, if the case has one: the camera's up.
    pub fn ground_up(&self) -> Option<Vec3> {
        let up = match self.view {
            CaseView::Framed => Vec3::Y,
            CaseView::LookAt { up, .. } => up,
        };
        self.ground.then_some(up)
    }
}

const fn look_at(eye: [f32; 3], target: [f32; 3], up: [f32; 3]) -> CaseView {
    CaseView::LookAt {
        eye: Vec3::from_array(eye),
        target: Vec3::from_array(target),
        up: Vec3::from_array(up),
    }
}

const Y: [f32; 3] = [0.0, 1.0, 0.0];
const Z: [f32; 3] = [0.0, 0.0, 1.0];

fn builtin(name: &'static str, view: CaseView, r_far: Option<f32>, held_out: bool) -> EvalCase {
    EvalCase { name, scene: CaseScene::Builtin(name), ground: false, view, r_far, held_out }
}

/// The cases that need no files: the default scene, the analytic sphere on a plane, and the
/// procedural stress scenes of `scene::suite`.
pub fn repo_cases() -> Vec<EvalCase> {
    vec![
        builtin("default", CaseView::Framed, None, false),
        builtin("sphere-on-plane", look_at([0.0, 2.2, 4.5], [0.0, 0.5, 0.0], Y), None, false),
        builtin("slots", look_at([0.7, 1.1, 1.3], [0.0, 0.35, 0.0], Y), Some(0.15), false),
        builtin("poles", look_at([0.4, 1.0, 2.3], [0.0, 0.45, 0.0], Y), Some(0.25), false),
        builtin("stairs", look_at([2.0, 1.7, 1.9], [0.0, 0.5, 0.0], Y), Some(0.3), true),
        builtin("room", look_at([0.6, 0.95, 2.9], [-0.4, 0.45, -1.2], Y), Some(0.5), false),
        builtin("courtyard", look_at([10.0, 8.0, 12.0], [0.0, 0.5, 0.0], Y), Some(1.0), true),
        // Thin boards that go on hidden to the back panel (the sheet case of GTAO's thickness).
        builtin("shelves", look_at([0.9, 1.0, 1.5], [0.0, 0.55, -0.05], Y), Some(0.3), true),
        // A close-up with a large r_far: the search disc spans well over 150 pixels.
        EvalCase {
            name: "blocks-closeup",
            scene: CaseScene::Builtin("blocks"),
            ground: false,
            view: look_at([0.9, 1.0, 1.4], [0.0, 0.4, 0.0], Y),
            r_far: Some(1.0),
            held_out: false,
        },
        // Held-out close-ups: a user walking up to the stairs, and standing in the courtyard's
        // corner, with an r_far at the scale of the room: occluders beyond the picture's
        // edges matter, as in blocks-closeup.
        EvalCase {
            name: "stairs-closeup",
            scene: CaseScene::Builtin("stairs"),
            ground: false,
            view: look_at([0.8, 0.9, 0.9], [0.0, 0.35, 0.0], Y),
            r_far: Some(0.6),
            held_out: true,
        },
        EvalCase {
            name: "courtyard-inside",
            scene: CaseScene::Builtin("courtyard"),
            ground: false,
            view: look_at([2.2, 1.6, 2.4], [-1.5, 0.9, -3.0], Y),
            r_far: Some(2.0),
            held_out: true,
        },
        // Open sheets seen from behind: the inside of a folded card, a partition's back.
        builtin("cards", look_at([1.8, 1.3, 2.0], [-0.2, 0.3, 0.0], Y), None, true),
        // The built-in molecule (synthetic): overlapping atoms, crevices, hidden atoms.
        EvalCase {
            name: "globule",
            scene: CaseScene::Builtin("globule"),
            ground: false,
            view: CaseView::Framed,
            r_far: None,
            held_out: true,
        },
    ]
}

fn model(name: &'static str, file: &str, ground: bool, view: CaseView, held_out: bool) -> EvalCase {
    EvalCase { name, scene: CaseScene::Model(PathBuf::from(file)), ground, view, r_far: None, held_out }
}

/// Cases on real models (CAD parts, a shelving pod, organic meshes, proteins), each with
/// the scene's default r_far, as a user would first render them.
pub fn model_cases() -> Vec<EvalCase> {
    vec![
        model("bunny", "bunny.obj", true, CaseView::Framed, false),
        model(
            "anymal-cad",
            "suite/anymal_base_on_ground.obj",
            false,
            look_at([0.5, -0.8, 0.55], [0.0, 0.0, 0.05], Z),
            false,
        ),
        model(
            "b1-trunk-cad",
            "suite/b1_trunk_on_ground.obj",
            false,
            look_at([0.55, -0.9, 0.5], [0.0, 0.0, -0.03], Z),
            true,
        ),
        // A z-up table of five boxes on its own ground (`--ground --up 0,0,1`): thin legs
        // under a slab, the classic contact-shadow case. Never tuned on.
        model("table", "suite/table.obj", true, look_at([1.3, -1.5, 1.1], [0.0, 0.0, 0.3], Z), true),
        model("kiva-shelf", "suite/kiva_shelf.obj", true, look_at([1.6, 1.9, 2.2], [0.0, 1.0, 0.0], Y), true),
        model("duck", "suite/duck_on_ground.obj", false, look_at([1.4, 1.7, 2.2], [-0.1, 0.7, 0.0], Y), true),
        model(
            "teddy",
            "suite/teddy_on_ground.obj",
            false,
            look_at([1.4, 1.25, 1.8], [0.68, 0.6, 0.32], Y),
            false,
        ),
        model("trpcage", "trpcage.pdb", false, CaseView::Framed, false),
        model("cobrotoxin", "suite/cobrotoxin.pdb", false, CaseView::Framed, true),
        model("hiv-protease", "suite/4E43.pdb", false, CaseView::Framed, false),
        model("md-1u19", "md_1u19.pdb", false, CaseView::Framed, true),
        // Two solvated systems, boxes of water around a membrane protein (52K atoms) and
        // around a clay slab (9K), their atoms 2 to 4 pixels wide. Never tuned on.
        model("rhodopsin-box", "rho.pdb", false, CaseView::Framed, true),
        model("clay-box", "suite/big.pdb", false, CaseView::Framed, true),
    ]
}

/// The models folder: `explicit` if given, else `../shared/models` when it exists.
pub fn models_dir(explicit: Option<&Path>) -> Option<PathBuf> {
    match explicit {
        Some(dir) => Some(dir.to_path_buf()),
        None => {
            let default = Path::new("../shared/models");
            default.is_dir().then(|| default.to_path_buf())
        }
    }
}

/// Every case available here: the repository's, then the models' whose files exist.
pub fn available_cases(models: Option<&Path>) -> Vec<(EvalCase, Option<PathBuf>)> {
    let mut cases: Vec<(EvalCase, Option<PathBuf>)> = repo_cases().into_iter().map(|c| (c, None)).collect();
    if let Some(dir) = models {
        for case in model_cases() {
            if let CaseScene::Model(file) = &case.scene {
                let path = dir.join(file);
                if path.is_file() {
                    cases.push((case, Some(path)));
                }
            }
        }
    }
    cases
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cases_have_unique_names_and_both_sets_are_populated() {
        let mut names: Vec<&str> = repo_cases().iter().chain(&model_cases()).map(|c| c.name).collect();
        let count = names.len();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), count, "duplicate case names");
        for cases in [repo_cases(), model_cases()] {
            assert!(cases.iter().any(|c| c.held_out) && cases.iter().any(|c| !c.held_out));
        }
        for case in repo_cases() {
            let CaseScene::Builtin(name) = case.scene else { panic!("repo cases are built-ins") };
            let options = crate::scene::OccluderArgs::default();
            assert!(crate::scene::load_scene_with_occluders(name, &options).is_ok(), "{name}");
        }
    }
}
