//! The library's one error type. The CLI prints it as a single line; tests match on variants.

use ash::vk;
use std::path::PathBuf;

mod scene;
pub use scene::SceneError;

pub type Result<T, E = Error> = std::result::Result<T, E>;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("could not load the Vulkan loader (libvulkan.so.1): {0}; install a Vulkan driver (Debian: mesa-vulkan-drivers libvulkan1)")]
    Loader(String),
    #[error("{call} failed: {result}")]
    Vulkan { call: &'static str, result: vk::Result },
    #[error("validation was requested but VK_LAYER_KHRONOS_validation is not installed (Debian: vulkan-validationlayers)")]
    ValidationUnavailable,
    #[error("no Vulkan device found")]
    NoDevice,
    #[error("--device {0:?} matches no Vulkan device (run `vkao devices` to list them)")]
    DeviceNotFound(String),
    #[error("device '{device}' cannot run vkao: it lacks {missing}")]
    MissingFeature { device: String, missing: String },
    #[error("gpu memory allocation failed: {0}")]
    Allocation(#[from] gpu_allocator::AllocationError),
    #[error("{0}")]
    Scene(#[from] SceneError),
    #[error("scene needs {needed} bytes of GPU memory for its geometry, but the device offers {available}")]
    SceneTooLarge { needed: u64, available: u64 },
    #[error("invalid {name}: {message}")]
    InvalidParameter { name: &'static str, message: String },
    #[error("{path}: {message}")]
    Camera { path: PathBuf, message: String },
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    /// `vkao view`: no window system, or the window could not be made.
    #[error("{0}")]
    Window(String),
    #[error("{path}: {message}")]
    Image { path: PathBuf, message: String },
}

impl Error {
    pub fn invalid(name: &'static str, message: impl Into<String>) -> Self {
        Error::InvalidParameter { name, message: message.into() }
    }
}

/// Attaches the name of the Vulkan call to a raw `vk::Result`, so messages say what failed.
pub trait VkResultExt<T> {
    fn vk(self, call: &'static str) -> Result<T>;
}

impl<T> VkResultExt<T> for std::result::Result<T, vk::Result> {
    fn vk(self, call: &'static str) -> Result<T> {
        self.map_err(|result| Error::Vulkan { call, result })
    }
}

impl From<vk::Result> for Error {
    fn from(result: vk::Result) -> Self {
        Error::Vulkan { call: "Vulkan call", result }
    }
}
