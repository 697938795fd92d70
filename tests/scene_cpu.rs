//! CPU-side scene features: PDB molecules, sphere sets fitted to meshes (paper §5), sphere
//! files, deformations and the rest-pose sphere binding (paper Fig. 5).
//!
//! Everything here runs without a GPU and without `/work/shared`: tests that read the real
//! models there return early with a message when it is absent (CI has no such folder), and
//! the bunny timing test is `#[ignore]`d because it is only meaningful in a release build:
//! `cargo test --release --test scene_cpu -- --nocapture --include-ignored`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use glam::Vec3;

use vkao::scene::pdb::DEFAULT_RADIUS;
use vkao::scene::voxel::{is_closed, voxelise, InsideTest};
use vkao::scene::{
    build_sphere_set, default_sphere_count, deform_mesh, ground_plane, load_obj, load_pdb, load_spheres_file,
    parse_pdb, parse_spheres, reposition_spheres, uv_sphere, write_spheres_obj, Aabb, Deformation, Mesh,
    SceneError, Sphere, SphereSet, SphereSetOptions,
};

const SHARED_MODELS: &str = "/work/shared/models";

/// Options small enough for a debug build: a 40³ grid.
fn quick_options() -> SphereSetOptions {
    SphereSetOptions { resolution: 40, ..SphereSetOptions::default() }
}

/// The path of a shared model, or `None` (with a message) when the folder is absent.
fn shared_model(name: &str) -> Option<PathBuf> {
    let path = Path::new(SHARED_MODELS).join(name);
    if path.is_file() {
        Some(path)
    } else {
        println!("skipping: {} not found (no /work/shared here)", path.display());
        None
    }
}

// ---------------------------------------------------------------- PDB

/// One ATOM/HETATM record laid out in the PDB v3.3 columns. `name` is the 4-character
/// field of columns 13–16, as the convention aligns it.
fn atom_line(record: &str, serial: u32, name: &str, residue: &str, p: [f32; 3], element: &str) -> String {
    assert_eq!(name.len(), 4);
    let [x, y, z] = p;
    format!(
        "{record:<6}{serial:>5} {name} {residue:>3} A{seq:>4}    {x:>8.3}{y:>8.3}{z:>8.3}{occ:>6.2}{b:>6.2}          {element:>2}",
        seq = 1,
        occ = 1.0,
        b = 0.0
    )
}

#[test]
fn pdb_records_give_atoms_and_bondi_radii() {
    let text = [
        "HEADER    TEST".to_string(),
        "REMARK   an inline molecule".to_string(),
        atom_line("ATOM", 1, " N  ", "ALA", [1.0, 2.0, 3.0], "N"),
        atom_line("ATOM", 2, " CA ", "ALA", [-1.5, 0.25, 10.0], "C"),
        atom_line("ATOM", 3, " O  ", "ALA", [0.0, 0.0, 0.0], "O"),
        atom_line("ATOM", 4, " SG ", "CYS", [0.0, 0.0, 1.0], "S"),
        atom_line("ATOM", 5, "1HB ", "ALA", [0.0, 1.0, 0.0], ""),
        atom_line("ATOM", 6, "HG21", "THR", [0.0, 1.0, 1.0], ""),
        atom_line("HETATM", 7, "FE  ", "HEM", [5.0, 5.0, 5.0], ""),
        atom_line("HETATM", 8, "CA  ", " CA", [6.0, 5.0, 5.0], ""),
        atom_line("HETATM", 9, " P  ", "DMP", [7.0, 5.0, 5.0], "P"),
        atom_line("HETATM", 10, "CL  ", " CL", [8.0, 5.0, 5.0], "CL"),
        "TER".to_string(),
        "END".to_string(),
    ]
    .join("\n");
    let molecule = parse_pdb(&text, "inline.pdb").expect("valid records");
    assert_eq!(molecule.source, "inline.pdb");
    assert_eq!(molecule.atoms.len(), 10);
    assert_eq!(molecule.spheres.len(), 10);
    let elements: Vec<&str> = molecule.atoms.iter().map(|a| a.element.as_str()).collect();
    assert_eq!(elements, ["N", "C", "O", "S", "H", "H", "Fe", "Ca", "P", "Cl"]);
    let radii: Vec<f32> = molecule.spheres.iter().map(|s| s.radius).collect();
    assert_eq!(radii, [1.55, 1.70, 1.52, 1.80, 1.20, 1.20, DEFAULT_RADIUS, DEFAULT_RADIUS, 1.80, 1.75]);
    assert_eq!(molecule.unknown_elements, 2, "Fe and Ca have no Bondi radius");
    assert_eq!(molecule.unknown_symbols, ["Ca", "Fe"]);
    assert_eq!(molecule.spheres[1].center(), Vec3::new(-1.5, 0.25, 10.0));
    assert_eq!(molecule.atoms[1].name, "CA");
    assert_eq!(molecule.atoms[1].residue, "ALA");
    assert!(molecule.atoms[6].hetero && !molecule.atoms[0].hetero);
    let bounds = molecule.bounds();
    assert_eq!(bounds.max.z, 10.0 + 1.70);
}

