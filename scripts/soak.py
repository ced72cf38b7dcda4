#!/usr/bin/env python3
"""Soak run: the whole live system at full rates for DURATION seconds.

Starts the wheelchair and drone agents, both camera nodes
(`crossing-camera run --robot wheelchair|drone --camera zenoh`), a
`sim-bridge record` listener, and loops simulated scenarios with a new seed
each time: `sim-bridge simulate --publish` (RSU 10 Hz, truth) with
`sim-bridge render --publish` on the same clock (both cameras 30 Hz, real
frames through the vision pipeline). Each minute and at the end it prints one
JSON line: RSS and CPU per process (/proc), decision gaps and worst tick
lateness (from the listener), recording bytes on disk, and the safety metric
(crossing_core::safety via `sim-bridge score` on the wheelchair's own
recording). The last line, `soak_result`, says whether the targets held:
RSS flat within 10 %, read 5 times a second, of its value once both the
first minute and each agent recording's first closed segment (from which
on a recorder holds its zstd context) are past, 0 decision gaps, 0 unsafe CROSS,
recordings within the retention limit.

A gap in the tick numbers is excused only when this script itself saw the
host's wall clock step (wall minus monotonic time changing by more than
100 ms, as when NTP steps a freshly booted machine): the agent's ticks live
on the wall clock, so a forward step skips tick numbers (the decider answers
it with a `clock_fault` WAIT) without any decision being missed in real
time. The gap must match the measured step's size within 20 ticks; such
gaps are reported as `clock_step_gaps`, the steps as `host_clock_steps`.

`--width`/`--height` set the rendered frames' size (default 1280x720;
the robots' own stream is 640x360); the camera nodes get the renderer's
focal length for it, and `--detect-width N` sets their
`vision.detect_width`. Per process the report gives RSS, its peak
(VmHWM) and CPU share of one core since the previous report; per camera
node also the frames it processed per second of that period (`fps`, below
30 while the renderer prepares the next scenario) and its CPU time per
frame (`cpu_ms_per_frame`: times 30 frames/s, its share at a steady 30).

Usage: scripts/soak.py DURATION_S [--out DIR] [--bin target/release]
       [--width 640 --height 360] [--detect-width N]
Exit status 0 when every target held, 1 otherwise.
"""

import argparse
import itertools
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from proc_stats import free_port, proc_stats, vm_hwm_mb, write_syscalls

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ["passing", "braking", "accelerating", "stop_and_go", "far_start", "two_cars"]
RETENTION_BYTES = 1 << 30  # the default [record] retention_bytes, per stream


def recorded_gaps(d):
    """The gaps between consecutive decisions of the wheelchair's own
    recording (plain and .zst segments, in order): ([missing ticks of each
    gap], decisions)."""
    ticks = []
    for f in sorted(Path(d).glob("*.jsonl*")):
        if f.name.endswith(".zst"):
            text = subprocess.run(["zstd", "-dc", str(f)], capture_output=True, text=True).stdout
        else:
            text = f.read_text()
        for line in text.splitlines():
            try:
                ticks.append(json.loads(line)["tick"])
            except (ValueError, KeyError, TypeError):
                pass
    return [b - a - 1 for a, b in zip(ticks, ticks[1:]) if b > a + 1], len(ticks)


def split_clock_step_gaps(gaps, host_steps):
    """(gaps not explained by a host clock step, gaps explained by one): a
    forward step of S ms explains one gap of S/10 ticks, give or take 20."""
    steps = [ms for _, ms in host_steps if ms > 0]
    plain, stepped = [], []
    for g in gaps:
        match = next((ms for ms in steps if abs(ms / 10 - g) <= 20), None)
        if match is None:
            plain.append(g)
        else:
            steps.remove(match)
            stepped.append(g)
    return plain, stepped


def first_segments_closed(out):
    """Whether each agent recording has closed (and compressed) its first
    segment: a recorder holds its zstd context from then on, so that is
    where the RSS baseline is taken."""
    streams = ["wheelchair/inputs", "wheelchair/decisions", "drone/inputs"]
    return all(any((out / s).glob("*.jsonl.zst")) for s in streams)


