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
