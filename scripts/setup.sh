#!/usr/bin/env bash
# Installs what vkao needs on Debian/Ubuntu, and nothing that is already there:
#   - a Vulkan driver and loader (Mesa's lavapipe works without a GPU), validation layers,
#   - shaderc/glslang/SPIRV-Tools static libraries (shaders are compiled at build time),
#   - a C++ toolchain for linking them, and a Rust toolchain (rustup) if cargo is missing,
#   - the X11 client libraries of `vkao view` and Xvfb for its tests.
# Uses sudo only when not root. Sourced by demo.sh and test.sh.
set -euo pipefail

packages=(mesa-vulkan-drivers libvulkan1 libshaderc-dev glslang-dev spirv-tools
          vulkan-validationlayers g++ pkg-config
          # `vkao view`: the X11 libraries the window code loads at run time, and Xvfb, the
          # X server its tests start.
          libx11-6 libx11-xcb1 libxcursor1 libxi6 libxrandr2 libxkbcommon-x11-0 xvfb)

as_root() {
    if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi
}

missing=()
for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
    if ! command -v apt-get >/dev/null; then
        echo "setup: missing ${missing[*]}, and this is not a Debian-based system: install the equivalents by hand" >&2
        exit 1
    fi
    echo "setup: installing ${missing[*]}"
    as_root apt-get update -qq
    as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# Rust: the crates need a current toolchain (Debian 12's packaged cargo is too old).
if [ -f "$HOME/.cargo/env" ]; then
    # shellcheck disable=SC1091
    . "$HOME/.cargo/env"
fi
if ! command -v cargo >/dev/null; then
    echo "setup: installing the Rust toolchain with rustup"
    if ! command -v curl >/dev/null; then
        as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends curl ca-certificates
    fi
    curl --proto '=https' --tlsv1.2 -sSf https://sh.rustup.rs | sh -s -- -y --profile minimal
    # shellcheck disable=SC1091
    . "$HOME/.cargo/env"
fi
