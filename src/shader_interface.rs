//! The host–shader interface: every enum value, size and descriptor binding index that both the
//! Rust code and the GLSL code depend on, defined once, here.
//!
//! `build.rs` compiles this file into itself (`#[path]`) and writes [`GLSL_DEFINES`] as
//! `#define`s into a generated header, `vkao_interface.glsl`, which the shaders include. So a
//! value changed here changes in both languages, and a shader cannot drift from the host.
//! This file must therefore stay self-contained: constants only, no `crate::` paths.

/// Defines each constant once, and the table of all of them that build.rs turns into
/// `#define VKAO_<NAME> <value>u` lines: a constant cannot exist on one side only.
macro_rules! shader_constants {
    ($($(#[$doc:meta])* $name:ident = $value:expr;)*) => {
        $($(#[$doc])* pub const $name: u32 = $value;)*

        /// Every constant above, as the generated header names it (`VKAO_` + the Rust name).
        pub const GLSL_DEFINES: &[(&str, u32)] = &[$((concat!("VKAO_", stringify!($name)), $name)),*];
    };
}

shader_constants! {
    /// Offsets in the sampling-pattern texture (the paper's M×1 pattern).
    PATTERN_SIZE = 256;

    /// Levels of the ND-buffer pyramid above the ND-buffer itself (halvings: 2×, 4×, 8×, 16×).
    ND_MIP_LEVELS = 4;

    /// `CombineConstants::mode`: how `combine.frag` merges the local and distant terms.
    COMBINE_ADD = 0;
    COMBINE_MULTIPLY = 1;
    COMBINE_MAX = 2;
    /// The union of occluders of both terms (one bitmask; `ao_distant` holds it).
    COMBINE_UNION = 3;

    /// `ImageSpaceConstants::pattern`: how each pixel uses the shared sampling pattern.
    /// The paper's: every pixel the same offsets.
    PATTERN_FIXED = 0;
    /// Rotated and radially shifted per pixel by interleaved gradient noise.
    PATTERN_ROTATED = 1;
    /// Rotated and radially shifted by a 4×4 ordered (Bayer) index: 16 patterns per 4×4 block.
    PATTERN_INTERLEAVED = 2;

    /// `ImageSpaceConstants::sample_spheres`: how a sample's stand-in sphere is sized.
    /// Its area as seen from the receiver; skipped when the receiver falls inside it.
    SAMPLE_SPHERES_AREA = 0;
    /// The same, bounded so it occludes what a disc of that area occludes (never contains P).
    SAMPLE_SPHERES_DISC = 1;

    /// Taps per side of a GTAO slice (`slices` comes from the tap budget, `gtao_slices`).
    GTAO_STEPS = 6;
    /// Most slices per GTAO pixel: the tap budget's (`max_samples` ≤ 256) over 2·GTAO_STEPS; sizes
    /// the shader's per-slice arrays.
    GTAO_MAX_SLICES = 21;

    /// `GtaoVariant::thickness` (specialisation constant 1 of gtao.frag): how far behind its
    /// front point a tap is solid.
    /// To its back point (the ND-buffer's second layer).
    GTAO_THICKNESS_LAYERS = 0;
    /// Infinitely (classic GTAO).
    GTAO_THICKNESS_NONE = 1;
    /// To its back point where the tap is thin and narrow on screen (a pole), else infinitely.
    GTAO_THICKNESS_NARROW = 2;

    /// `DistantConstants::accumulate`: what the distant accumulator holds.
    /// Occlusion, summed (the paper's additive blending).
    DISTANT_ACCUMULATE_OCCLUSION = 0;
    /// Optical depth −log(1 − o), summed: accessibilities multiply.
    DISTANT_ACCUMULATE_OPTICAL_DEPTH = 1;

    /// Union of occluders (`--distant-accumulation bitmask`): the accumulator is a per-pixel
    /// visibility bitmask of MASK_RINGS × MASK_SECTORS directions, merged with a logic OR.
    DISTANT_ACCUMULATE_BITMASK = 2;
    /// `DistantConstants::billboard_bounds`: what a billboard's depth bounds, so that the early
    /// depth test drops receivers its occluder cannot reach before they are shaded.
    /// Every occluder at the far side of its sphere of influence (one draw).
    BILLBOARD_BOUNDS_FAR_SIDE = 0;
    /// Reduced resolution, the first of two draws: a surfel whose front faces the eye at its
    /// plane (receivers in front of it pass), every other occluder at its far side; surfels
    /// facing away draw nothing.
    BILLBOARD_BOUNDS_NEARER = 1;
    /// The second draw: only the surfels facing away from the eye, at their plane (receivers
    /// beyond it pass, the depth test reversed).
    BILLBOARD_BOUNDS_BEYOND = 2;

    /// Rings of the bitmask's direction set (cosine-weighted elevation strata).
    MASK_RINGS = 8;
    /// Sectors per ring (azimuth strata); two rings per 32-bit word.
    MASK_SECTORS = 16;

    /// A surfel patch's `cell.y`: its 4 × 4 occupancy mask (all quarters set: the whole
    /// rectangle counts), and above it the flag of a patch that blocks from both sides.
    SURFEL_FULL_OCCUPANCY = 0xffff;
    SURFEL_TWO_SIDED = 0x1_0000;
    /// And the flag of a flat patch (its triangles all face one way), whose reach is at least
    /// the levels' hand-over (`surfel_reach_radius` in glsl/include/distant_occlusion.glsl).
    SURFEL_FLAT = 0x2_0000;

    /// The surfel levels' hand-over floor (`SURFEL_HANDOVER_FLOOR` in scene/occluders.rs), as
    /// f32 bits: a coarser level starts no nearer than this fraction of a full finer cell's
    /// reach, and a partly covered cell's patch reaches at least that far.
    SURFEL_HANDOVER_FLOOR_BITS = 0x3f40_0000; // 0.75

    /// Set 0 of every pass: the frame uniforms.
    SET_FRAME = 0;
    /// Set 1: the pass's own inputs.
    SET_PASS = 1;
    BINDING_FRAME_UNIFORMS = 0;

    /// Set 1 of the image-space pass and its fetch-only probe.
    BINDING_IMAGE_SPACE_ND_LAYERS = 0;
    BINDING_IMAGE_SPACE_PATTERN = 1;

    /// Set 1 of the GTAO pass: the ND-buffer's level 0, and all its levels (the pyramid).
    BINDING_GTAO_ND_LAYERS = 0;
    BINDING_GTAO_ND_PYRAMID = 1;
    /// The peeled pair of layers' depths (`--gtao-peel on`, level 0).
    BINDING_GTAO_ND_PEEL = 2;

    /// Set 1 of the peeled ND layers: the depth their fragments must lie behind.
    BINDING_ND_PEEL_DEPTH = 0;

    /// Set 1 of the image-space pass: the ND-buffer's levels (the pyramid) after the pattern.
    BINDING_IMAGE_SPACE_ND_PYRAMID = 2;

    /// Set 1 of the nd_mips pass: the level below the one written.
    BINDING_ND_MIPS_SOURCE = 0;

    /// Set 1 of the denoise pass (one set per direction: the source differs).
    BINDING_DENOISE_ND_LAYERS = 0;
    BINDING_DENOISE_SOURCE = 1;

    /// Set 1 of the distant pass (scatter and gather).
    BINDING_DISTANT_ND_LAYERS = 0;
    BINDING_DISTANT_SPHERES = 1;
    /// Per sphere: a surfel's unit normal (xyz), zero for a sphere.
    BINDING_DISTANT_FACING = 2;
    /// Per sphere: a surfel's patch rectangle (offset xy, half sizes zw), zero for a sphere.
    BINDING_DISTANT_PATCHES = 3;

    /// Set 1 of the distant pass's resolve (bitmask → occlusion).
    BINDING_DISTANT_RESOLVE_MASK = 0;

    /// Set 1 of the distant term's upsample (`--distant-resolution half|quarter`).
    BINDING_DISTANT_UPSAMPLE_ND_LAYERS = 0;
    BINDING_DISTANT_UPSAMPLE_SOURCE = 1;

    /// Set 1 of the combine pass.
    BINDING_COMBINE_ND_LAYERS = 0;
    BINDING_COMBINE_AO_LOCAL = 1;
    BINDING_COMBINE_AO_DISTANT = 2;
    BINDING_COMBINE_ALBEDO = 3;

    /// Set 1 of the viewer's display pass: the targets it can show, and the panel's text.
    BINDING_DISPLAY_ND_LAYERS = 0;
    BINDING_DISPLAY_AO_LOCAL = 1;
    BINDING_DISPLAY_AO_LOCAL_RAW = 2;
    BINDING_DISPLAY_AO_DISTANT = 3;
    BINDING_DISPLAY_AO_COMBINED = 4;
    BINDING_DISPLAY_FINAL = 5;
    BINDING_DISPLAY_FONT = 6;
    BINDING_DISPLAY_TEXT = 7;

    /// `DisplayConstants::view`: which buffer the viewer shows.
    VIEW_FINAL = 0;
    VIEW_AO = 1;
    VIEW_AO_LOCAL = 2;
    VIEW_AO_LOCAL_RAW = 3;
    VIEW_AO_DISTANT = 4;
    VIEW_NORMALS = 5;
    VIEW_DEPTH = 6;
    /// Depth of the ND-buffer's second layer (nearest back faces).
    VIEW_BACK_DEPTH = 7;
}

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
            &[COMBINE_ADD, COMBINE_MULTIPLY, COMBINE_MAX, COMBINE_UNION][..],
            &[DISTANT_ACCUMULATE_OCCLUSION, DISTANT_ACCUMULATE_OPTICAL_DEPTH, DISTANT_ACCUMULATE_BITMASK],
            &[PATTERN_FIXED, PATTERN_ROTATED, PATTERN_INTERLEAVED],
            &[SAMPLE_SPHERES_AREA, SAMPLE_SPHERES_DISC],
            &[GTAO_THICKNESS_LAYERS, GTAO_THICKNESS_NONE, GTAO_THICKNESS_NARROW],
            &[
                BINDING_COMBINE_ND_LAYERS,
                BINDING_COMBINE_AO_LOCAL,
                BINDING_COMBINE_AO_DISTANT,
                BINDING_COMBINE_ALBEDO,
            ],
            &[
                BINDING_DISTANT_ND_LAYERS,
                BINDING_DISTANT_SPHERES,
                BINDING_DISTANT_FACING,
                BINDING_DISTANT_PATCHES,
            ],
            &[BINDING_IMAGE_SPACE_ND_LAYERS, BINDING_IMAGE_SPACE_PATTERN],
            &[BINDING_DENOISE_ND_LAYERS, BINDING_DENOISE_SOURCE],
            &[
                BINDING_DISPLAY_ND_LAYERS,
                BINDING_DISPLAY_AO_LOCAL,
                BINDING_DISPLAY_AO_LOCAL_RAW,
                BINDING_DISPLAY_AO_DISTANT,
                BINDING_DISPLAY_AO_COMBINED,
                BINDING_DISPLAY_FINAL,
                BINDING_DISPLAY_FONT,
                BINDING_DISPLAY_TEXT,
            ],
            &[
                VIEW_FINAL,
                VIEW_AO,
                VIEW_AO_LOCAL,
                VIEW_AO_LOCAL_RAW,
                VIEW_AO_DISTANT,
                VIEW_NORMALS,
                VIEW_DEPTH,
                VIEW_BACK_DEPTH,
            ],
        ] {
            let mut sorted = group.to_vec();
            sorted.sort();
            sorted.dedup();
            assert_eq!(sorted.len(), group.len(), "duplicate values in {group:?}");
        }
    }
}
