//! Pins the default scene's outputs bit for bit: a refactor that is meant to change no
//! behaviour must leave every pixel of every output image exactly as it was.
//!
//! The pinned digests are those of Mesa's lavapipe (llvmpipe), the device CI runs on; other
//! devices rasterise and round differently, so there the digests are printed, not compared.
//! The AO outputs of the distant term are the exception: its 32-bit float accumulator sums
//! inverse square roots whose last bits follow the CPU's vector instructions under llvmpipe
//! (AVX2 and AVX-512 machines differ by ~1e-7), and the union's bitmask turns such a
//! difference at a cone's edge into one direction (1/128) at a pixel. Those outputs are pinned
//! by their 8×6 block means instead (to 1e-4: a handful of flipped bits per block), which a
//! change of behaviour moves by far more.
//! To re-pin after an intended change of behaviour, run this test with `VKAO_PRINT_DIGESTS=1`
//! and paste the printed table.

mod common;

use std::path::Path;
use std::process::Command;

use vkao::output::images::read_exr;

/// The binary under test; `VKAO_BIN` points the test at another build (an older revision, say,
/// to compare against its digests).
fn vkao_bin() -> std::path::PathBuf {
    std::env::var_os("VKAO_BIN").map_or_else(|| env!("CARGO_BIN_EXE_vkao").into(), Into::into)
}
const MANIFEST_DIR: &str = env!("CARGO_MANIFEST_DIR");

/// (file, FNV-1a 64 digest of its decoded pixels) of `vkao render --size 256x192` on llvmpipe.
const PINNED: &[(&str, u64)] = &[
    ("ao_local.exr", 0x63401e09b5084fb9),
    ("nd_front_depth.exr", 0x8dafe96a433fff53),
    ("nd_back_depth.exr", 0x0f6a57bc8507ca0e),
    ("albedo.png", 0xc6112871af063d06),
    ("nd_front_normal.png", 0xa62899da2ffd9464),
    ("mask.png", 0x82e297339d4d3d79),
];

/// The same with the first version's choices (`--local paper --pattern fixed --denoise off
/// --falloff off --distant-near-band 0 --distant-accumulation multiply --surfels off
/// --distant-resolution full --guard-band 0 --sphere-skin 0`): the paper's
/// image-space term, pinned since the first version (these digests predate the per-pixel
/// pattern and the denoise pass).
const PINNED_PAPER: &[(&str, u64)] =
    &[("ao_local.exr", 0xc0753db33469cb9a), ("ao_local_raw.exr", 0xc0753db33469cb9a)];

