//! Pins the default scene's outputs bit for bit: a refactor that is meant to change no
//! behaviour must leave every pixel of every output image exactly as it was.
//!
//! The pinned digests are those of Mesa's lavapipe (llvmpipe), the device CI runs on; other
//! devices rasterise and round differently, so there the digests are printed, not compared.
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
    ("ao.exr", 0x7394cb33cf5d5dfa),
    ("ao_local.exr", 0x8d7f1b5b7c79e41e),
    ("ao_distant.exr", 0x7bb6169fde605dee),
    ("nd_front_depth.exr", 0x6eddddbd6219cb3b),
    ("nd_back_depth.exr", 0x4a25e3ac7204b3dc),
    ("final.png", 0xe2419f2c6a1d302c),
    ("albedo.png", 0xc6112871af063d06),
    ("nd_front_normal.png", 0x6c13f03f451f7249),
    ("mask.png", 0x82e297339d4d3d79),
];

/// The same with the first version's choices (`--local paper --pattern fixed --denoise off
/// --falloff off --distant-near-band 0`): the paper's image-space term, pinned since
/// the first version (these digests predate the per-pixel pattern and the denoise pass).
const PINNED_PAPER: &[(&str, u64)] = &[
    ("ao.exr", 0x1dbf1412e414ea1e),
    ("ao_local.exr", 0xc0753db33469cb9a),
    ("ao_local_raw.exr", 0xc0753db33469cb9a),
    ("ao_distant.exr", 0x74a6efc05bf479ac),
    ("final.png", 0x117817154798db8e),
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

fn check_pinned(extra: &[&str], pinned: &[(&str, u64)], on_lavapipe: bool) {
    let out = tempfile::tempdir().expect("temp dir");
    let output = Command::new(vkao_bin())
        .args(["render", "--validation", "--size", "256x192", "--out"])
        .arg(out.path())
        .args(extra)
        .current_dir(MANIFEST_DIR)
        .output()
        .expect("run vkao");
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));

    let digests: Vec<(&str, u64)> =
        pinned.iter().map(|(name, _)| (*name, pixel_digest(&out.path().join(name)))).collect();
    if std::env::var_os("VKAO_PRINT_DIGESTS").is_some() || !on_lavapipe {
        println!("{extra:?}:");
        for (name, digest) in &digests {
            println!("    ({name:?}, {digest:#018x}),");
        }
    }
    if !on_lavapipe {
        println!("not llvmpipe: digests printed, not compared");
        return;
    }
    let changed: Vec<String> = digests
        .iter()
        .zip(pinned)
        .filter(|((_, got), (_, want))| got != want)
        .map(|((name, got), (_, want))| format!("{name}: {got:#018x}, pinned {want:#018x}"))
        .collect();
    assert!(changed.is_empty(), "default-scene outputs {extra:?} changed:\n{}", changed.join("\n"));
}

#[test]
fn default_scene_outputs_are_pinned() {
    if !common::gpu_available() {
        return;
    }
    let on_lavapipe = common::validated_device().info.name.contains("llvmpipe");
    check_pinned(&[], PINNED, on_lavapipe);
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
    ];
    check_pinned(&first_version, PINNED_PAPER, on_lavapipe);
}
