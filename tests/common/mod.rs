//! Shared by the GPU tests: a device with validation (and synchronization validation) on, and
//! the check that it reported nothing.
#![allow(dead_code)]

use std::sync::Arc;
use vkao::gpu::{Device, DeviceOptions};

/// A validated device on whatever Vulkan implementation is present (lavapipe in CI).
/// Panics when there is none; tests that should skip instead call [`device_or_skip`].
pub fn validated_device() -> Arc<Device> {
    Device::new(&DeviceOptions { validation: true, device: None })
        .expect("a Vulkan 1.3 device with validation layers")
}

/// A validated device, or `None` after printing why the test is skipped, when this machine has
/// no Vulkan loader, device or validation layers. With `VKAO_REQUIRE_GPU=1` (CI sets it) a
/// missing device fails the test instead, so a broken install can never pass as skipped.
pub fn device_or_skip() -> Option<Arc<Device>> {
    match Device::new(&DeviceOptions { validation: true, device: None }) {
        Ok(device) => Some(device),
        Err(error @ (vkao::Error::Loader(_) | vkao::Error::NoDevice | vkao::Error::ValidationUnavailable)) => {
            if std::env::var("VKAO_REQUIRE_GPU").as_deref() == Ok("1") {
                panic!("VKAO_REQUIRE_GPU=1 but no usable Vulkan device: {error}");
            }
            eprintln!("skipped: no usable Vulkan device ({error}); set VKAO_REQUIRE_GPU=1 to fail instead");
            None
        }
        Err(error) => panic!("Vulkan device: {error}"),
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
