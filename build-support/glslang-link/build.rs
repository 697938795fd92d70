//! Debian's `libshaderc_combined.a` holds only shaderc itself, and its `libshaderc.so` does not
//! link with rust-lld (glslang symbols undefined). Linking the static glslang and SPIRV-Tools
//! archives from `glslang-dev` and `spirv-tools` next to shaderc's static library works.

use std::path::{Path, PathBuf};

/// Link order matters for static archives: dependents before their dependencies.
const STATIC_LIBS: &[&str] = &[
    "glslang",
    "MachineIndependent",
    "GenericCodeGen",
    "OSDependent",
    "OGLCompiler",
    "SPIRV",
    "SPIRV-Tools-opt",
    "SPIRV-Tools",
    "glslang-default-resource-limits",
];

fn multiarch_dir() -> Option<&'static str> {
    match std::env::var("CARGO_CFG_TARGET_ARCH").ok()?.as_str() {
        "x86_64" => Some("x86_64-linux-gnu"),
        "aarch64" => Some("aarch64-linux-gnu"),
        "riscv64" => Some("riscv64-linux-gnu"),
        _ => None,
    }
}

fn search_dirs() -> Vec<PathBuf> {
    let mut dirs = Vec::new();
    if let Ok(dir) = std::env::var("GLSLANG_LIB_DIR") {
        dirs.push(PathBuf::from(dir));
    }
    if let Ok(dir) = std::env::var("SHADERC_LIB_DIR") {
        dirs.push(PathBuf::from(dir));
    }
    if let Some(arch) = multiarch_dir() {
        dirs.push(Path::new("/usr/lib").join(arch));
    }
    dirs.push(PathBuf::from("/usr/lib"));
    dirs.push(PathBuf::from("/usr/local/lib"));
    dirs
}

fn main() {
    println!("cargo:rerun-if-env-changed=GLSLANG_LIB_DIR");
    println!("cargo:rerun-if-env-changed=SHADERC_LIB_DIR");
    let dirs = search_dirs();
    let Some(dir) =
        dirs.iter().find(|d| d.join("libglslang.a").exists() && d.join("libSPIRV-Tools.a").exists())
    else {
        panic!(
            "static glslang/SPIRV-Tools libraries not found in {dirs:?}.\n\
             On Debian/Ubuntu: apt-get install libshaderc-dev glslang-dev spirv-tools\n\
             Elsewhere: set GLSLANG_LIB_DIR, or build vkao with \
             `--no-default-features --features shaderc-from-source`."
        );
    };
    println!("cargo:rustc-link-search=native={}", dir.display());
    for lib in STATIC_LIBS {
        println!("cargo:rustc-link-lib=static={lib}");
    }
    println!("cargo:rustc-link-lib=dylib=stdc++");
}