#[test]
fn pdb_reads_only_the_first_model_and_tolerates_crlf_and_short_tails() {
    let first = atom_line("ATOM", 1, " C  ", "GLY", [1.0, 0.0, 0.0], "");
    let second = atom_line("ATOM", 1, " C  ", "GLY", [9.0, 0.0, 0.0], "");
    // Cut after the z column (54 characters): occupancy and element are optional.
    let short = atom_line("ATOM", 2, " O  ", "GLY", [2.0, 0.0, 0.0], "")[..54].to_string();
    let text =
        format!("MODEL        1\r\n{first}\r\n{short}\r\nENDMDL\r\nMODEL        2\r\n{second}\r\nENDMDL\r\n");
    let molecule = parse_pdb(&text, "models.pdb").expect("valid");
    assert_eq!(molecule.atoms.len(), 2);
    assert_eq!(molecule.spheres[0].center[0], 1.0);
    assert_eq!(molecule.atoms[1].element, "O");
}

#[test]
fn malformed_pdb_records_are_typed_errors_naming_file_and_line() {
    let good = atom_line("ATOM", 1, " C  ", "GLY", [1.0, 2.0, 3.0], "C");
    let cases = [
        (good[..40].to_string(), "fewer than the 54"),
        (good.replacen("   2.000", "     abc", 1), "not a number"),
        (good.replacen("   2.000", "     NaN", 1), "not finite"),
        (good.replacen("   3.000", "     inf", 1), "not finite"),
        (good.replacen("   1.000", "        ", 1), "not a number"),
    ];
    for (bad, expected) in cases {
        let text = format!("REMARK first line\n{good}\n{bad}\n");
        let error = parse_pdb(&text, "bad.pdb").err();
        let Some(SceneError::Pdb { ref source, line, ref message }) = error else {
            panic!("{bad:?} gave {error:?}");
        };
        assert_eq!((source.as_str(), line), ("bad.pdb", 3), "{message}");
        assert!(message.contains(expected), "{message}");
        let shown = error.as_ref().map(ToString::to_string).unwrap_or_default();
        assert!(shown.starts_with("bad.pdb:3: ") && !shown.contains('\n'), "{shown}");
    }
    for empty in ["", "\n\n", "HEADER    NOTHING\nREMARK no atoms\nEND\n"] {
        let error = parse_pdb(empty, "empty.pdb").err();
        assert!(
            matches!(error, Some(SceneError::NoAtoms { ref source }) if source == "empty.pdb"),
            "{error:?}"
        );
    }
    let after_end = format!("END\n{good}\n");
    assert!(matches!(parse_pdb(&after_end, "x.pdb"), Err(SceneError::NoAtoms { .. })));
}

#[test]
fn pdb_files_load_and_missing_ones_are_io_errors() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("one.pdb");
    let mut bytes = atom_line("ATOM", 1, " N  ", "GLY", [0.0, 0.0, 0.0], "N").into_bytes();
    bytes.extend_from_slice(b"\nREMARK latin-1 \xe9 in a remark is fine\n");
    std::fs::write(&path, bytes).expect("write");
    let molecule = load_pdb(&path).expect("loads");
    assert_eq!(molecule.atoms.len(), 1);
    assert_eq!(molecule.source, path.display().to_string());

    let missing = load_pdb(&dir.path().join("missing.pdb")).err();
    assert!(matches!(missing, Some(SceneError::Io { .. })), "{missing:?}");
    assert!(matches!(load_pdb(dir.path()), Err(SceneError::Io { .. })));
}

