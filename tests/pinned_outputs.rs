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
    ("ao_local.exr", 0x9b8a224f866ee1fb),
    ("nd_front_depth.exr", 0xb20fb7d865315d1a),
    ("nd_back_depth.exr", 0x9e2f8b4687ae8396),
    ("albedo.png", 0xc6112871af063d06),
    ("nd_front_normal.png", 0xf57a6515219cf32e),
    ("mask.png", 0x82e297339d4d3d79),
];

/// The same with the first version's choices (`--local paper --pattern fixed --denoise off
/// --falloff off --distant-near-band 0 --distant-accumulation multiply --surfels off
/// --distant-resolution full --guard-band 0`): the paper's
/// image-space term, pinned since the first version (these digests predate the per-pixel
/// pattern and the denoise pass).
const PINNED_PAPER: &[(&str, u64)] =
    &[("ao_local.exr", 0xc0753db33469cb9a), ("ao_local_raw.exr", 0xc0753db33469cb9a)];

/// Files pinned by block means (see the module docs).
const MEAN_PINNED_FILES: [&str; 3] = ["ao.exr", "ao_distant.exr", "final.png"];
const PINNED_MEANS: [&[f32]; 3] = [
    &[
        1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.99110484,
        0.8297851, 0.85663533, 0.9885211, 1.0, 1.0, 0.99992275, 0.98237705, 0.7841319, 0.5697679, 0.6700114,
        0.69999546, 0.9759035, 1.0, 0.9998522, 0.9894433, 0.9149666, 0.9292891, 0.93216896, 0.9380145,
        0.9953437, 1.0, 1.0, 1.0, 1.0, 0.99866533, 0.9952302, 0.995543, 1.0, 1.0,
    ],
    &[
        1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.992175,
        0.859739, 0.8567209, 0.98853326, 1.0, 1.0, 0.9999254, 0.98253757, 0.791701, 0.5923746, 0.6789161,
        0.72097373, 0.97599995, 1.0, 0.9998591, 0.989529, 0.92661595, 0.9319983, 0.93291074, 0.9397466,
        0.9953606, 1.0, 1.0, 1.0, 1.0, 0.9986958, 0.9953508, 0.995653, 1.0, 1.0,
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
        0.055872142,
        0.3039318,
        0.31749004,
        0.057525277,
        0.020915033,
        0.020915033,
        0.030826185,
        0.3452691,
        0.64997065,
        0.6609094,
        0.72500384,
        0.6321985,
        0.35214335,
        0.020915033,
        0.044866983,
        0.3171773,
        0.61877555,
        0.8457376,
        0.85224545,
        0.80727124,
        0.079418145,
        0.020915033,
        0.020915033,
        0.020915033,
        0.020915033,
        0.12404131,
        0.43956164,
        0.38986927,
        0.020915033,
        0.020915033,
    ],
];
const PINNED_PAPER_MEANS: [&[f32]; 3] = [
    &[
        1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.9920144,
        0.87729126, 0.9175806, 0.9973879, 1.0, 1.0, 0.9998174, 0.9774308, 0.8389876, 0.6787996, 0.71757925,
        0.80730003, 0.9669304, 1.0, 0.9995818, 0.98456764, 0.9309944, 0.9165883, 0.913254, 0.91806006,
        0.9927497, 1.0, 1.0, 1.0, 1.0, 0.9975457, 0.9916296, 0.99365616, 1.0, 1.0,
    ],
    &[
        1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.99498796,
        0.93668145, 0.9199226, 0.9974022, 1.0, 1.0, 0.99981993, 0.97850466, 0.8822139, 0.7981657, 0.7573303,
        0.92351586, 0.967025, 1.0, 0.99958754, 0.9848475, 0.95231956, 0.918639, 0.9145078, 0.91956854,
        0.99276865, 1.0, 1.0, 1.0, 1.0, 0.997576, 0.9917466, 0.99376374, 1.0, 1.0,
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
        0.341802,
        0.059477124,
        0.020915033,
        0.020915033,
        0.03078406,
        0.34416616,
        0.6645463,
        0.6911586,
        0.7402459,
        0.6594031,
        0.35006127,
        0.020915033,
        0.044781454,
        0.31597477,
        0.6226192,
        0.84313214,
        0.84812987,
        0.8029552,
        0.078823276,
        0.020915033,
        0.020915033,
        0.020915033,
        0.020915033,
        0.12367749,
        0.43812424,
        0.3891391,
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
    ];
    check_pinned(&first_version, PINNED_PAPER, &PINNED_PAPER_MEANS, on_lavapipe);
}

/// `ao_local_raw.exr` of the two local terms with the ND-buffer pyramid on (`--nd-mips on`),
/// where far taps fetch coarser mip levels by a per-pixel lod: pinned like the outputs above,
/// so a change of which level or texel a tap reads shows.
const PINNED_PYRAMID: [(&str, u64); 2] = [("gtao", 0xe7df7e76d11ec330), ("paper", 0xc278917b1015abec)];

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
