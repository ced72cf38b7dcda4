#!/usr/bin/env python3
"""Camera node cost: CPU share and memory of `crossing-camera` on rendered frames.

Renders simulated scenarios (`sim-bridge render --publish`, the wheelchair
camera, 30 frames/s, at --width x --height) in a loop for DURATION seconds
and runs one `crossing-camera run --robot wheelchair --camera zenoh` node
per binary given (the build's own, the build's own with each
--detect-width, and every --compare BIN), all
subscribed to the same frames in the same run. At the end it prints one
JSON line per node: CPU share of one core (utime + stime from
/proc/PID/stat over the run's wall time), peak RSS (VmHWM), frames
processed, frames with a detection, frames dropped, and the node's own
per-stage timings (decode, detect: mean and p99 ms). Every node after
the first is also compared with the first frame by frame (their `--dump`
files joined on the capture stamp): how many frames agree on car/clear,
and the median and 95th-percentile relative difference of the distances
where both saw the car.

Usage: scripts/camera-cost.py DURATION_S [--width 640 --height 360]
       [--bin target/release] [--compare OTHER/crossing-camera ...]
"""

import argparse
import json
import math
import os
import signal
import subprocess
import time
from pathlib import Path

from proc_stats import cpu_seconds, free_port, vm_hwm_mb

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ["passing", "braking", "accelerating", "stop_and_go", "far_start", "two_cars"]


def read_dump(rec):
    """capture stamp -> distance (None when the frame showed a clear road)."""
    out = {}
    try:
        for line in (rec / "dump.jsonl").read_text().splitlines():
            v = json.loads(line)
            out[v["time_ns"]] = v["distance"] if v.get("observed") == "car" else None
    except (OSError, ValueError, KeyError):
        pass
    return out


def compare(ref, other):
    """Agreement of `other` with `ref` (dumps from read_dump)."""
    both = [t for t in ref if t in other]
    agree = sum(1 for t in both if (ref[t] is None) == (other[t] is None))
    rel = sorted(abs(other[t] / ref[t] - 1) for t in both if ref[t] and other[t])
    pick = lambda q: round(rel[min(len(rel) - 1, int(q * len(rel)))], 5) if rel else None
    return {"frames_compared": len(both), "car_clear_agree": agree,
            "rel_distance_diff_p50": pick(0.5), "rel_distance_diff_p95": pick(0.95),
            "rel_distance_diff_max": rel[-1] if rel else None}


