//! Deforming models: a frame whose vertices were updated on the GPU (and whose spheres were
//! moved by their rest-pose binding) must equal a fresh render of the deformed scene.

mod common;

use glam::Vec3;
use vkao::animate::Animator;
use vkao::params::AoParams;
use vkao::passes::NdLayer;
use vkao::renderer::Renderer;
use vkao::scene::camera::Camera;
use vkao::scene::{load_scene_with_occluders, OccluderArgs};
use vkao::scene::{Deformation, Scene};
use vkao::PassId;

#[test]
fn gpu_vertex_update_matches_rendering_the_deformed_scene() {
    if !common::gpu_available() {
        return;
    }
    let (scene, occluders) = load_scene_with_occluders("sphere-on-plane", &OccluderArgs::default()).unwrap();
    assert!(occluders.count > 0, "the sphere needs a sphere set");
    let camera =
        Camera::look_at(Vec3::new(0.0, 3.0, 5.0), Vec3::new(0.0, 0.8, 0.0), Vec3::Y, 45.0, 0.1, 30.0, 96, 72)
            .unwrap();
    let params = AoParams::defaults_for(&scene);
    let mut animator =
        Animator::new(&scene, occluders.motions.clone(), Deformation::from_name("wave").unwrap());
    let frame = animator.frame(0.7).unwrap();
    let (vertices, spheres) = (frame.vertices.to_vec(), frame.spheres.to_vec());
    assert_eq!(spheres.len(), occluders.count);
    let moved = spheres.iter().zip(&occluders.spheres).filter(|(a, b)| a.center != b.center).count();
    assert!(moved > 0, "the deformation moved no sphere");
    // Surfels follow the deformation field too (the ground's stay: the wave moves them in its
    // plane or not at all, the sphere's move).
    let surfels_moved = spheres
        .iter()
        .zip(&occluders.spheres)
        .zip(&occluders.facing)
        .filter(|((a, b), facing)| **facing != glam::Vec4::ZERO && a.center != b.center)
        .count();
    assert!(surfels_moved > 0, "no surfel followed the deformation");

    let device = common::validated_device();
    // Animated: rest-pose upload, one rest frame, then the deformed vertices copied on the GPU.
    let mut animated = Renderer::new(&device, &scene, 96, 72, &params).unwrap();
    animated.set_occluders(&occluders.spheres, &occluders.facing, &occluders.patches).unwrap();
    animated.render(&camera).unwrap();
    animated.update_vertices(&vertices).unwrap();
    animated.set_occluders(&spheres, &occluders.facing, &occluders.patches).unwrap();
    let stats = animated.render(&camera).unwrap();
    assert_eq!(stats.passes[0].name, PassId::VertexUpdate);
    let names: Vec<_> = animated.render(&camera).unwrap().passes.into_iter().map(|p| p.name).collect();
    assert!(!names.contains(&PassId::VertexUpdate), "an update is copied once, not every frame");

    // Reference: the deformed scene uploaded from scratch.
    let mut deformed = scene.clone();
    let mut next = 0;
    for object in &mut deformed.objects {
        for (p, n) in object.positions.iter_mut().zip(object.normals.iter_mut()) {
            *p = Vec3::from(vertices[next].position);
            *n = Vec3::from(vertices[next].normal);
            next += 1;
        }
    }
    let mut fresh = Renderer::new(&device, &deformed, 96, 72, &params).unwrap();
    fresh.set_occluders(&spheres, &occluders.facing, &occluders.patches).unwrap();
    fresh.render(&camera).unwrap();

    let depth_a = animated.read_nd_layer(NdLayer::Front).unwrap().depth;
    let depth_b = fresh.read_nd_layer(NdLayer::Front).unwrap().depth;
    assert_eq!(depth_a, depth_b, "front layer differs");
    let rest = Renderer::new(&device, &scene, 96, 72, &params).map(|mut r| {
        r.render(&camera).unwrap();
        r.read_nd_layer(NdLayer::Front).unwrap().depth
    });
    assert_ne!(rest.unwrap(), depth_a, "the deformation did not change the frame");
    assert_eq!(animated.read_ao_distant().unwrap(), fresh.read_ao_distant().unwrap(), "distant AO differs");
    drop((animated, fresh));
    common::assert_validation_clean(&device);
}

#[test]
fn animation_options_are_validated() {
    let scene: Scene = vkao::scene::builtin_scene("sphere").unwrap();
    assert!(Deformation::from_name("melt").is_err());
    let job = |frames, fps| vkao::app::AnimationJob {
        name: "twist".into(),
        deformation: Deformation::from_name("twist").unwrap(),
        time: 0.0,
        frames,
        fps,
    };
    assert!(job(0, 24.0).validate().is_err());
    assert!(job(3, 0.0).validate().is_err());
    assert!(job(3, 24.0).validate().is_ok());
    assert!(!scene.objects.is_empty());
}

/// Spheres read from a file are bound to no vertex: an animated frame keeps them where the file
/// puts them (they used to be dropped, leaving the distant term empty in every animated frame).
#[test]
fn file_spheres_stay_put_in_animated_frames() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("spheres.txt");
    std::fs::write(&file, "0 1 0 0.5\n1.5 0.5 0 0.25\n").unwrap();
    let args = OccluderArgs { spheres_file: Some(file), ..Default::default() };
    let (scene, occluders) = load_scene_with_occluders("sphere-on-plane", &args).unwrap();
    assert_eq!(occluders.count, 2);
    let mut animator =
        Animator::new(&scene, occluders.motions.clone(), Deformation::from_name("twist").unwrap());
    for time in [0.0, 0.5, 1.25] {
        let frame = animator.frame(time).unwrap();
        assert_eq!(frame.spheres, &occluders.spheres[..], "at t = {time}");
    }
}
