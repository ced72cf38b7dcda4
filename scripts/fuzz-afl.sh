#!/usr/bin/env bash
# Coverage-guided fuzzing with AFL++ (through cargo-afl, from crates.io) of
# every decoder target in crossing-fuzz: wire messages, the dataset CSV,
# the JSONL recordings, the JPEG header check. Starts from the kept corpus
# (fuzz/corpus/<target>/) and stops after EXECS executions per target.
# Fails if AFL saved any crash. Not part of CI (it takes minutes per
# target); CI runs the short property pass (scripts/fuzz-short.sh, in the
# test suite). Usage: ./scripts/fuzz-afl.sh [EXECS (default 10000000)] [TARGET...]
set -euo pipefail
cd "$(dirname "$0")/.."
execs="${1:-10000000}"
shift || true
targets=("$@")
((${#targets[@]})) || targets=(wire dataset_csv jsonl jpeg)
command -v cargo-afl >/dev/null || cargo install cargo-afl
# cargo-afl builds its AFL++ once per user (a C compiler is all it needs).
cargo afl config --build >/dev/null 2>&1 || true
(cd fuzz/afl && cargo afl build --release)
bin="$PWD/fuzz/afl/target/release/crossing-fuzz-afl"
out="${FUZZ_OUT:-$PWD/target/afl}"
status=0
for t in "${targets[@]}"; do
  rm -rf "$out/$t"
  mkdir -p "$out/$t"
  t0=$(date +%s)
  AFL_NO_UI=1 AFL_SKIP_CPUFREQ=1 AFL_I_DONT_CARE_ABOUT_MISSING_CRASHES=1 \
    CROSSING_FUZZ_TARGET="$t" \
    cargo afl fuzz -t 2000+ -i "fuzz/corpus/$t" -o "$out/$t" -E "$execs" -- "$bin" \
    >"$out/$t/afl.log" 2>&1 || { echo "fuzz-afl: afl-fuzz failed on $t, see $out/$t/afl.log" >&2; status=1; continue; }
  stats="$out/$t/default/fuzzer_stats"
  get() { awk -F' *: *' -v k="$1" '$1 == k { print $2 }' "$stats"; }
  crashes="$(get saved_crashes)"
  echo "fuzz-afl: $t: $(get execs_done) executions in $(( $(date +%s) - t0 )) s," \
       "$(get corpus_count) corpus entries, edges $(get edges_found)/$(get total_edges)," \
       "$crashes crashes, $(get saved_hangs) hangs"
  [ "${crashes:-1}" = 0 ] || { echo "fuzz-afl: crashes of $t in $out/$t/default/crashes" >&2; status=1; }
done
exit "$status"
