#!/usr/bin/env bash
# Everything CI checks, in the order CI checks it. Run from anywhere: `./check.sh`. On a fresh
# machine it first installs what it needs (scripts/setup.sh: rustup components and target,
# Debian's Chromium, Node.js and Mesa's lavapipe).
set -euo pipefail
cd "$(dirname "$0")"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$HOME/.cache/latentplan-target}"
export CARGO_TERM_COLOR="${CARGO_TERM_COLOR:-never}"
# Property tests draw from a fixed seed, so a run is reproducible; PROPTEST_RNG_SEED=$RANDOM (or
# another number) explores new cases. Failures found so far replay from *.proptest-regressions.
export PROPTEST_RNG_SEED="${PROPTEST_RNG_SEED:-2020}"
# The offscreen harness (tests/) renders with wgpu on lavapipe, whose window-system probing
# prints "XDG_RUNTIME_DIR is invalid" once per frame where none is set (CI, containers).
if [ -z "${XDG_RUNTIME_DIR:-}" ]; then
    export XDG_RUNTIME_DIR="$CARGO_TARGET_DIR/xdg-runtime"
    mkdir -p "$XDG_RUNTIME_DIR" && chmod 700 "$XDG_RUNTIME_DIR"
fi

step() { printf '\n== %s\n' "$*"; }

step "setup (what a fresh machine lacks: scripts/setup.sh)"
bash scripts/setup.sh

step "rustfmt"
cargo fmt --all -- --check
step "clippy (native, all targets, warnings are errors)"
cargo clippy --workspace --all-targets -- -D warnings
step "docs (broken intra-doc links are errors)"
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps
step "tests"
cargo test --workspace
step "core crate for wasm32"
cargo build -p latentplan-core --target wasm32-unknown-unknown
step "app for wasm32 (the browser build; scripts/serve.sh build adds Trunk, wasm-bindgen, wasm-opt)"
cargo check -p latentplan-app --target wasm32-unknown-unknown
step "browser end-to-end (Trunk build of dist/, headless Chromium: scripts/e2e.sh)"
bash scripts/e2e.sh
