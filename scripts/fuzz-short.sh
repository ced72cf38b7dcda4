#!/usr/bin/env bash
# A short fuzzing pass over every decoder that reads outside bytes (wire
# messages, the dataset CSV, JSONL recordings, the JPEG header check):
# the kept corpus in fuzz/corpus/, then FUZZ_CASES (default 100000)
# structure-aware generated and mutated inputs per target. Under two
# minutes on the project's machine once built. Usage: ./scripts/fuzz-short.sh
set -euo pipefail
cd "$(dirname "$0")/.."
export FUZZ_CASES="${FUZZ_CASES:-100000}"
t0=$(date +%s)
cargo test --release -p crossing-fuzz --test decoders -- --nocapture --test-threads 2
echo "fuzz-short: ${FUZZ_CASES} cases per target in $(( $(date +%s) - t0 )) s"
