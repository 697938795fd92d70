//! The ND-buffer pyramid (`--nd-mips on`) against a CPU reduction of the same ND-buffer: each
//! texel of level k must be exactly the texel of level k−1 that the rule picks (the rotated-grid
//! child, or the first covered child when that one is background).

mod common;

use glam::Vec3;
use vkao::gpu::barrier::Use;
use vkao::gpu::readback::{read_image, read_image_level};
use vkao::params::AoParams;
use vkao::renderer::Renderer;
use vkao::scene::builtin_scene;
use vkao::scene::camera::Camera;

type Texel = [u32; 4];

fn texels(bytes: &[u8]) -> Vec<Texel> {
    bytemuck::cast_slice::<u8, u32>(bytes).chunks_exact(4).map(|t| [t[0], t[1], t[2], t[3]]).collect()
}

/// The rule of `glsl/nd_mips.frag`, on the CPU.
fn reduce(below: &[Texel], (w, h): (u32, u32), (lw, lh): (u32, u32)) -> Vec<Texel> {
    let at = |x: u32, y: u32| below[(y.min(h - 1) * w + x.min(w - 1)) as usize];
    let mut level = Vec::with_capacity((lw * lh) as usize);
    for y in 0..lh {
        for x in 0..lw {
            let mut texel = at(2 * x + (y & 1), 2 * y + (x & 1));
            for k in 0..4 {
                if texel[0] != 0 {
                    break;
                }
                texel = at(2 * x + (k & 1), 2 * y + (k >> 1));
            }
            level.push(texel);
        }
    }
    level
}

#[test]
fn pyramid_matches_a_cpu_reduction() {
    if !common::gpu_available() {
        return;
    }
    let device = common::validated_device();
    let scene = builtin_scene("default").unwrap();
    // An odd size, so the last row and column of each level clamp.
    let (w, h) = (203, 151);
    let camera =
        Camera::look_at(Vec3::new(6.0, 5.0, 8.0), Vec3::ZERO, Vec3::Y, 45.0, 0.1, 60.0, w, h).unwrap();
    let params = AoParams { nd_mips: true, ..AoParams::defaults_for(&scene) };
    let mut renderer = Renderer::new(&device, &scene, w, h, &params).unwrap();
    let stats = renderer.render(&camera).unwrap();
    assert!(stats.passes.iter().any(|p| p.name == vkao::PassId::NdMips), "the nd_mips pass ran");
    let targets = renderer.targets();
    let mut below = texels(&read_image(&device, &targets.nd_layers, Use::FRAGMENT_SAMPLED).unwrap());
    // The pyramid covers the whole frame, the guard band included (still of odd size).
    let (w, h) = (targets.extent.width, targets.extent.height);
    assert!(w % 2 == 1 && h % 2 == 1 && w > 203, "{w}x{h}");
    let mut size = (w, h);
    let covered = below.iter().filter(|t| t[0] != 0).count();
    assert!(covered > 1000, "the scene covers too little of the frame: {covered}");
    let nd = &targets.nd_layers;
    assert_eq!(nd.levels(), 1 + vkao::shader_interface::ND_MIP_LEVELS);
    for level in 1..nd.levels() {
        let extent = nd.level_extent(level);
        let level_size = (extent.width, extent.height);
        assert_eq!(level_size, ((w >> level).max(1), (h >> level).max(1)), "level {level}");
        let gpu = texels(&read_image_level(&device, nd, level, Use::FRAGMENT_SAMPLED).unwrap());
        let cpu = reduce(&below, size, level_size);
        let differing = gpu.iter().zip(&cpu).filter(|(a, b)| a != b).count();
        assert_eq!(differing, 0, "level {level}: {differing} texels differ from the CPU reduction");
        below = gpu;
        size = level_size;
    }
    drop(renderer);
    common::assert_validation_clean(&device);
}
