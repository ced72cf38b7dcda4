#!/usr/bin/env bash
# Builds everything and runs every test (unit, property, integration, the
# network-fault laboratory when run as root). Usage: ./scripts/test.sh
#
# Ends on one line `N passed, N failed, N skipped`. A test that skips itself
# at run time (recorded run missing, no network namespaces, no ONNX tool)
# appends `SKIPPED: <test>: <reason>` to $CROSSING_SKIP_LOG
# (crossing_data::dataset::report_skip); libtest calls such a test "ok", so
# it is moved from passed to skipped here. `#[ignore]`d tests are skipped too.
# In CI (`CI` set) a missing recorded run or tool is a failure, not a skip.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
# All targets, so that `cargo test` below reuses every artifact (building
# only the binaries would resolve features differently and rebuild Zenoh).
cargo build --release --workspace --all-features --all-targets
log="$(mktemp)"
skips="$(mktemp)"
trap 'rm -f "$log" "$skips"' EXIT
export CROSSING_SKIP_LOG="$skips"
status=0
cargo test --release --workspace --all-features --no-fail-fast 2>&1 | tee "$log" || status=$?
if [ -s "$skips" ]; then
    echo
    echo "skipped at run time:"
    cat "$skips"
fi
# One closing line over every test binary (cargo ends on its doc tests).
runtime_skips="$(grep -c '^SKIPPED: ' "$skips" || true)"
awk -v rs="$runtime_skips" '
    /^test result:/ {
        for (i = 1; i <= NF; i++) {
            if ($i ~ /^passed;?$/) p += $(i-1)
            if ($i ~ /^failed;?$/) f += $(i-1)
            if ($i ~ /^ignored;?$/) ig += $(i-1)
        }
    }
    END { printf "%d passed, %d failed, %d skipped\n", p - rs, f, ig + rs }' "$log"
exit "$status"
