//! Shared by the GPU tests: a device with validation (and synchronization validation) on, and
//! the check that it reported nothing.
#![allow(dead_code)]

use std::sync::Arc;
use vkao::gpu::{Device, DeviceOptions};

/// A validated device on whatever Vulkan implementation is present (lavapipe in CI).
pub fn validated_device() -> Arc<Device> {
    Device::new(&DeviceOptions { validation: true, device: None })
        .expect("a Vulkan 1.3 device with validation layers")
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