/// Files pinned by block means (see the module docs).
const MEAN_PINNED_FILES: [&str; 3] = ["ao.exr", "ao_distant.exr", "final.png"];
const PINNED_MEANS: [&[f32]; 3] = [
    &[
        1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.9914789,
        0.8236307, 0.8561909, 0.98895264, 1.0, 1.0, 0.99986744, 0.983377, 0.7871381, 0.57112, 0.6675157,
        0.6796201, 0.973073, 1.0, 0.999774, 0.9902067, 0.9155532, 0.92986774, 0.93245745, 0.9318905,
        0.9946861, 1.0, 1.0, 1.0, 1.0, 0.99773884, 0.9936886, 0.99568367, 1.0, 1.0,
    ],
    &[
        1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.99287623,
        0.86028063, 0.856267, 0.98896515, 1.0, 1.0, 0.99987024, 0.98366797, 0.80528396, 0.61553144, 0.687735,
        0.7248908, 0.9731717, 1.0, 0.9997812, 0.9902913, 0.9376355, 0.93436795, 0.9332933, 0.93495697,
        0.9947038, 1.0, 1.0, 1.0, 1.0, 0.9977661, 0.99380386, 0.9957867, 1.0, 1.0,
    ],
    &[
        0.020915033,
        0.020915033,
        0.020915033,
        0.020915033,
        0.020915033,
        0.020915033,
        0.020915033,
        0.020915033,
        0.020915033,
        0.020915033,
        0.020915033,
        0.020915033,
        0.020915033,
        0.020915033,
        0.020915033,
        0.020915033,
        0.020915033,
        0.020915033,
        0.05595384,
        0.30151656,
        0.31697944,
        0.057615913,
        0.020915033,
        0.020915033,
        0.030822355,
        0.3454925,
        0.6496477,
        0.65909415,
        0.7238932,
        0.6260774,
        0.35143867,
        0.020915033,
        0.044866983,
        0.31728962,
        0.618473,
        0.84589463,
        0.8524446,
        0.80602664,
        0.07926369,
        0.020915033,
        0.020915033,
        0.020915033,
        0.020915033,
        0.12367749,
        0.43888378,
        0.38975057,
        0.020915033,
        0.020915033,
    ],
];
const PINNED_PAPER_MEANS: [&[f32]; 3] = [
    &[
        1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.992013,
        0.87727267, 0.9175334, 0.9973383, 1.0, 1.0, 0.9998174, 0.9774389, 0.83895946, 0.67873955, 0.71752703,
        0.8070833, 0.9667473, 1.0, 0.9995818, 0.9845629, 0.9309677, 0.91647863, 0.9128196, 0.9169724,
        0.99265575, 1.0, 1.0, 1.0, 1.0, 0.9975357, 0.9915838, 0.9936147, 1.0, 1.0,
    ],
    &[
        1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.9949869,
        0.9366446, 0.919872, 0.99735135, 1.0, 1.0, 0.99981993, 0.97850883, 0.88218474, 0.7980675, 0.7572159,
        0.92296535, 0.9668421, 1.0, 0.99958754, 0.9848428, 0.95228016, 0.918522, 0.91407984, 0.91842586,
        0.99267375, 1.0, 1.0, 1.0, 1.0, 0.99756753, 0.9917037, 0.99371964, 1.0, 1.0,
    ],
    &[
        0.020915033,
        0.020915033,
        0.020915033,
        0.020915033,
        0.020915033,
        0.020915033,
        0.020915033,
        0.020915033,
        0.020915033,
        0.020915033,
        0.020915033,
        0.020915033,
        0.020915033,
        0.020915033,
        0.020915033,
        0.020915033,
        0.020915033,
        0.020915033,
        0.056164473,
        0.31637818,
        0.3417905,
        0.059463084,
        0.020915033,
        0.020915033,
        0.03078406,
        0.34417254,
        0.6645425,
        0.6911433,
        0.74022543,
        0.65934056,
        0.35001916,
        0.020915033,
        0.044781454,
        0.31597605,
        0.6226154,
        0.8431092,
        0.8480571,
        0.8026769,
        0.07880157,
        0.020915033,
        0.020915033,
        0.020915033,
        0.020915033,
        0.12367749,
        0.4381153,
        0.3891289,
        0.020915033,
        0.020915033,
    ],
];

fn fnv1a(bytes: impl IntoIterator<Item = u8>) -> u64 {
    bytes
        .into_iter()
        .fold(0xcbf2_9ce4_8422_2325u64, |hash, byte| (hash ^ byte as u64).wrapping_mul(0x0100_0000_01b3))
}

/// Digest of the pixels (not the container bytes, which an encoder update may change).
fn pixel_digest(path: &Path) -> u64 {
    if path.extension().is_some_and(|e| e == "exr") {
        let image = read_exr(path).expect("read exr");
        fnv1a(image.pixels.iter().flat_map(|p| p.to_bits().to_le_bytes()))
    } else {
        let image = image::open(path).expect("read png");
        fnv1a(image.as_bytes().iter().copied())
    }
}

/// Mean of each of 8×6 blocks of an image (an EXR's channel, or a PNG's RGB mean in [0, 1]),
/// row by row.
fn block_means(path: &Path) -> Vec<f32> {
    let image = if path.extension().is_some_and(|e| e == "exr") {
        read_exr(path).expect("read exr")
    } else {
        let rgb = image::open(path).expect("read png").to_rgb8();
        let pixels =
            rgb.pixels().map(|p| (p[0] as f32 + p[1] as f32 + p[2] as f32) / (3.0 * 255.0)).collect();
        vkao::float_image::FloatImage::new(rgb.width(), rgb.height(), pixels)
    };
    let (bw, bh) = (image.width / 8, image.height / 6);
    let mut means = Vec::new();
    for by in 0..6 {
        for bx in 0..8 {
            let mut sum = 0.0f64;
            for y in by * bh..(by + 1) * bh {
                for x in bx * bw..(bx + 1) * bw {
                    sum += image.at(x, y) as f64;
                }
            }
            means.push((sum / (bw * bh) as f64) as f32);
        }
    }
    means
}