#[test]
fn shared_pdb_files_parse_with_expected_atom_counts() {
    for (name, atoms) in [("trpcage.pdb", 296), ("md_1u19.pdb", 5_547), ("rho.pdb", 51_983)] {
        let Some(path) = shared_model(name) else { return };
        let start = Instant::now();
        let molecule = load_pdb(&path).expect("real file parses");
        let seconds = start.elapsed().as_secs_f64();
        assert_eq!(molecule.atoms.len(), atoms, "{name}");
        let mut counts = std::collections::BTreeMap::new();
        for atom in &molecule.atoms {
            *counts.entry(atom.element.as_str()).or_insert(0usize) += 1;
        }
        println!(
            "{name}: {} atoms in {:.1} ms, elements {counts:?}, unknown {} {:?}, bounds {:?}",
            molecule.atoms.len(),
            seconds * 1e3,
            molecule.unknown_elements,
            molecule.unknown_symbols,
            molecule.bounds()
        );
        // All three are proteins (plus water, lipids and ions): only common elements.
        assert_eq!(molecule.unknown_elements, 0, "{name}: {:?}", molecule.unknown_symbols);
        assert!(
            counts.keys().all(|e| ["C", "H", "N", "O", "S", "P", "Na"].contains(e)),
            "{name}: {counts:?}"
        );
    }
}

// ---------------------------------------------------------------- sphere sets

/// An axis-aligned box as 8 vertices and 12 outward-facing triangles.
fn box_mesh(min: Vec3, max: Vec3) -> Mesh {
    let corner = |i: u32| {
        Vec3::new(
            if i & 1 == 0 { min.x } else { max.x },
            if i & 2 == 0 { min.y } else { max.y },
            if i & 4 == 0 { min.z } else { max.z },
        )
    };
    let positions: Vec<Vec3> = (0..8).map(corner).collect();
    let centre = (min + max) * 0.5;
    let quads = [[0, 2, 6, 4], [1, 3, 7, 5], [0, 1, 5, 4], [2, 3, 7, 6], [0, 1, 3, 2], [4, 5, 7, 6]];
    let mut indices = Vec::new();
    for [a, b, c, d] in quads {
        for [p, q, r] in [[a, b, c], [a, c, d]] {
            let (pp, pq, pr) = (positions[p as usize], positions[q as usize], positions[r as usize]);
            let outward = (pq - pp).cross(pr - pp).dot((pp + pq + pr) / 3.0 - centre) > 0.0;
            indices.extend(if outward { [p, q, r] } else { [p, r, q] });
        }
    }
    let mut mesh = Mesh { name: "box".into(), positions, normals: Vec::new(), indices, albedo: Vec3::ONE };
    mesh.compute_smooth_normals();
    mesh
}

fn sphere_mesh() -> Mesh {
    uv_sphere("sphere", Vec3::new(0.5, -0.25, 2.0), 1.0, 32, 64, Vec3::ONE)
}

#[test]
fn closedness_follows_edge_manifoldness() {
    assert!(is_closed(&sphere_mesh()));
    assert!(is_closed(&box_mesh(Vec3::ZERO, Vec3::ONE)));
    assert!(!is_closed(&ground_plane("g", Vec3::ZERO, 1.0, 4, Vec3::ONE)));
    let mut flipped = box_mesh(Vec3::ZERO, Vec3::ONE);
    flipped.indices.swap(0, 1); // One triangle wound the wrong way.
    assert!(!is_closed(&flipped));
}

#[test]
fn one_sphere_for_a_sphere_is_the_sphere() {
    let mesh = sphere_mesh();
    let set = build_sphere_set(&mesh, 1, &quick_options()).expect("sphere set");
    let h = set.quality.voxel_size;
    assert_eq!(set.spheres.len(), 1);
    assert!(set.closed);
    assert_eq!(set.quality.inside_test, InsideTest::Parity);
    let sphere = set.spheres[0];
    assert!((sphere.center() - Vec3::new(0.5, -0.25, 2.0)).length() < 0.5 * h, "{sphere:?}");
    assert!((sphere.radius - 1.0).abs() < h, "{sphere:?}, voxel {h}");
    assert!(set.quality.volume_coverage > 0.97 && set.quality.overshoot < 0.05, "{:?}", set.quality);
    assert!((set.quality.mean_overlap - 1.0).abs() < 1e-6);
    assert_eq!(set.binding.spheres.len(), 1);
}

