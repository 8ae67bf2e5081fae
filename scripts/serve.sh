#!/usr/bin/env bash
# Serve the latentplan browser app on http://127.0.0.1:8080 (or build it into dist/).
#
#   bash scripts/serve.sh            # trunk serve --release: rebuilds on change
#   bash scripts/serve.sh build      # only build dist/ (release, wasm-opt)
#   bash scripts/serve.sh static     # build dist/, then serve it with python3 -m http.server
#   PORT=9000 bash scripts/serve.sh  # another port
#   PUBLIC_URL=/latentplan/ bash scripts/serve.sh build   # dist/ for a site under a sub-path
#
# Installs what is missing, from the package registries only (crates.io and npm), into a cache
# outside the repository ($LATENTPLAN_TOOLS, default ~/.cache/latentplan-tools):
#   - the wasm32-unknown-unknown rustup target,
#   - Trunk 0.21.14 (cargo install --locked),
#   - wasm-bindgen-cli of exactly the version in Cargo.lock (cargo install, unlocked),
#   - wasm-opt from npm's binaryen 132.
# Trunk.toml sets offline = true, so Trunk never tries its own downloads.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
mode="${1:-serve}"
port="${PORT:-8080}"
tools="${LATENTPLAN_TOOLS:-${XDG_CACHE_HOME:-$HOME/.cache}/latentplan-tools}"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$HOME/.cache/latentplan-target}"
export PATH="$tools/bin:$tools/node/node_modules/.bin:$HOME/.cargo/bin:$PATH"
trunk_version=0.21.14
binaryen_version=132

say() { printf '\033[1m==> %s\033[0m\n' "$*" >&2; }
die() { printf 'error: %s\n' "$*" >&2; exit 1; }
has() { command -v "$1" >/dev/null 2>&1; }

case "$mode" in serve | build | static) ;; *) die "unknown mode '$mode' (serve, build or static)" ;; esac
has cargo || die "cargo not found: install Rust with rustup (https://rustup.rs); rust-toolchain.toml picks the version"

# The wasm target (rustup reads rust-toolchain.toml in this directory).
if has rustup && ! rustup target list --installed | grep -qx wasm32-unknown-unknown; then
    say "adding the wasm32-unknown-unknown target"
    rustup target add wasm32-unknown-unknown
fi

# The wasm-bindgen version the app links against.
wb_version="$(awk '$0 == "name = \"wasm-bindgen\"" { getline; gsub(/"/, "", $3); print $3; exit }' Cargo.lock)"
[ -n "$wb_version" ] || die "no wasm-bindgen in Cargo.lock (run: cargo check -p latentplan-app --target wasm32-unknown-unknown)"
# Trunk must look for exactly this version (it overrides Trunk.toml's [tools] wasm_bindgen).
export TRUNK_TOOLS_WASM_BINDGEN="$wb_version"
grep -q "wasm_bindgen = \"$wb_version\"" Trunk.toml ||
    say "note: Trunk.toml names another wasm-bindgen than Cargo.lock's $wb_version; using $wb_version"

if ! { has trunk && trunk --version | grep -q " $trunk_version\$"; }; then
    say "installing Trunk $trunk_version into $tools (a few minutes, once)"
    cargo install --locked trunk --version "$trunk_version" --root "$tools"
fi
if ! { has wasm-bindgen && wasm-bindgen --version | grep -q " $wb_version\$"; }; then
    say "installing wasm-bindgen-cli $wb_version into $tools (a few minutes, once)"
    # Unlocked on purpose: its lock file pins a webpki-roots that crates.io no longer has.
    cargo install wasm-bindgen-cli --version "$wb_version" --root "$tools"
fi
if ! { has wasm-opt && wasm-opt --version | grep -q "version $binaryen_version"; }; then
    has npm || die "npm not found: install Node.js (npm provides wasm-opt through the binaryen package)"
    say "installing wasm-opt (npm binaryen@$binaryen_version) into $tools/node"
    mkdir -p "$tools/node"
    npm install --loglevel=error --no-audit --no-fund --prefix "$tools/node" "binaryen@$binaryen_version" ||
        npm install --loglevel=error --no-audit --no-fund --prefix "$tools/node" "binaryen@$binaryen_version" ||
        die "npm could not install binaryen@$binaryen_version (is the npm registry reachable?)"
fi

case "$mode" in
serve)
    say "serving on http://127.0.0.1:$port (Ctrl+C stops; the first build takes a few minutes)"
    exec trunk serve --release --address 127.0.0.1 --port "$port"
    ;;
build)
    trunk build --release --public-url "${PUBLIC_URL:-/}"
    wasm=$(ls dist/*.wasm 2>/dev/null | head -n 1)
    sizes=""
    if [ -n "$wasm" ]; then
        sizes=", wasm $(wc -c < "$wasm") bytes, $(gzip -9 -c "$wasm" | wc -c) gzipped"
    fi
    say "built dist/ ($(du -sh dist | cut -f1)$sizes); deploy it as a static site"
    ;;
static)
    trunk build --release
    has python3 || die "python3 not found (or serve dist/ with any static file server)"
    say "serving dist/ on http://127.0.0.1:$port (Ctrl+C stops)"
    exec python3 -m http.server "$port" --bind 127.0.0.1 --directory dist
    ;;
esac
