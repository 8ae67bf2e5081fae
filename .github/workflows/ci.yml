# Runs the README's test command, ./check.sh, on every push and pull request: rustfmt, clippy
# with warnings as errors, the docs, the tests (with the offscreen snapshots of the app's
# views), the wasm32 builds and the browser end-to-end test. .ci/run wraps ./check.sh, which
# installs what the runner lacks first (scripts/setup.sh: apt-get's Chromium and lavapipe;
# scripts/serve.sh and scripts/e2e.sh: Trunk, wasm-bindgen, wasm-opt and playwright-core from
# crates.io and npm).
name: CI

on:
  push:
  pull_request:
  workflow_dispatch:

permissions:
  contents: read

concurrency:
  group: ci-${{ github.ref }}
  cancel-in-progress: true

jobs:
  check:
    runs-on: ubuntu-latest
    timeout-minutes: 120
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-node@v4
        with:
          node-version: 20
      # rust-toolchain.toml pins the toolchain; rustup (preinstalled) installs it on first use.
      - uses: actions/cache@v4
        with:
          path: |
            ~/.cargo/registry
            ~/.cache/latentplan-tools
            ~/.cache/latentplan-target
          key: ci-${{ runner.os }}-${{ hashFiles('Cargo.lock', 'rust-toolchain.toml') }}
          restore-keys: ci-${{ runner.os }}-
      - name: ./check.sh
        run: bash .ci/run
        env:
          # The runner image ships Google Chrome; Ubuntu's `chromium` package is only a snap
          # wrapper, so the end-to-end test drives Chrome instead.
          CHROMIUM: /usr/bin/google-chrome