#[test]
fn eight_spheres_cover_most_of_a_box() {
    let mesh = box_mesh(Vec3::new(-0.6, 0.0, -0.5), Vec3::new(0.6, 1.0, 0.5));
    let set = build_sphere_set(&mesh, 8, &quick_options()).expect("sphere set");
    println!("box, K = 8: {:?} in {:.3} s", set.quality, set.build_seconds);
    assert_eq!(set.spheres.len(), 8);
    assert!(set.closed);
    assert!(set.quality.volume_coverage >= 0.8, "{:?}", set.quality);
    assert!(set.quality.overshoot < 0.2, "{:?}", set.quality);

    // The optimising step must beat volume-equivalent radii on its own objective,
    // uncovered + overshoot (both counted here as fractions of the solid).
    let plain = build_sphere_set(&mesh, 8, &SphereSetOptions { optimise_radii: false, ..quick_options() })
        .expect("sphere set");
    let error = |s: &SphereSet| {
        let q = &s.quality;
        let union_over_solid = q.volume_coverage / (1.0 - q.overshoot);
        (1.0 - q.volume_coverage) + q.overshoot * union_over_solid
    };
    println!("box, K = 8, volume-equivalent radii: {:?}", plain.quality);
    assert!(error(&set) < error(&plain), "{:?} vs {:?}", set.quality, plain.quality);
}

/// The built-in shelves are thin boards meeting at corners: a cluster of board voxels around a
/// corner has its centroid in the empty cell they enclose. Every sphere must sit in the solid
/// (its centre inside a board) and be no thicker than a few boards, or it stands for empty
/// space (a dark blob in the middle of a cell; the centroids gave spheres of 6 to 12 cm).
#[test]
fn spheres_of_thin_bent_boards_sit_in_the_boards() {
    let scene = vkao::scene::builtin_scene("shelves").expect("built-in");
    let boards = scene.objects.iter().find(|m| m.name == "shelves").expect("the boards");
    let options = SphereSetOptions::default();
    let set = build_sphere_set(boards, 8, &options).expect("sphere set");
    let solid = voxelise(boards, options.resolution).expect("voxelise");
    let grid = &solid.grid;
    for s in &set.spheres {
        assert!(grid.is_inside_point(s.center()), "sphere centre off the boards: {s:?}");
        assert!(s.radius < 0.04, "sphere much thicker than a 1.5 cm board: {s:?}");
    }
}

#[test]
fn more_spheres_fit_a_sphere_mesh_well_and_deterministically() {
    let mesh = sphere_mesh();
    let options = quick_options();
    let a = build_sphere_set(&mesh, 32, &options).expect("sphere set");
    let b = build_sphere_set(&mesh, 32, &options).expect("sphere set");
    println!("uv sphere, K = 32: {:?} in {:.3} s", a.quality, a.build_seconds);
    assert_eq!(a.spheres, b.spheres, "same input, same spheres");
    assert_eq!(a.binding, b.binding);
    assert_eq!(a.spheres.len(), 32);
    assert!(a.quality.volume_coverage > 0.85 && a.quality.overshoot < 0.15, "{:?}", a.quality);
    // No sphere sticks out far: overshoot costs as much as leaving a voxel uncovered.
    for s in &a.spheres {
        let reach = (s.center() - Vec3::new(0.5, -0.25, 2.0)).length() + s.radius;
        assert!(reach < 1.2, "{s:?}");
    }
    let other_seed = build_sphere_set(&mesh, 32, &SphereSetOptions { seed: 99, ..options }).expect("set");
    assert_ne!(a.spheres, other_seed.spheres, "the seed matters");
}

#[test]
fn open_meshes_use_the_majority_vote_and_still_fit() {
    // Remove the south-pole fan: a sphere with a hole at the bottom, like the bunny's base.
    let mut mesh = sphere_mesh();
    let slices = 64;
    let fan_start = 3 * slices; // North fan triangles and south fan triangles alternate.
    let north_only: Vec<u32> =
        mesh.indices[..2 * fan_start].chunks(6).flat_map(|pair| pair[..3].to_vec()).collect();
    mesh.indices.splice(..2 * fan_start, north_only);
    assert!(!is_closed(&mesh));
    let set = build_sphere_set(&mesh, 16, &quick_options()).expect("sphere set");
    println!("open uv sphere, K = 16: {:?}", set.quality);
    assert!(!set.closed);
    assert_eq!(set.quality.inside_test, InsideTest::MajorityVote);
    assert!(set.quality.odd_columns > 0);
    let solid = voxelise(&mesh, 40).expect("voxelise");
    let volume = solid.grid.inside_count() as f32 * solid.grid.voxel_size.powi(3);
    let exact = 4.0 / 3.0 * std::f32::consts::PI;
    assert!((volume / exact - 1.0).abs() < 0.05, "{volume} vs {exact}");
    assert!(set.quality.volume_coverage > 0.8, "{:?}", set.quality);
}