def dir_bytes(d):
    return sum(p.stat().st_size for p in Path(d).rglob("*") if p.is_file())


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("duration", type=float, help="seconds")
    ap.add_argument("--out", default=None, help="working directory (default: a fresh temp dir)")
    ap.add_argument("--bin", default=str(ROOT / os.environ.get("CARGO_TARGET_DIR", "target") / "release"))
    ap.add_argument("--every", type=float, default=60.0, help="report period (s)")
    ap.add_argument("--width", type=int, default=1280, help="rendered frame width (px)")
    ap.add_argument("--height", type=int, default=720, help="rendered frame height (px)")
    ap.add_argument("--detect-width", type=int, default=None, help="the camera nodes' vision.detect_width")
    a = ap.parse_args()
    b = Path(a.bin)
    out = Path(a.out or f"/tmp/crossing-soak-{os.getpid()}")
    out.mkdir(parents=True, exist_ok=True)
    prefix = f"soak-{os.getpid()}"
    w_ep = f"tcp/127.0.0.1:{free_port()}"
    d_ep = f"tcp/127.0.0.1:{free_port()}"
    env = dict(os.environ, RUST_LOG=os.environ.get("RUST_LOG", "warn"))
    logs = []

    def start(name, args, stdout=None):
        log = open(out / f"{name}.log", "w")
        logs.append(log)
        return subprocess.Popen([str(b / args[0])] + args[1:], stdout=stdout or log, stderr=log, env=env)

    net_w = ["--prefix", prefix, "--connect", w_ep]
    cam_cfg = out / "camera.toml"
    focal = a.width / 2 / math.tan(math.radians(60))  # the renderer's 120° field of view
    cam_cfg.write_text(("" if a.detect_width is None else f"[vision]\ndetect_width = {a.detect_width}\n")
                       + f"[vision.distance]\nfocal_px = {focal}\nobject_width_m = 0.24\n")
    cam = ["--config", str(cam_cfg)]
    procs = {
        "wheelchair": start("wheelchair", ["wheelchair", "run", "--listen", w_ep, "--prefix", prefix,
                                           "--record", str(out / "wheelchair")]),
        "drone": start("drone", ["drone", "run", "--listen", d_ep, "--connect", w_ep, "--prefix", prefix,
                                 "--record", str(out / "drone")]),
        "camera-wheelchair": start("camera-wheelchair", ["crossing-camera", "run", "--robot", "wheelchair",
                                                         "--camera", "zenoh", "--record",
                                                         str(out / "camera-wheelchair")] + cam + net_w),
        "camera-drone": start("camera-drone", ["crossing-camera", "run", "--robot", "drone", "--camera", "zenoh",
                                               "--record", str(out / "camera-drone"),
                                               "--prefix", prefix, "--connect", d_ep] + cam),
    }
    listener = start("listener", ["sim-bridge", "record", "--out", str(out / "listener"),
                                  "--stats-every", "5"] + net_w, stdout=subprocess.PIPE)
    os.set_blocking(listener.stdout.fileno(), False)
    listened = {"gaps": 0, "worst_late_ms": 0.0, "decisions": 0}
    buf = b""

    def read_listener():
        nonlocal buf
        try:
            chunk = listener.stdout.read()
        except (OSError, ValueError):
            chunk = None
        if chunk:
            buf += chunk
        *lines, buf = buf.split(b"\n")
        for line in lines:
            try:
                v = json.loads(line)
            except ValueError:
                continue
            if isinstance(v, dict) and v.get("event") == "record_stats":
                listened.update(v)

    seeds = itertools.count(1)
    started = [0]  # scenarios started
    feed = []  # the running scenario: (simulate, render)

    def next_scenario():
        seed = next(seeds)
        started[0] = seed
        kind = SCENARIOS[seed % len(SCENARIOS)]
        base = out / f"base-{seed}.jsonl"
        base.unlink(missing_ok=True)
        sim_net = ["--prefix", prefix, "--connect", w_ep, "--connect", d_ep]
        # Frames first: render waits for the simulation's replay_start line.
        r = start(f"render-{seed % 2}", ["sim-bridge", "render", "--scenario", kind, "--seed", str(seed),
                                         "--publish", "--base-file", str(base),
                                         "--width", str(a.width), "--height", str(a.height)] + sim_net)
        s = subprocess.Popen([str(b / "sim-bridge"), "simulate", "--scenario", kind, "--seed", str(seed),
                              "--publish", "--lead-ms", "2000"] + sim_net,
                             stdout=open(base, "w"), stderr=open(out / f"simulate-{seed % 2}.log", "w"), env=env)
        return [s, r]

    t0 = time.monotonic()
    # The host's wall clock against its monotonic clock: a change is a step.
    wall_minus_mono = time.time_ns() - time.monotonic_ns()
    host_steps = []  # [elapsed s, step ms]

    def watch_host_clock():
        nonlocal wall_minus_mono
        now = time.time_ns() - time.monotonic_ns()
        if abs(now - wall_minus_mono) > 100_000_000:
            host_steps.append([round(time.monotonic() - t0, 1), round((now - wall_minus_mono) / 1e6, 1)])
        wall_minus_mono = now
    baseline = {}  # RSS once minute 1 and the agents' first closed segments are past
    worst_growth = {}

    def watch_rss():
        """Takes each process's RSS baseline once minute 1 and the agents'
        first closed segments are past, and its largest change from it
        after (read with every pass of the main loop, 5 a second)."""
        el = time.monotonic() - t0
        ready = bool(baseline) or (el >= 60 and first_segments_closed(out))
        for name, p in procs.items():
            st = proc_stats(p.pid)
            if st is None or not (ready or name in baseline):
                continue
            rss = st[0]
            base = baseline.setdefault(name, rss)
            worst_growth[name] = max(worst_growth.get(name, 0.0), abs(rss / base - 1))
    cpu_prev = {}
    frames_prev = {}
    rows = []

    def camera_frames(name):
        """Frames the camera node has processed (its status.json, written each second)."""
        try:
            return json.loads((out / name / "status.json").read_text())["camera"]["frames"]
        except (OSError, ValueError, KeyError):
            return None
    failed_exit = []

    def safety():
        w = out / "wheelchair"
        r = subprocess.run([str(b / "sim-bridge"), "score", str(w / "decisions"), "--truth", str(w / "inputs")],
                           capture_output=True, text=True, env=env, timeout=600)
        for line in r.stdout.splitlines():
            if '"unsafe_cross_ticks"' in line:
                return json.loads(line)
        return {"error": (r.stderr or r.stdout)[-400:]}

    def report(final=False):
        el = time.monotonic() - t0
        read_listener()
        per = {}
        for name, p in procs.items():
            st = proc_stats(p.pid)
            if st is None:
                per[name] = {"alive": False}
                continue
            rss, cpu = st
            prev = cpu_prev.get(name, (0.0, 0.0))
            cpu_prev[name] = (cpu, el)
            share = (cpu - prev[0]) / max(el - prev[1], 1e-9)
            per[name] = {"rss_mb": round(rss / 2**20, 1), "vm_hwm_mb": vm_hwm_mb(p.pid),
                         "cpu_s": round(cpu, 1), "cpu_share": round(share, 3),
                         "write_syscalls": write_syscalls(p.pid)}
            frames = camera_frames(name) if name.startswith("camera-") else None
            if frames is not None:
                n = frames - frames_prev.get(name, 0)
                frames_prev[name] = frames
                per[name]["fps"] = round(n / max(el - prev[1], 1e-9), 1)
                per[name]["cpu_ms_per_frame"] = round((cpu - prev[0]) / n * 1e3, 2) if n else None
            if name in baseline:
                per[name]["rss_vs_baseline"] = round(rss / baseline[name] - 1, 3)
        rec = {k: dir_bytes(out / k) for k in ["wheelchair", "drone"]}
        row = {"event": "soak_final" if final else "soak_minute", "elapsed_s": round(el, 1),
               "procs": per, "listener_missing_ticks": listened["gaps"], "decisions_heard": listened["decisions"],
               "worst_tick_lateness_ms": listened["worst_late_ms"], "record_bytes": rec,
               "record_bytes_per_s": round(sum(rec.values()) / max(el, 1e-9), 1),
               "scenarios": started[0]}
        row["safety"] = safety()
        rows.append(row)
        print(json.dumps(row), flush=True)

    next_report = t0 + a.every
    try:
        while time.monotonic() - t0 < a.duration:
            if not feed or all(p.poll() is not None for p in feed):
                for p in feed:
                    if p.returncode not in (0, None):
                        failed_exit.append(p.args[1:3] + [p.returncode])
                feed = next_scenario()
            for name, p in procs.items():
                if p.poll() is not None:
                    raise SystemExit(f"{name} exited with {p.returncode}; see {out}/{name}.log")
            read_listener()
            watch_host_clock()
            watch_rss()
            if time.monotonic() >= next_report:
                report()
                next_report += a.every
            time.sleep(0.2)
    finally:
        for p in feed:
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
        for p in feed:
            try:
                p.wait(10)
            except subprocess.TimeoutExpired:
                p.kill()
    # Final figures while everything still runs, then stop (agents flush).
    time.sleep(1.0)
    read_listener()
    listener.send_signal(signal.SIGTERM)
    try:
        listener.wait(30)
    except subprocess.TimeoutExpired:
        listener.kill()
    read_listener()
    for p in procs.values():
        p.send_signal(signal.SIGTERM)
    for n, p in procs.items():
        try:
            p.wait(30)
        except subprocess.TimeoutExpired:
            p.kill()
            failed_exit.append([n, "hung at stop"])
    report(final=True)
    final = rows[-1]
    last_minute = next((r for r in reversed(rows) if r["event"] == "soak_minute"), final)
    retention_ok = all(v <= 2 * RETENTION_BYTES for v in final["record_bytes"].values())
    status = {}
    for n in ["wheelchair", "drone"]:
        try:
            status[n] = json.loads((out / n / "status.json").read_text())
        except (OSError, ValueError):
            status[n] = {}
    unsafe = final["safety"].get("unsafe_cross_ticks")
    watch_host_clock()
    gaps, n_decisions = recorded_gaps(out / "wheelchair" / "decisions")
    plain_gaps, step_gaps = split_clock_step_gaps(gaps, host_steps)
    result = {
        "event": "soak_result",
        "duration_s": final["elapsed_s"],
        "rss_growth_after_baseline": {k: round(v, 3) for k, v in worst_growth.items()},
        "rss_flat": bool(worst_growth) and all(v <= 0.10 for v in worst_growth.values()),
        "decision_gaps": sum(plain_gaps),
        "clock_step_gaps": sum(step_gaps),
        "host_clock_steps": host_steps,
        "recorded_decisions": n_decisions,
        "listener_missing_ticks": final["listener_missing_ticks"],
        "worst_tick_lateness_ms": final["worst_tick_lateness_ms"],
        "unsafe_cross_ticks": unsafe,
        "needless_wait_share": final["safety"].get("needless_wait_share"),
        "needless_causes": final["safety"].get("needless_causes"),
        "record_bytes": final["record_bytes"],
        "record_bytes_per_s": final["record_bytes_per_s"],
        "retention_ok": retention_ok,
        "record_dropped": {n: status[n].get("record_dropped") for n in status},
        "record_errors": {n: status[n].get("record_errors") for n in status},
        "wheelchair_published": status["wheelchair"].get("published"),
        "frame_size": f"{a.width}x{a.height}",
        # Per process over the last report period while everything ran.
        "cost": {n: {k: v for k in ("cpu_share", "rss_mb", "vm_hwm_mb", "fps", "cpu_ms_per_frame")
                     if (v := last_minute["procs"][n].get(k)) is not None}
                 for n in last_minute["procs"]},
        "feed_failures": failed_exit,
        "out": str(out),
    }
    ok = (result["rss_flat"] or final["elapsed_s"] < 90) and result["decision_gaps"] == 0 \
        and unsafe == 0 and retention_ok and not failed_exit
    result["ok"] = ok
    print(json.dumps(result), flush=True)
    for log in logs:
        log.close()
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
