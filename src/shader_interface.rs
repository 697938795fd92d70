//! The host–shader interface: every enum value, size and descriptor binding index that both the
//! Rust code and the GLSL code depend on, defined once, here.
//!
//! `build.rs` compiles this file into itself (`#[path]`) and writes [`GLSL_DEFINES`] as
//! `#define`s into a generated header, `vkao_interface.glsl`, which the shaders include. So a
//! value changed here changes in both languages, and a shader cannot drift from the host.
//! This file must therefore stay self-contained: constants only, no `crate::` paths.

/// Offsets in the sampling-pattern texture (the paper's M×1 pattern).
pub const PATTERN_SIZE: u32 = 256;

/// Levels of the ND-buffer pyramid above the ND-buffer itself (halvings: 2×, 4×, 8×, 16×).
pub const ND_MIP_LEVELS: u32 = 4;

/// `CombineConstants::mode`: how `combine.frag` merges the local and distant terms.
pub const COMBINE_ADD: u32 = 0;
pub const COMBINE_MULTIPLY: u32 = 1;
pub const COMBINE_MAX: u32 = 2;

/// `ImageSpaceConstants::pattern`: how each pixel uses the shared sampling pattern.
/// The paper's: every pixel the same offsets.
pub const PATTERN_FIXED: u32 = 0;
/// Rotated and radially shifted per pixel by interleaved gradient noise.
pub const PATTERN_ROTATED: u32 = 1;
/// Rotated and radially shifted by a 4×4 ordered (Bayer) index: 16 patterns per 4×4 block.
pub const PATTERN_INTERLEAVED: u32 = 2;

/// `ImageSpaceConstants::sample_spheres`: how a sample's stand-in sphere is sized.
/// Its area as seen from the receiver; skipped when the receiver falls inside it.
pub const SAMPLE_SPHERES_AREA: u32 = 0;
/// The same, bounded so it occludes what a disc of that area occludes (never contains P).
pub const SAMPLE_SPHERES_DISC: u32 = 1;

/// `GtaoConstants::thickness`: how far behind its front point a tap is solid.
/// To its back point (the ND-buffer's second layer).
pub const GTAO_THICKNESS_LAYERS: u32 = 0;
/// Infinitely (classic GTAO).
pub const GTAO_THICKNESS_NONE: u32 = 1;

/// `DistantConstants::accumulate`: what the distant accumulator holds.
/// Occlusion, summed (the paper's additive blending).
pub const DISTANT_ACCUMULATE_OCCLUSION: u32 = 0;
/// Optical depth −log(1 − o), summed: accessibilities multiply.
pub const DISTANT_ACCUMULATE_OPTICAL_DEPTH: u32 = 1;

/// Set 0 of every pass: the frame uniforms.
pub const SET_FRAME: u32 = 0;
/// Set 1: the pass's own inputs.
pub const SET_PASS: u32 = 1;
pub const BINDING_FRAME_UNIFORMS: u32 = 0;

/// Set 1 of the image-space pass and its fetch-only probe.
pub const BINDING_IMAGE_SPACE_ND_LAYERS: u32 = 0;
pub const BINDING_IMAGE_SPACE_PATTERN: u32 = 1;

/// Set 1 of the GTAO pass (the pyramid's levels 1..4 follow the ND-buffer).
pub const BINDING_GTAO_ND_LAYERS: u32 = 0;
pub const BINDING_GTAO_ND_MIP1: u32 = 1;

/// Set 1 of the image-space pass: the pyramid's levels 1..4 after the pattern.
pub const BINDING_IMAGE_SPACE_ND_MIP1: u32 = 2;

/// Set 1 of the nd_mips pass: the level below the one written.
pub const BINDING_ND_MIPS_SOURCE: u32 = 0;

/// Set 1 of the denoise pass (one set per direction: the source differs).
pub const BINDING_DENOISE_ND_LAYERS: u32 = 0;
pub const BINDING_DENOISE_SOURCE: u32 = 1;

/// Set 1 of the distant pass (scatter and gather).
pub const BINDING_DISTANT_ND_LAYERS: u32 = 0;
pub const BINDING_DISTANT_SPHERES: u32 = 1;

/// Set 1 of the combine pass.
pub const BINDING_COMBINE_ND_LAYERS: u32 = 0;
pub const BINDING_COMBINE_AO_LOCAL: u32 = 1;
pub const BINDING_COMBINE_AO_DISTANT: u32 = 2;
pub const BINDING_COMBINE_ALBEDO: u32 = 3;