def focal_px(width):
    """The renderer's focal length at this width (120° field of view)."""
    return width / 2 / math.tan(math.radians(60))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("duration", type=float, help="seconds")
    ap.add_argument("--width", type=int, default=1280)
    ap.add_argument("--height", type=int, default=720)
    ap.add_argument("--bin", default=str(ROOT / os.environ.get("CARGO_TARGET_DIR", "target") / "release"))
    ap.add_argument("--compare", action="append", default=[], help="another crossing-camera binary")
    ap.add_argument("--detect-width", type=int, action="append", default=[],
                    help="also run the build's node with vision.detect_width = N (repeatable)")
    ap.add_argument("--out", default=None, help="working directory (default: a fresh temp dir)")
    a = ap.parse_args()
    b = Path(a.bin)
    out = Path(a.out or f"/tmp/crossing-camera-cost-{os.getpid()}")
    out.mkdir(parents=True, exist_ok=True)
    prefix = f"camcost-{os.getpid()}"
    ep = f"tcp/127.0.0.1:{free_port()}"
    env = dict(os.environ, RUST_LOG=os.environ.get("RUST_LOG", "warn"))
    cfg = out / "camera.toml"
    cfg.write_text(f"[vision.distance]\nfocal_px = {focal_px(a.width)}\nobject_width_m = 0.24\n")
    logs = []

    def log(name):
        f = open(out / f"{name}.log", "w")
        logs.append(f)
        return f

    base = cfg.read_text()
    runs = [(str(b / "crossing-camera"), cfg, None)]
    for w in a.detect_width:
        c = out / f"camera-{w}.toml"
        c.write_text(base.replace("[vision.distance]", f"[vision]\ndetect_width = {w}\n[vision.distance]"))
        runs.append((str(b / "crossing-camera"), c, w))
    runs += [(exe, cfg, None) for exe in a.compare]
    nodes = []
    for i, (exe, node_cfg, dw) in enumerate(runs):
        rec = out / f"node-{i}"
        rec.mkdir(exist_ok=True)
        p = subprocess.Popen([exe, "run", "--robot", "wheelchair", "--camera", "zenoh", "--config", str(node_cfg),
                              "--record", str(rec), "--dump", str(rec / "dump.jsonl"), "--prefix", prefix, "--connect", ep,
                              "--id", f"camera-{i}"],
                             stdout=log(f"node-{i}"), stderr=subprocess.STDOUT, env=env)
        nodes.append((exe, p, rec, dw))
    seed = 0
    render = None
    t0 = time.monotonic()
    cpu0 = {}
    try:
        time.sleep(1.0)
        for _, p, _, _ in nodes:
            cpu0[p.pid] = cpu_seconds(p.pid)
        t_start = time.monotonic()
        while time.monotonic() - t0 < a.duration:
            if render is None or render.poll() is not None:
                seed += 1
                kind = SCENARIOS[seed % len(SCENARIOS)]
                render = subprocess.Popen(
                    [str(b / "sim-bridge"), "render", "--scenario", kind, "--seed", str(seed), "--publish",
                     "--camera", "wheelchair", "--width", str(a.width), "--height", str(a.height),
                     "--listen", ep, "--prefix", prefix, "--lead-ms", "1500", "--ahead", "100000"],
                    stdout=log(f"render-{seed}"), stderr=subprocess.STDOUT, env=env)
            for exe, p, _, _ in nodes:
                if p.poll() is not None:
                    raise SystemExit(f"{exe} exited with {p.returncode}; see {out}")
            time.sleep(0.2)
        wall = time.monotonic() - t_start
        rows = []
        for exe, p, rec, dw in nodes:
            rows.append({"event": "camera_cost", "bin": exe, "detect_width": dw, "width": a.width, "height": a.height,
                         "wall_s": round(wall, 1),
                         "cpu_share": round((cpu_seconds(p.pid) - cpu0[p.pid]) / wall, 4),
                         "vm_hwm_mb": vm_hwm_mb(p.pid)})
    finally:
        if render is not None and render.poll() is None:
            render.send_signal(signal.SIGTERM)
            render.wait(10)
        for _, p, _, _ in nodes:
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
        for _, p, _, _ in nodes:
            try:
                p.wait(15)
            except subprocess.TimeoutExpired:
                p.kill()
        for f in logs:
            f.close()
    ref = read_dump(nodes[0][2])
    for row, (_, _, rec, _) in zip(rows[1:], nodes[1:]):
        row["vs_first"] = compare(ref, read_dump(rec))
    for row, (_, _, rec, _) in zip(rows, nodes):
        try:
            st = json.loads((rec / "status.json").read_text())
            cam = st["camera"]
            t = cam["timings"]
            row.update({"frames": cam["frames"], "detections": cam["detections"], "dropped": cam["dropped"],
                        "errors": cam["errors"],
                        "decode_ms": {"mean": round(t["decode"]["mean_ms"], 3), "p99": round(t["decode"]["p99_ms"], 3)},
                        "detect_ms": {"mean": round(t["detect"]["mean_ms"], 3), "p99": round(t["detect"]["p99_ms"], 3)}})
        except (OSError, ValueError, KeyError) as e:
            row["status_error"] = str(e)
        if row.get("frames"):
            cpu = row["cpu_share"] * row["wall_s"]
            row["fps"] = round(row["frames"] / row["wall_s"], 1)
            row["cpu_ms_per_frame"] = round(cpu / row["frames"] * 1e3, 2)
        print(json.dumps(row), flush=True)


if __name__ == "__main__":
    main()
