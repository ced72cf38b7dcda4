#!/usr/bin/env python3
"""Watches the host's wall clock against its monotonic clock and appends one
line per step (`<unix time s> <step ms>`) to FILE until killed.

A slew (NTP adjusting the rate) moves both clocks alike and is not a step;
a step (NTP setting the time, a VM resumed and corrected) moves only the
wall clock. Every agent of this project lives on the wall clock, so a step
in the middle of a live test voids that run; scripts/test.sh uses this file
to tell such a run from a failure of the system under test.

Usage: scripts/host-clock-watch.py FILE [--threshold-ms 100] [--period-s 0.2]
"""

import argparse
import time


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("file")
    ap.add_argument("--threshold-ms", type=float, default=100.0)
    ap.add_argument("--period-s", type=float, default=0.2)
    a = ap.parse_args()
    last = time.time_ns() - time.monotonic_ns()
    # Bounded: at most a day of watching (the test run is far shorter).
    for _ in range(int(86400 / a.period_s)):
        time.sleep(a.period_s)
        now = time.time_ns() - time.monotonic_ns()
        step_ms = (now - last) / 1e6
        if abs(step_ms) > a.threshold_ms:
            with open(a.file, "a") as f:
                f.write(f"{time.time():.1f} {step_ms:.1f}\n")
        last = now


if __name__ == "__main__":
    main()
