#!/usr/bin/env bash
# Builds everything and runs every test (unit, property, integration, the
# network-fault laboratory when run as root). Usage: ./scripts/test.sh
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
cargo build --release --workspace --all-features --bins
log="$(mktemp)"
trap 'rm -f "$log"' EXIT
status=0
cargo test --release --workspace --all-features --no-fail-fast 2>&1 | tee "$log" || status=$?
# One closing line over every test binary (cargo ends on its doc tests).
awk '/^test result:/ { for (i = 1; i <= NF; i++) { if ($i ~ /^passed;?$/) p += $(i-1); if ($i ~ /^failed;?$/) f += $(i-1) } }
     END { printf "%d passed, %d failed\n", p, f }' "$log"
exit "$status"