#[test]
fn sphere_set_rejects_unusable_input() {
    let mesh = sphere_mesh();
    let zero = build_sphere_set(&mesh, 0, &quick_options()).err();
    assert!(matches!(zero, Some(SceneError::SphereSet { .. })), "{zero:?}");
    let flat =
        build_sphere_set(&ground_plane("ground", Vec3::ZERO, 1.0, 4, Vec3::ONE), 8, &quick_options()).err();
    assert!(matches!(flat, Some(SceneError::SphereSet { ref object, .. }) if object == "ground"), "{flat:?}");
    let mut broken = sphere_mesh();
    broken.positions[3].x = f32::NAN;
    let nan = build_sphere_set(&broken, 8, &quick_options()).err();
    assert!(matches!(nan, Some(SceneError::NonFinite { vertex: 3, .. })), "{nan:?}");

    // A tiny solid has fewer voxels than requested spheres: fewer spheres, no error.
    let tiny = box_mesh(Vec3::ZERO, Vec3::new(1.0, 0.1, 0.1));
    let set =
        build_sphere_set(&tiny, 500, &SphereSetOptions { resolution: 16, ..quick_options() }).expect("set");
    assert!(!set.spheres.is_empty() && set.spheres.len() <= set.quality.inside_voxels);
}

#[test]
fn default_sphere_count_is_few_and_large() {
    assert_eq!(default_sphere_count(&box_mesh(Vec3::ZERO, Vec3::ONE)), 1);
    let mesh = vkao::scene::uv_sphere("s", Vec3::ZERO, 1.0, 32, 64, Vec3::ONE);
    assert_eq!(default_sphere_count(&mesh), vkao::scene::sphere_set::DEFAULT_SPHERES_PER_OBJECT);
}

// ---------------------------------------------------------------- sphere files

#[test]
fn sphere_files_parse_with_comments_and_blank_lines() {
    let text = "# x y z r\n\n1 2 3 0.5\n  -1e-1\t0 0 2 # inline comment\n\n";
    let spheres = parse_spheres(text, Path::new("s.txt")).expect("valid");
    assert_eq!(
        spheres,
        [Sphere::new(Vec3::new(1.0, 2.0, 3.0), 0.5), Sphere::new(Vec3::new(-0.1, 0.0, 0.0), 2.0)]
    );
}

#[test]
fn bad_sphere_files_are_typed_errors_with_line_numbers() {
    let cases = [
        ("1 2 3\n", 1, "expected 4"),
        ("# c\n1 2 3 4 5\n", 2, "expected 4"),
        ("1 2 3 1\n1 two 3 1\n", 2, "not a number"),
        ("1 2 3 1\n\n1 2 NaN 1\n", 3, "not finite"),
        ("inf 2 3 1\n", 1, "not finite"),
        ("1 2 3 0\n", 1, "not positive"),
        ("1 2 3 -2\n", 1, "not positive"),
    ];
    for (text, line_number, expected) in cases {
        let error = parse_spheres(text, Path::new("bad.txt")).err();
        let Some(SceneError::SpheresFile { line, ref message, .. }) = error else {
            panic!("{text:?} gave {error:?}");
        };
        assert_eq!(line, line_number, "{text:?}");
        assert!(message.contains(expected), "{message}");
        let shown = error.as_ref().map(ToString::to_string).unwrap_or_default();
        assert!(shown.starts_with(&format!("bad.txt:{line_number}: ")), "{shown}");
    }
    for empty in ["", "# only a comment\n\n   \n"] {
        let error = parse_spheres(empty, Path::new("empty.txt")).err();
        assert!(matches!(error, Some(SceneError::NoSpheres { .. })), "{error:?}");
    }
    let missing = load_spheres_file(Path::new("/definitely/missing/spheres.txt")).err();
    assert!(matches!(missing, Some(SceneError::Io { .. })), "{missing:?}");
}

