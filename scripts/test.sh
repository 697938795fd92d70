#!/usr/bin/env bash
# Set up what is missing, then run the whole test suite (headless; every GPU test runs with
# Vulkan validation and synchronization validation, and fails on any report).
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/setup.sh
cargo test --locked "$@"
