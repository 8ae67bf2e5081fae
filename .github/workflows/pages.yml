# Publishes the browser app to GitHub Pages on every push to main, in the manner of
# eframe_template: build dist/ with the site's sub-path as PUBLIC_URL, publish it as is.
#
# The build step is `bash scripts/serve.sh build`, the same command ./check.sh's browser test
# (scripts/e2e.sh) runs and CI proves: it installs the wasm32 target, Trunk, the wasm-bindgen
# CLI of Cargo.lock's version and wasm-opt from crates.io and npm only.
#
# One-time setup: the repository's Settings → Pages → Source: "GitHub Actions".
name: Pages

on:
  push:
    branches: [main]
  workflow_dispatch:

permissions:
  contents: read
  pages: write
  id-token: write

concurrency:
  group: pages
  cancel-in-progress: true

jobs:
  build:
    runs-on: ubuntu-latest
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
          key: pages-${{ runner.os }}-${{ hashFiles('Cargo.lock', 'rust-toolchain.toml') }}
          restore-keys: pages-${{ runner.os }}-
      - name: Build dist/
        run: bash scripts/serve.sh build
        env:
          PUBLIC_URL: /${{ github.event.repository.name }}/
      - uses: actions/upload-pages-artifact@v3
        with:
          path: dist

  deploy:
    needs: build
    runs-on: ubuntu-latest
    environment:
      name: github-pages
      url: ${{ steps.deployment.outputs.page_url }}
    steps:
      - id: deployment
        uses: actions/deploy-pages@v4