/// Every constant above, as the generated header names it (`VKAO_` + the Rust name).
pub const GLSL_DEFINES: &[(&str, u32)] = &[
    ("VKAO_PATTERN_SIZE", PATTERN_SIZE),
    ("VKAO_ND_MIP_LEVELS", ND_MIP_LEVELS),
    ("VKAO_COMBINE_ADD", COMBINE_ADD),
    ("VKAO_COMBINE_MULTIPLY", COMBINE_MULTIPLY),
    ("VKAO_COMBINE_MAX", COMBINE_MAX),
    ("VKAO_PATTERN_FIXED", PATTERN_FIXED),
    ("VKAO_PATTERN_ROTATED", PATTERN_ROTATED),
    ("VKAO_PATTERN_INTERLEAVED", PATTERN_INTERLEAVED),
    ("VKAO_SAMPLE_SPHERES_AREA", SAMPLE_SPHERES_AREA),
    ("VKAO_SAMPLE_SPHERES_DISC", SAMPLE_SPHERES_DISC),
    ("VKAO_GTAO_THICKNESS_LAYERS", GTAO_THICKNESS_LAYERS),
    ("VKAO_GTAO_THICKNESS_NONE", GTAO_THICKNESS_NONE),
    ("VKAO_DISTANT_ACCUMULATE_OCCLUSION", DISTANT_ACCUMULATE_OCCLUSION),
    ("VKAO_DISTANT_ACCUMULATE_OPTICAL_DEPTH", DISTANT_ACCUMULATE_OPTICAL_DEPTH),
    ("VKAO_SET_FRAME", SET_FRAME),
    ("VKAO_SET_PASS", SET_PASS),
    ("VKAO_BINDING_FRAME_UNIFORMS", BINDING_FRAME_UNIFORMS),
    ("VKAO_BINDING_IMAGE_SPACE_ND_LAYERS", BINDING_IMAGE_SPACE_ND_LAYERS),
    ("VKAO_BINDING_IMAGE_SPACE_PATTERN", BINDING_IMAGE_SPACE_PATTERN),
    ("VKAO_BINDING_GTAO_ND_LAYERS", BINDING_GTAO_ND_LAYERS),
    ("VKAO_BINDING_GTAO_ND_MIP1", BINDING_GTAO_ND_MIP1),
    ("VKAO_BINDING_IMAGE_SPACE_ND_MIP1", BINDING_IMAGE_SPACE_ND_MIP1),
    ("VKAO_BINDING_ND_MIPS_SOURCE", BINDING_ND_MIPS_SOURCE),
    ("VKAO_BINDING_DENOISE_ND_LAYERS", BINDING_DENOISE_ND_LAYERS),
    ("VKAO_BINDING_DENOISE_SOURCE", BINDING_DENOISE_SOURCE),
    ("VKAO_BINDING_DISTANT_ND_LAYERS", BINDING_DISTANT_ND_LAYERS),
    ("VKAO_BINDING_DISTANT_SPHERES", BINDING_DISTANT_SPHERES),
    ("VKAO_BINDING_COMBINE_ND_LAYERS", BINDING_COMBINE_ND_LAYERS),
    ("VKAO_BINDING_COMBINE_AO_LOCAL", BINDING_COMBINE_AO_LOCAL),
    ("VKAO_BINDING_COMBINE_AO_DISTANT", BINDING_COMBINE_AO_DISTANT),
    ("VKAO_BINDING_COMBINE_ALBEDO", BINDING_COMBINE_ALBEDO),
];

/// File name of the generated header (resolved by `build.rs`'s include callback).
pub const GLSL_HEADER_NAME: &str = "vkao_interface.glsl";

/// The generated header's text.
pub fn glsl_header() -> String {
    let mut text = String::from(
        "// @generated by build.rs from src/shader_interface.rs. Do not edit.\n\
         #ifndef VKAO_INTERFACE_GLSL\n#define VKAO_INTERFACE_GLSL\n",
    );
    for (name, value) in GLSL_DEFINES {
        text.push_str(&format!("#define {name} {value}u\n"));
    }
    text.push_str("#endif\n");
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The header the shaders were compiled with (written by build.rs).
    const COMPILED_HEADER: &str = include_str!(concat!(env!("OUT_DIR"), "/vkao_interface.glsl"));

    fn defines(header: &str) -> Vec<(String, u32)> {
        header
            .lines()
            .filter_map(|line| line.strip_prefix("#define "))
            .filter_map(|rest| {
                let (name, value) = rest.split_once(' ')?;
                Some((name.to_string(), value.trim().strip_suffix('u')?.parse().ok()?))
            })
            .collect()
    }

    #[test]
    fn compiled_header_defines_every_constant_with_its_rust_value() {
        let expected: Vec<(String, u32)> = GLSL_DEFINES.iter().map(|(n, v)| (n.to_string(), *v)).collect();
        assert_eq!(defines(COMPILED_HEADER), expected);
        assert_eq!(COMPILED_HEADER, glsl_header());
    }

    #[test]
    fn constants_the_rust_side_reads_are_the_ones_in_the_table() {
        let lookup = |name: &str| GLSL_DEFINES.iter().find(|(n, _)| *n == name).map(|(_, v)| *v);
        assert_eq!(lookup("VKAO_COMBINE_MAX"), Some(COMBINE_MAX));
        assert_eq!(lookup("VKAO_BINDING_COMBINE_ALBEDO"), Some(BINDING_COMBINE_ALBEDO));
        assert_eq!(lookup("VKAO_PATTERN_SIZE"), Some(PATTERN_SIZE));
        // Values a shader switches on must be distinct, or two modes would take one branch.
        for group in [
            &[COMBINE_ADD, COMBINE_MULTIPLY, COMBINE_MAX][..],
            &[DISTANT_ACCUMULATE_OCCLUSION, DISTANT_ACCUMULATE_OPTICAL_DEPTH],
            &[PATTERN_FIXED, PATTERN_ROTATED, PATTERN_INTERLEAVED],
            &[SAMPLE_SPHERES_AREA, SAMPLE_SPHERES_DISC],
            &[GTAO_THICKNESS_LAYERS, GTAO_THICKNESS_NONE],
            &[
                BINDING_COMBINE_ND_LAYERS,
                BINDING_COMBINE_AO_LOCAL,
                BINDING_COMBINE_AO_DISTANT,
                BINDING_COMBINE_ALBEDO,
            ],
            &[BINDING_DISTANT_ND_LAYERS, BINDING_DISTANT_SPHERES],
            &[BINDING_IMAGE_SPACE_ND_LAYERS, BINDING_IMAGE_SPACE_PATTERN],
            &[BINDING_DENOISE_ND_LAYERS, BINDING_DENOISE_SOURCE],
        ] {
            let mut sorted = group.to_vec();
            sorted.sort();
            sorted.dedup();
            assert_eq!(sorted.len(), group.len(), "duplicate values in {group:?}");
        }
    }
}
