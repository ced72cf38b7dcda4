#!/usr/bin/env bash
# The main job, live: wheelchair, drone and sim-bridge as separate processes
# over Zenoh on loopback, deciding on a built-in simulated scenario (a car
# passing the crossing), then on the authors' recorded run if it is there.
# Usage: ./scripts/demo.sh [scenario] (passing, braking, accelerating,
# stop_and_go, far_start, two_cars). Output and recordings in ./demo-out.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
# The build scripts/test.sh makes (all targets): either command after the
# other compiles nothing (a `--bins` build resolves features differently).
cargo build --release --workspace --all-features --all-targets
B=target/release
SCENARIO="${1:-passing}"
OUT="${OUT:-demo-out}"
rm -rf "$OUT"; mkdir -p "$OUT"
P="demo$$"; W=tcp/127.0.0.1:17447; D=tcp/127.0.0.1:17448
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; wait 2>/dev/null || true; }
trap cleanup EXIT

run_one() { # $1 = label, rest = the sim-bridge feeding command
  local label="$1"; shift
  echo "== $label =="
  "$B/wheelchair" run --listen "$W" --prefix "$P" --record "$OUT/$label/wheelchair" 2>"$OUT/$label-wheelchair.log" & pids+=($!); local wc=$!
  "$B/drone" run --listen "$D" --connect "$W" --prefix "$P" 2>"$OUT/$label-drone.log" & pids+=($!); local dr=$!
  "$B/sim-bridge" record --connect "$W" --prefix "$P" --out "$OUT/$label/record" --follow --duration "$DURATION" & pids+=($!); local rec=$!
  sleep 1
  "$B/sim-bridge" "$@" --connect "$W" --connect "$D" --prefix "$P" >/dev/null
  wait "$rec" || true
  kill -TERM "$wc" "$dr" 2>/dev/null || true; wait "$wc" "$dr" 2>/dev/null || true
  echo "-- the same inputs replayed offline through the same decider:"
  "$B/wheelchair" evaluate "$OUT/$label/wheelchair/inputs" --decisions "$OUT/$label/wheelchair/decisions"
  echo
}

DURATION=12 run_one "scenario-$SCENARIO" simulate --scenario "$SCENARIO" --seed 1 --publish
CSV="${CROSSING_DATASET:-../shared/datasets/decsos2024-exp1/pre_fusion_data.csv}"
if [ -f "$CSV" ]; then
  DURATION=8 run_one recorded-run replay "$CSV"
  echo "== the paper's table from the recorded run =="
  "$B/wheelchair" evaluate "$CSV" --plot "$OUT/figures"
else
  echo "(recorded run not found at $CSV: set CROSSING_DATASET to show it too)"
fi
echo "recordings and logs in $OUT/"