/// `vkao render --size 256x192` of the default scene with `extra` arguments, into a temporary
/// folder.
fn render(extra: &[&str]) -> tempfile::TempDir {
    let out = tempfile::tempdir().expect("temp dir");
    let output = Command::new(vkao_bin())
        .args(["render", "--validation", "--size", "256x192", "--out"])
        .arg(out.path())
        .args(extra)
        .current_dir(MANIFEST_DIR)
        .output()
        .expect("run vkao");
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    out
}

fn check_pinned(extra: &[&str], pinned: &[(&str, u64)], means: &[&[f32]; 3], on_lavapipe: bool) {
    let out = render(extra);

    let digests: Vec<(&str, u64)> =
        pinned.iter().map(|(name, _)| (*name, pixel_digest(&out.path().join(name)))).collect();
    let measured: Vec<Vec<f32>> =
        MEAN_PINNED_FILES.iter().map(|name| block_means(&out.path().join(name))).collect();
    if std::env::var_os("VKAO_PRINT_DIGESTS").is_some() || !on_lavapipe {
        println!("{extra:?}:");
        for (name, digest) in &digests {
            println!("    ({name:?}, {digest:#018x}),");
        }
        for (name, values) in MEAN_PINNED_FILES.iter().zip(&measured) {
            println!("    {name} block means: &{values:?},");
        }
    }
    if !on_lavapipe {
        println!("not llvmpipe: digests printed, not compared");
        return;
    }
    let mut changed: Vec<String> = digests
        .iter()
        .zip(pinned)
        .filter(|((_, got), (_, want))| got != want)
        .map(|((name, got), (_, want))| format!("{name}: {got:#018x}, pinned {want:#018x}"))
        .collect();
    for ((name, got), want) in MEAN_PINNED_FILES.iter().zip(&measured).zip(means) {
        assert_eq!(got.len(), want.len(), "{name}: block count");
        let worst = got.iter().zip(*want).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
        if worst > 1e-4 {
            changed.push(format!("{name}: block means moved by up to {worst:e}"));
        }
    }
    assert!(changed.is_empty(), "default-scene outputs {extra:?} changed:\n{}", changed.join("\n"));
}

#[test]
fn default_scene_outputs_are_pinned() {
    if !common::gpu_available() {
        return;
    }
    let on_lavapipe = common::validated_device().info.name.contains("llvmpipe");
    check_pinned(&[], PINNED, &PINNED_MEANS, on_lavapipe);
    let first_version = [
        "--local",
        "paper",
        "--pattern",
        "fixed",
        "--denoise",
        "off",
        "--falloff",
        "off",
        "--distant-near-band",
        "0",
        "--distant-accumulation",
        "multiply",
        "--surfels",
        "off",
        "--distant-resolution",
        "full",
        "--guard-band",
        "0",
        "--sphere-skin",
        "0",
    ];
    check_pinned(&first_version, PINNED_PAPER, &PINNED_PAPER_MEANS, on_lavapipe);
}

/// `ao_local_raw.exr` of the two local terms with the ND-buffer pyramid on (`--nd-mips on`),
/// where far taps fetch coarser mip levels by a per-pixel lod: pinned like the outputs above,
/// so a change of which level or texel a tap reads shows.
const PINNED_PYRAMID: [(&str, u64); 2] = [("gtao", 0x1e9ebd215aa9bc59), ("paper", 0x5c0adfd30b657a5e)];

#[test]
fn local_terms_reading_the_pyramid_are_pinned() {
    if !common::gpu_available() {
        return;
    }
    let on_lavapipe = common::validated_device().info.name.contains("llvmpipe");
    let mut changed = Vec::new();
    for (local, pinned) in PINNED_PYRAMID {
        let out = render(&["--nd-mips", "on", "--local", local, "--passes", "local"]);
        let digest = pixel_digest(&out.path().join("ao_local_raw.exr"));
        if std::env::var_os("VKAO_PRINT_DIGESTS").is_some() || !on_lavapipe {
            println!("pyramid {local}: {digest:#018x}");
        }
        if on_lavapipe && digest != pinned {
            changed.push(format!("{local}: {digest:#018x}, pinned {pinned:#018x}"));
        }
    }
    assert!(changed.is_empty(), "local terms with the pyramid changed:\n{}", changed.join("\n"));
}
