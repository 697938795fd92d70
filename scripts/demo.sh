#!/usr/bin/env bash
# Set up what is missing, build in release mode, and render the embedded default scene into out/.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/setup.sh
cargo build --release --locked
./target/release/vkao render --out out "$@"
