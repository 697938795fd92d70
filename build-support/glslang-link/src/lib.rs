//! Empty on purpose: this crate exists for its build script, which tells the linker where the
//! static glslang/SPIRV-Tools archives are. `vkao`'s `build.rs` names it with `extern crate` so that
//! cargo keeps it (and its link flags) in the build-script link.