#[test]
fn spheres_round_trip_through_files_and_obj_output() {
    let dir = tempfile::tempdir().expect("tempdir");
    let set = build_sphere_set(&sphere_mesh(), 4, &quick_options()).expect("set");
    let text: String = set
        .spheres
        .iter()
        .map(|s| format!("{} {} {} {}\n", s.center[0], s.center[1], s.center[2], s.radius))
        .collect();
    let list = dir.path().join("spheres.txt");
    std::fs::write(&list, text).expect("write");
    assert_eq!(load_spheres_file(&list).expect("reads back"), set.spheres);

    let obj = dir.path().join("spheres.obj");
    write_spheres_obj(&set.spheres, &obj).expect("write obj");
    let scene = load_obj(&obj).expect("valid obj");
    assert_eq!(scene.objects.len(), set.spheres.len());
    assert_eq!(scene.triangle_count(), 80 * set.spheres.len());
    for (object, sphere) in scene.objects.iter().zip(&set.spheres) {
        for (p, n) in object.positions.iter().zip(&object.normals) {
            let radial = *p - sphere.center();
            assert!((radial.length() - sphere.radius).abs() < 1e-4 * sphere.radius.max(1.0));
            assert!(n.dot(radial) > 0.0, "faces point outward");
        }
    }
    let unwritable = write_spheres_obj(&set.spheres, &dir.path().join("no/such/dir.obj")).err();
    assert!(matches!(unwritable, Some(SceneError::Io { .. })), "{unwritable:?}");
}

// ---------------------------------------------------------------- deformation and binding

/// A tall capsule-like solid (a sphere stretched along y), so bending and twisting show.
fn tall_mesh() -> Mesh {
    let mut mesh = uv_sphere("tall", Vec3::ZERO, 1.0, 24, 48, Vec3::ONE);
    for p in &mut mesh.positions {
        p.y *= 3.0;
    }
    mesh.compute_smooth_normals();
    mesh
}

#[test]
fn repositioned_spheres_follow_the_bound_vertices() {
    let mesh = tall_mesh();
    let bounds = mesh.bounds();
    let set = build_sphere_set(&mesh, 12, &quick_options()).expect("set");
    let (mut positions, mut normals, mut moved) = (Vec::new(), Vec::new(), Vec::new());
    for name in Deformation::NAMES {
        let deformation: Deformation = name.parse().expect("known");
        deform_mesh(&mesh, &deformation, &bounds, 0.7, &mut positions, &mut normals);
        reposition_spheres(&set.binding, &positions, &set.spheres, &mut moved).expect("matching binding");
        assert_eq!(moved.len(), set.spheres.len());
        for ((sphere, rest), bound) in moved.iter().zip(&set.spheres).zip(&set.binding.spheres) {
            assert!(!bound.vertices.is_empty() && bound.vertices.len() <= 8);
            let centroid: Vec3 =
                bound.vertices.iter().zip(&bound.weights).map(|(&v, &w)| w * positions[v as usize]).sum();
            assert!((sphere.center() - (centroid + bound.offset)).length() < 1e-5, "{name}");
            assert_eq!(sphere.radius, rest.radius);
            // The rest centre is the same construction on the rest vertices.
            let rest_centroid: Vec3 = bound
                .vertices
                .iter()
                .zip(&bound.weights)
                .map(|(&v, &w)| w * mesh.positions[v as usize])
                .sum();
            assert!((rest.center() - (rest_centroid + bound.offset)).length() < 1e-5);
        }
        let moved_far =
            moved.iter().zip(&set.spheres).any(|(m, r)| (m.center() - r.center()).length() > 0.05);
        assert!(moved_far, "{name} moved no sphere");
        assert!(normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-4));

        // The moved set still covers most of the deformed solid.
        let deformed = Mesh { positions: positions.clone(), normals: normals.clone(), ..mesh.clone() };
        let coverage = coverage_of(&deformed, &moved, 40);
        println!(
            "{name}: coverage of the deformed solid {coverage:.3} (rest {:.3})",
            set.quality.volume_coverage
        );
        assert!(coverage > 0.75 * set.quality.volume_coverage, "{name}: {coverage}");
    }
}

