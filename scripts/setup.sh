#!/usr/bin/env bash
# Installs what ./check.sh needs and a fresh machine lacks (run by ./check.sh first; quiet and
# quick when everything is there):
#   - the pinned toolchain's rustfmt and clippy, and the wasm32 target (rustup);
#   - Debian's Chromium and Node.js (the browser end-to-end test) and Mesa's lavapipe Vulkan
#     driver (the offscreen snapshots in tests/ render with wgpu on it), with apt-get.
# Trunk, the wasm-bindgen CLI, wasm-opt and playwright-core come from crates.io and npm,
# installed by scripts/serve.sh and scripts/e2e.sh into ~/.cache/latentplan-tools.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
die() { printf 'error: %s\n' "$*" >&2; exit 1; }

command -v cargo >/dev/null || die "cargo not found: install Rust with rustup (https://rustup.rs)"
if command -v rustup >/dev/null; then
    installed="$(rustup component list --installed 2>/dev/null || true)"
    for c in rustfmt clippy; do
        grep -q "^$c" <<<"$installed" || rustup component add "$c"
    done
    rustup target list --installed | grep -qx wasm32-unknown-unknown ||
        rustup target add wasm32-unknown-unknown
fi

packages=()
[ -x "${CHROMIUM:-/usr/bin/chromium}" ] || packages+=(chromium)
command -v node >/dev/null && command -v npm >/dev/null || packages+=(nodejs npm)
ls /usr/share/vulkan/icd.d/lvp_icd*.json >/dev/null 2>&1 || packages+=(mesa-vulkan-drivers)
[ ${#packages[@]} -eq 0 ] && exit 0

command -v apt-get >/dev/null ||
    die "missing ${packages[*]} and no apt-get to install them: install them with your package manager"
sudo=""
if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || die "missing ${packages[*]}: run as root or install sudo"
    sudo="sudo"
fi
printf '==> installing %s (apt-get)\n' "${packages[*]}" >&2
$sudo apt-get update -qq
$sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${packages[@]}"
