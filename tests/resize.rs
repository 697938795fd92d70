//! A renderer resized in place (what the viewer does when its window changes size) keeps its
//! geometry, occluders and parameters: its frames equal those of a renderer made new at that
//! size, and a size it cannot take leaves it as it was.

mod common;

use vkao::params::{AoOverrides, AoParams};
use vkao::renderer::Renderer;
use vkao::scene::camera::Camera;
use vkao::scene::{load_scene_with_occluders, OccluderArgs};

#[test]
fn a_resized_renderer_renders_what_a_new_one_does() {
    if !common::gpu_available() {
        return;
    }
    let device = common::validated_device();
    let (scene, occluders) = load_scene_with_occluders("sphere-on-plane", &OccluderArgs::default()).unwrap();
    let params = AoParams::resolve(&AoOverrides::default(), &scene, &occluders).unwrap();
    let camera = |w, h| Camera::framing(&scene.bounds(), w, h, 45.0).unwrap();
    let frame = |renderer: &mut Renderer, w, h| {
        renderer.render(&camera(w, h)).unwrap();
        let combined = renderer.read_ao_combined().unwrap();
        assert_eq!((combined.width, combined.height), (w, h));
        (combined.pixels, renderer.read_ao_distant().unwrap().pixels, renderer.read_final().unwrap())
    };

    let mut resized = Renderer::new(&device, &scene, 96, 64, &params).unwrap();
    resized.set_occluders(&occluders.spheres, &occluders.facing, &occluders.patches).unwrap();
    let small = frame(&mut resized, 96, 64);
    resized.resize(128, 80).unwrap();
    let grown = frame(&mut resized, 128, 80);

    let mut fresh = Renderer::new(&device, &scene, 128, 80, &params).unwrap();
    fresh.set_occluders(&occluders.spheres, &occluders.facing, &occluders.patches).unwrap();
    let expected = frame(&mut fresh, 128, 80);
    assert!(grown == expected, "the resized renderer's frame differs from a new one's");
    assert!(expected.1.iter().any(|a| *a < 0.9), "the distant term is not trivially open");

    // A size the device cannot take is refused, and the renderer keeps its own.
    let refused = resized.resize(0, 80).unwrap_err().to_string();
    assert!(refused.contains("--size"), "{refused}");
    assert!(frame(&mut resized, 128, 80) == expected, "a refused resize changed the renderer");
    resized.resize(96, 64).unwrap();
    assert!(frame(&mut resized, 96, 64) == small, "back at the first size, the first frame");
    drop((resized, fresh));
    common::assert_validation_clean(&device);
}