#[test]
fn identity_deformation_leaves_mesh_and_spheres_in_place_without_reallocating() {
    let mesh = tall_mesh();
    let bounds = mesh.bounds();
    let set = build_sphere_set(&mesh, 12, &quick_options()).expect("set");
    let (mut positions, mut normals, mut moved) = (Vec::new(), Vec::new(), Vec::new());
    let still = [
        ("twist", 0.0, Deformation::from_name("twist").expect("known")),
        ("bend, time 0", 0.0, Deformation::from_name("bend").expect("known")),
        ("zero amplitude", 1.3, Deformation::Wave { amplitude: 0.0, wavelengths: 2.0, period: 2.0 }),
    ];
    for (what, time, deformation) in still {
        deform_mesh(&mesh, &deformation, &bounds, time, &mut positions, &mut normals);
        assert_eq!(positions, mesh.positions, "{what}");
        reposition_spheres(&set.binding, &positions, &set.spheres, &mut moved).expect("binding");
        for (m, r) in moved.iter().zip(&set.spheres) {
            assert!((m.center() - r.center()).length() < 1e-5, "{what}: {m:?} vs {r:?}");
        }
    }
    // Buffers are reused frame to frame.
    let bend = Deformation::from_name("bend").expect("known");
    let pointers = (positions.as_ptr(), normals.as_ptr(), moved.as_ptr());
    for frame in 0..5 {
        deform_mesh(&mesh, &bend, &bounds, frame as f32 * 0.1, &mut positions, &mut normals);
        reposition_spheres(&set.binding, &positions, &set.spheres, &mut moved).expect("binding");
    }
    assert_eq!(pointers, (positions.as_ptr(), normals.as_ptr(), moved.as_ptr()));
    let wrong = reposition_spheres(&set.binding, &positions[1..], &set.spheres, &mut moved).err();
    assert!(matches!(wrong, Some(SceneError::BindingMismatch { .. })), "{wrong:?}");
    assert!(matches!("melt".parse::<Deformation>(), Err(SceneError::UnknownDeformation { .. })));
}

/// Fraction of the mesh's voxelised solid inside at least one of the spheres.
fn coverage_of(mesh: &Mesh, spheres: &[Sphere], resolution: usize) -> f32 {
    let solid = voxelise(mesh, resolution).expect("voxelise");
    let grid = &solid.grid;
    let [nx, ny, nz] = grid.dims;
    let (mut inside, mut covered) = (0usize, 0usize);
    for z in 0..nz {
        for y in 0..ny {
            for x in 0..nx {
                if grid.is_inside([x as i64, y as i64, z as i64]) {
                    inside += 1;
                    let p = grid.center(x, y, z);
                    covered += usize::from(spheres.iter().any(|s| p.distance(s.center()) <= s.radius));
                }
            }
        }
    }
    covered as f32 / inside as f32
}

// ---------------------------------------------------------------- the bunny (release only)

