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
# Every path, module and section the README and docs/ name exists; no
# narration of history in them or in the sources.
bash scripts/check-docs.sh
# All targets, so that `cargo test` below reuses every artifact (building
# only the binaries would resolve features differently and rebuild Zenoh).
cargo build --release --workspace --all-features --all-targets
log="$(mktemp)"
skips="$(mktemp)"
steps="$(mktemp)"
failed="$(mktemp)"
python3 scripts/host-clock-watch.py "$steps" &
watch_pid=$!
trap 'kill "$watch_pid" 2>/dev/null || true; rm -f "$log" "$skips" "$steps" "$failed"' EXIT
export CROSSING_SKIP_LOG="$skips"
# The short fuzzing pass of CI: 100 000 structure-aware cases per decoder
# target (fuzz/tests/decoders.rs; a bare `cargo test` runs 2000).
export FUZZ_CASES="${FUZZ_CASES:-100000}"
status=0
cargo test --release --workspace --all-features --no-fail-fast 2>&1 | tee "$log" || status=$?
if [ -s "$skips" ]; then
    echo
    echo "skipped at run time:"
    cat "$skips"
fi
# One closing line over every test binary (cargo ends on its doc tests).
runtime_skips="$(grep -c '^SKIPPED: ' "$skips" || true)"
read -r passed failures skipped < <(awk -v rs="$runtime_skips" '
    /^test result:/ {
        for (i = 1; i <= NF; i++) {
            if ($i ~ /^passed;?$/) p += $(i-1)
            if ($i ~ /^failed;?$/) f += $(i-1)
            if ($i ~ /^ignored;?$/) ig += $(i-1)
        }
    }
    END { printf "%d %d %d\n", p - rs, f, ig + rs }' "$log")
# Every agent lives on the wall clock. When the host's wall clock was
# stepped during the run (scripts/host-clock-watch.py; NTP on a fresh
# machine, a resumed VM), each failed integration test runs once more, on
# its own, and the step is printed. A failure of the system under test fails
# again; a failed unit test (no clock involved) is never re-run.
if [ "$failures" -gt 0 ] && [ -s "$steps" ]; then
    echo
    echo "the host's wall clock was stepped during the run (unix time s, step ms):"
    cat "$steps"
    awk '/^ +Running tests\/.*\.rs/ { t = $2; sub(/^tests\//, "", t); sub(/\.rs$/, "", t); next }
         /^ +(Running|Doc-tests) / { t = ""; next }
         /^test .* \.\.\. FAILED$/ { if (t != "") print t, $2 }' "$log" > "$failed"
    rerun_ok=0
    while read -r target name; do
        echo "re-running $target::$name once (a host clock step voided its run)"
        if cargo test --release --workspace --all-features --test "$target" -- --exact "$name"; then
            rerun_ok=$((rerun_ok + 1))
        fi
    done < "$failed"
    echo "$rerun_ok of $(wc -l < "$failed") re-run test(s) passed; $failures had failed"
    passed=$((passed + rerun_ok))
    failures=$((failures - rerun_ok))
    if [ "$failures" -eq 0 ]; then
        status=0
    fi
fi
echo "$passed passed, $failures failed, $skipped skipped"
exit "$status"
