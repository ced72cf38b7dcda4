#!/usr/bin/env python3
"""The published analysis pipeline, faithfully in pandas/numpy, as described
in /work/shared/reference/published-pipeline.md: per-source danger, distance
fusion, danger fusion, voting, RMSE against the tracker. Used only as the
baseline of the start-up/evaluate timing (`wheelchair evaluate` must be at
least 100x faster as a whole process); not part of the test suite.

Usage: published_pipeline.py pre_fusion_data.csv
"""
import sys

import numpy as np
import pandas as pd

K, EPS, THRESHOLD = 0.1, 0.6, 1.0


def v_hat(v):
    return np.where(v <= 0.05, 0.0, np.where(v >= 0.5, 1.0, (v - 0.05) / 0.45))


def a_hat(a):
    return np.select(
        [a <= -10, a <= -1, a <= 1, a <= 10],
        [-1.0, (a + 1) / 9, 0.0, (a - 1) / 9],
        default=1.0,
    )


def danger(d, v, a):
    x = d + 1e-6
    with np.errstate(divide="ignore", invalid="ignore"):
        f = np.where(x <= 0, 0.0, 1.0 / np.log(x + EPS))
    g = (v_hat(v) + K * a_hat(a)) * f
    return pd.Series(np.where(np.isnan(d) | np.isnan(v) | np.isnan(a), np.nan, g))


def rmse(g, ref):
    first = g.first_valid_index()
    if first is None:
        return float("nan")
    e = (g.loc[first:] - ref.loc[first:]).dropna()
    return float(np.sqrt((e**2).mean()))


def main(path):
    df = pd.read_csv(path)
    t = df.iloc[:, 0].to_numpy()
    srcs = {"wheelchair": "AW camera", "drone": "Drone camera", "range": "Range sensors"}
    g_tracker = danger(
        df["distance_tracker"], df["speed_tracker"], df["acceleration_tracker"]
    )
    g = {}
    for s, label in srcs.items():
        g[s] = danger(df[f"distance_{s}"], df[f"speed_{s}"], df[f"acceleration_{s}"])
        print(f"{label:<16} RMSE {rmse(g[s], g_tracker):.4f}")
    # Distance fusion.
    d_f = df[[f"distance_{s}" for s in srcs]].mean(axis=1, skipna=True)
    flags = df[[f"{s}_data" for s in srcs]].astype(bool).any(axis=1)
    inst = np.flatnonzero(flags.to_numpy())
    v_f = pd.Series(np.nan, index=df.index)
    a_f = pd.Series(np.nan, index=df.index)
    dv = d_f.iloc[inst].to_numpy()
    ti = t[inst]
    v = np.zeros(len(inst))
    a = np.zeros(len(inst))
    for j in range(1, len(inst)):
        dt = ti[j] - ti[j - 1]
        v[j] = np.clip(-(dv[j] - dv[j - 1]) / dt, 0.0, 3.5) if dt > 0 else 0.0
        a[j] = -(v[j] - v[j - 1]) / dt if dt > 0 else 0.0
    v_f.iloc[inst] = v
    a_f.iloc[inst] = a
    v_f, a_f = v_f.ffill(), a_f.ffill()
    g_df = danger(d_f, v_f, a_f).rolling(20, min_periods=20).mean()
    print(f"{'Distance fusion':<16} RMSE {rmse(g_df, g_tracker):.4f}")
    # Danger fusion.
    g_dd = pd.concat([g[s] for s in srcs], axis=1).mean(axis=1, skipna=True)
    g_dd = g_dd.rolling(20, min_periods=20).mean()
    print(f"{'Danger fusion':<16} RMSE {rmse(g_dd, g_tracker):.4f}")
    # Voting fusion: safe when two of three vote safe (undefined: not safe).
    votes = sum((g[s] < THRESHOLD).astype(int) for s in srcs)
    wait = votes < 2
    truth_wait = g_tracker >= THRESHOLD
    ok = g_tracker.notna()
    acc = float((wait[ok] == truth_wait[ok]).mean())
    print(f"{'Voting fusion':<16} accuracy {acc:.3f}")


if __name__ == "__main__":
    main(sys.argv[1])