#[test]
#[ignore = "timing: run in release with --include-ignored"]
fn bunny_sphere_set_timing_and_quality() {
    let Some(path) = shared_model("bunny.obj") else { return };
    let scene = load_obj(&path).expect("bunny loads");
    let mesh = &scene.objects[0];
    println!(
        "bunny: {} triangles, {} vertices, closed {}, rayon threads {}, default K {}",
        mesh.triangle_count(),
        mesh.positions.len(),
        is_closed(mesh),
        rayon::current_num_threads(),
        default_sphere_count(mesh)
    );
    let options = SphereSetOptions::default();
    let _warm_up = build_sphere_set(mesh, 256, &options).expect("bunny sphere set");
    let mut times = Vec::new();
    let mut set = None;
    for _ in 0..5 {
        let built = build_sphere_set(mesh, 256, &options).expect("bunny sphere set");
        times.push(built.build_seconds);
        set = Some(built);
    }
    let set = set.expect("built");
    times.sort_by(f64::total_cmp);
    println!(
        "bunny K=256 resolution {}: build {:.3} s median (min {:.3}, max {:.3})",
        options.resolution, times[2], times[0], times[4]
    );
    println!("bunny K=256 quality: {:?}", set.quality);
    // Compare across RAYON_NUM_THREADS settings: the fit must not depend on them.
    let checksum = set.spheres.iter().fold(0u64, |h, s| {
        [s.center[0], s.center[1], s.center[2], s.radius]
            .iter()
            .fold(h, |h, v| h.rotate_left(7) ^ u64::from(v.to_bits()))
    });
    println!("bunny K=256 spheres checksum {checksum:016x}");
    let plain = build_sphere_set(mesh, 256, &SphereSetOptions { optimise_radii: false, ..options.clone() })
        .expect("plain");
    println!("bunny K=256 volume-equivalent radii: {:?}", plain.quality);
    for k in [64, 1024] {
        let other = build_sphere_set(mesh, k, &options).expect("set");
        println!("bunny K={k}: {:.3} s, {:?}", other.build_seconds, other.quality);
    }
    let fine =
        build_sphere_set(mesh, 256, &SphereSetOptions { resolution: 128, ..options.clone() }).expect("set");
    println!("bunny K=256 resolution 128: {:.3} s, {:?}", fine.build_seconds, fine.quality);

    // Per-frame cost of the deformation and the sphere update.
    let bounds = mesh.bounds();
    let (mut positions, mut normals, mut moved) = (Vec::new(), Vec::new(), Vec::new());
    let bend = Deformation::from_name("bend").expect("known");
    let start = Instant::now();
    let frames = 50;
    let mut reposition_seconds = 0.0;
    for frame in 0..frames {
        deform_mesh(mesh, &bend, &bounds, frame as f32 / 30.0, &mut positions, &mut normals);
        let t = Instant::now();
        reposition_spheres(&set.binding, &positions, &set.spheres, &mut moved).expect("binding");
        reposition_seconds += t.elapsed().as_secs_f64();
    }
    println!(
        "bunny bend per frame: deform + normals + reposition {:.3} ms, of which reposition {:.4} ms",
        start.elapsed().as_secs_f64() * 1e3 / frames as f64,
        reposition_seconds * 1e3 / frames as f64
    );
    if std::env::var_os("VKAO_SPHERES_OBJ").is_some() {
        write_spheres_obj(&set.spheres, Path::new("bunny_spheres.obj")).expect("write");
    }
    // This copy of the scan is watertight (V = 28,088, F = 56,172 = 2V - 4), so the
    // open-mesh fallback is measured on a copy with a hole cut into its base.
    assert!(set.closed);
    assert!(set.quality.volume_coverage > 0.8, "{:?}", set.quality);
    let open = without_base(mesh, 0.03);
    assert!(!is_closed(&open));
    let open_set = build_sphere_set(&open, 256, &options).expect("open bunny");
    let (closed_solid, open_solid) =
        (voxelise(mesh, options.resolution), voxelise(&open, options.resolution));
    let (closed_solid, open_solid) = (closed_solid.expect("voxelise"), open_solid.expect("voxelise"));
    assert_eq!(closed_solid.grid.dims, open_solid.grid.dims, "unreferenced vertices keep the bounds");
    let (a, b) = (closed_solid.grid.inside_flags(), open_solid.grid.inside_flags());
    let differing = a.iter().zip(b).filter(|(x, y)| x != y).count();
    println!(
        "open bunny (bottom 3% of triangles removed: {} of {}): {:.3} s, {:?}",
        mesh.triangle_count() - open.triangle_count(),
        mesh.triangle_count(),
        open_set.build_seconds,
        open_set.quality
    );
    println!(
        "open bunny majority-vote solid vs closed parity solid: {differing} voxels differ ({:.4} of the solid); \
         its spheres cover {:.3} of the true solid",
        differing as f64 / closed_solid.grid.inside_count() as f64,
        coverage_of(mesh, &open_set.spheres, options.resolution)
    );
    assert!(differing * 50 < closed_solid.grid.inside_count(), "{differing} voxels differ");
    if !cfg!(debug_assertions) {
        assert!(times[2] < 1.0, "bunny K=256 took {:.3} s", times[2]);
    }
}

/// Empty rest bounds (a mesh without vertices) leave every point where it is.
#[test]
fn deformation_of_an_empty_box_is_identity() {
    let p = Vec3::new(1.0, 2.0, 3.0);
    for name in Deformation::NAMES {
        let d = Deformation::from_name(name).expect("known");
        assert_eq!(d.at(&Aabb::empty(), 1.0, p), p);
    }
}

/// The mesh without the triangles lying entirely in the bottom `fraction` of its height:
/// a hole in the base like the raw Stanford scan's.
fn without_base(mesh: &Mesh, fraction: f32) -> Mesh {
    let bounds = mesh.bounds();
    let cut = bounds.min.y + fraction * (bounds.max.y - bounds.min.y);
    let indices = mesh
        .indices
        .chunks_exact(3)
        .filter(|t| t.iter().any(|&i| mesh.positions[i as usize].y > cut))
        .flatten()
        .copied()
        .collect();
    Mesh { indices, name: format!("{} (open)", mesh.name), ..mesh.clone() }
}
