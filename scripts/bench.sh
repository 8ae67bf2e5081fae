#!/usr/bin/env bash
# Runs the core's benchmarks and the app's drag update and checks them against their budgets; exits 1 when one is
# missed (not part of CI: timings need a quiet machine). Prints each figure beside its budget, and keeps
# the drag update's and the ratio's outputs in bench/pipeline.txt and bench/ratio.txt.
#
#   bash scripts/bench.sh
#
# Budgets (medians, one core): the 1° C-space of 40 obstacles <= 5 ms; the generator's fold and
# map of the 16,384 planning latents <= 25 ms; G's map within 1.5x of its own products (chunked,
# heads fused) by the faster of two reference GEMMs (benches/ratio.rs); the app's full update
# while an obstacle is dragged (C-space, condition, 16,384 latents, node checks, plan) <= 16 ms
# (crates/latentplan-app/benches/pipeline.rs, which also times the coarse 64 x 64 update and the
# app's own dragging frame; its first run builds the app in release).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$HOME/.cache/latentplan-target}"

cargo bench --workspace --bench cspace -- --exact cspace_1deg_40_obstacles
cargo bench --workspace --bench generator -- --exact generator_scene_and_map_16384
# The machine and how busy it was (timings on a shared machine are noisy), for the kept outputs.
machine() { echo "$(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//'), no GPU used, $(date -u '+%Y-%m-%d %H:%M UTC'), load average $(cut -d' ' -f1-3 /proc/loadavg)"; }
cargo bench --workspace --bench pipeline --no-run
machine="$(machine)"
pipeline_out="$(cargo bench --workspace --bench pipeline)"
printf '%s\n' "$pipeline_out"
printf '# cargo bench --workspace --bench pipeline (bash scripts/bench.sh), %s\n%s\n' "$machine" "$pipeline_out" >bench/pipeline.txt
cargo bench --workspace --bench ratio --no-run
machine="$(machine)"
ratio_out="$(cargo bench --workspace --bench ratio)"
printf '%s\n' "$ratio_out"
printf '# cargo bench --workspace --bench ratio (bash scripts/bench.sh), %s\n%s\n' "$machine" "$ratio_out" >bench/ratio.txt

python3 - "$CARGO_TARGET_DIR/criterion" "$ratio_out" <<'PY'
import json, os, re, sys
root, ratio_out = sys.argv[1], sys.argv[2]
budgets = [
    ("cspace_1deg_40_obstacles", 5.0),
    ("generator_scene_and_map_16384", 25.0),
    ("pipeline_drag_update_full", 16.0),
]
missed = 0
print(f"\n{'benchmark':40} {'median':>10} {'budget':>10}")
for name, budget_ms in budgets:
    path = os.path.join(root, name, "new", "estimates.json")
    with open(path) as f:
        median_ms = json.load(f)["median"]["point_estimate"] / 1e6
    ok = median_ms <= budget_ms
    missed += not ok
    print(f"{name:40} {median_ms:8.2f} ms {budget_ms:7.1f} ms  {'ok' if ok else 'MISSED'}")
m = re.search(r"ratio ([0-9.]+)x \(goal <= ([0-9.]+)x\)", ratio_out)
if not m:
    sys.exit("bench ratio printed no ratio")
ratio, goal = float(m.group(1)), float(m.group(2))
missed += ratio > goal
print(f"{'generator / its products (faster GEMM)':40} {ratio:9.2f}x {goal:9.1f}x  {'ok' if ratio <= goal else 'MISSED'}")
sys.exit(1 if missed else 0)
PY
