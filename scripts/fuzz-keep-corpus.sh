#!/usr/bin/env bash
# Keeps what a coverage-guided run found: minimises AFL's queue of each
# target (afl-cmin: the smallest set of inputs with the same coverage) and
# adds the inputs that are new to fuzz/corpus/<target>/ as afl-<sha1>.bin,
# beside the hand-written seeds. Run after scripts/fuzz-afl.sh, then commit
# fuzz/corpus. Usage: ./scripts/fuzz-keep-corpus.sh [TARGET...]
set -euo pipefail
cd "$(dirname "$0")/.."
targets=("$@")
((${#targets[@]})) || targets=(wire dataset_csv jsonl jpeg)
bin="$PWD/fuzz/afl/target/release/crossing-fuzz-afl"
out="${FUZZ_OUT:-$PWD/target/afl}"
# cargo-afl's own AFL++ build (scripts/fuzz-afl.sh made it). Its afl-cmin is
# the Python one, which records no coverage from this persistent-mode,
# shared-memory harness; the awk one does.
afl_bin="$(dirname "$(find "$HOME/.local/share/afl.rs" -name afl-cmin.awk -path '*/bin/*' | sort | tail -1)")"
[ -x "$afl_bin/afl-cmin.awk" ] || { echo "fuzz-keep-corpus: afl-cmin.awk not found under ~/.local/share/afl.rs (run scripts/fuzz-afl.sh first)" >&2; exit 1; }
for t in "${targets[@]}"; do
  queue="$out/$t/default/queue"
  [ -d "$queue" ] || { echo "fuzz-keep-corpus: no queue for $t in $out (run scripts/fuzz-afl.sh first)" >&2; exit 1; }
  min="$(mktemp -d)"
  rmdir "$min"
  AFL_SKIP_CPUFREQ=1 CROSSING_FUZZ_TARGET="$t" AFL_PATH="$afl_bin" PATH="$afl_bin:$PATH" \
    "$afl_bin/afl-cmin.awk" -i "$queue" -o "$min" -t 2000 -- "$bin" >/dev/null 2>&1 \
    || { echo "fuzz-keep-corpus: afl-cmin failed on $t" >&2; exit 1; }
  added=0
  # Skip inputs already kept (a seed or an earlier run's find), by content.
  kept="$(sha1sum "fuzz/corpus/$t"/* | cut -d' ' -f1)"
  for f in "$min"/*; do
    sum="$(sha1sum "$f" | cut -d' ' -f1)"
    if ! grep -qx "$sum" <<<"$kept"; then
      cp "$f" "fuzz/corpus/$t/afl-${sum:0:12}.bin"
      kept+=$'\n'"$sum"
      added=$((added + 1))
    fi
  done
  echo "fuzz-keep-corpus: $t: $(ls "$min" | wc -l) inputs after afl-cmin, $added new, $(ls "fuzz/corpus/$t" | wc -l) kept"
  rm -rf "$min"
done
