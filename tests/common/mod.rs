//! Shared by the GPU tests: a device with validation (and synchronization validation) on, and
//! the check that it reported nothing.
#![allow(dead_code)]

use std::sync::Arc;
use vkao::gpu::{Device, DeviceOptions};

/// A validated device on whatever Vulkan implementation is present (lavapipe in CI).
/// Panics when there is none: GPU tests check [`gpu_available`] first.
pub fn validated_device() -> Arc<Device> {
    Device::new(&DeviceOptions { validation: true, ..DeviceOptions::default() })
        .expect("a Vulkan 1.3 device with validation layers")
}

/// Whether this machine can run the GPU tests. When it cannot (no Vulkan loader, device or
/// validation layers), prints why and returns `false`, so the test returns early as skipped;
/// with `VKAO_REQUIRE_GPU=1` (CI sets it) it panics instead, so a broken install can never
/// pass as skipped. Every GPU test starts with `if !common::gpu_available() { return; }`.
pub fn gpu_available() -> bool {
    static AVAILABLE: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    let probe = AVAILABLE.get_or_init(|| {
        match Device::new(&DeviceOptions { validation: true, ..DeviceOptions::default() }) {
            Ok(_) => Ok(()),
            Err(
                error @ (vkao::Error::Loader(_) | vkao::Error::NoDevice | vkao::Error::ValidationUnavailable),
            ) => Err(error.to_string()),
            Err(error) => panic!("Vulkan device: {error}"),
        }
    });
    match probe {
        Ok(()) => true,
        Err(why) if std::env::var("VKAO_REQUIRE_GPU").as_deref() == Ok("1") => {
            panic!("VKAO_REQUIRE_GPU=1 but no usable Vulkan device: {why}")
        }
        Err(why) => {
            eprintln!("skipped: no usable Vulkan device ({why}); set VKAO_REQUIRE_GPU=1 to fail instead");
            false
        }
    }
}

/// Fails the test if the validation layers reported any error or warning so far.
pub fn assert_validation_clean(device: &Device) {
    let counters = device.validation().expect("validation is on");
    assert_eq!(
        (counters.errors(), counters.warnings()),
        (0, 0),
        "validation reported problems; first error: {:?}",
        counters.first_error()
    );
}

/// Deterministic pseudo-random numbers in [0, 1) (SplitMix64): generated scenes are the same on
/// every run.
pub fn unit_random(state: &mut u64) -> f32 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    ((z ^ (z >> 31)) >> 40) as f32 / (1u64 << 24) as f32
}

/// Checks a deterministic GPU result against the values it was pinned to: the mean absolute
/// difference must stay within `max_mae`. Bounds derived from the error against a closed form
/// are loose by necessity; a pin catches a small change of the model itself (a scaled term, a
/// wrong sample size). Re-pin after an intended change from the values this prints.
pub fn assert_pinned(what: &str, values: &[f32], pinned: &[f32], max_mae: f32) {
    let listing = values.iter().map(|v| format!("{v:.4}")).collect::<Vec<_>>().join(", ");
    assert_eq!(
        values.len(),
        pinned.len(),
        "{what}: {} values, {} pinned; now: [{listing}]",
        values.len(),
        pinned.len()
    );
    let mae = values.iter().zip(pinned).map(|(a, b)| (a - b).abs()).sum::<f32>() / values.len() as f32;
    println!("{what}: MAE {mae:.5} against the pinned values");
    assert!(mae <= max_mae, "{what}: MAE {mae:.5} against the pinned values > {max_mae}; now: [{listing}]");
}

/// The passes of a default frame, in order (frame.json's `passes`, the timer's scopes).
pub const DEFAULT_FRAME_PASSES: [&str; 10] = [
    "nd_front",
    "nd_back",
    "nd_peel",
    "gtao",
    "denoise",
    "distant",
    "distant_resolve",
    "distant_upsample",
    "distant_denoise",
    "combine",
];
