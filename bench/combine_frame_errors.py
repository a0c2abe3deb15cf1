#!/usr/bin/env python3
"""The single-frame figures of several `pidloc eval --plot` runs together, from their
frame_errors.csv: for a split evaluated in parts side by side (one thread each), e.g. the first
and last halves of its file list. The definitions are eval's (trainer.cpp, refinement.cpp):
recall counts |error| <= the limit; the slope is the least-squares line of the final x and y
error components on the start's, pooled; "improved" counts final < start among starts > 1 m off.

Usage: bench/combine_frame_errors.py DIR/frame_errors.csv [...]
"""
import csv
import statistics
import sys


def figures(rows):
    n = len(rows)
    col = lambda name: [float(r[name]) for r in rows]
    position, yaw = col("position_m"), [abs(v) for v in col("yaw_deg")]
    lateral, longitudinal = [abs(v) for v in col("lateral_m")], [abs(v) for v in col("longitudinal_m")]
    start = col("start_position_m")
    starts = col("start_error_x_m") + col("start_error_y_m")
    finals = col("error_x_m") + col("error_y_m")
    ms, mf = statistics.mean(starts), statistics.mean(finals)
    cov = sum((a - ms) * (b - mf) for a, b in zip(starts, finals))
    var = sum((a - ms) ** 2 for a in starts)
    above = [(s, p) for s, p in zip(start, position) if s > 1.0]
    recall = lambda values, limit: sum(v <= limit for v in values) / n
    return {
        "frames": n,
        "mean_m": statistics.mean(position),
        "median_m": statistics.median(position),
        "lateral_recall_1m": recall(lateral, 1), "lateral_recall_5m": recall(lateral, 5),
        "longitudinal_recall_1m": recall(longitudinal, 1),
        "longitudinal_recall_5m": recall(longitudinal, 5),
        "yaw_median_deg": statistics.median(yaw), "yaw_recall_1deg": recall(yaw, 1),
        "slope": cov / var,
        "improved_above_1m": sum(p < s for s, p in above) / len(above),
        "far_10m_fraction": sum(p >= 10 for p in position) / n,
        "latency_median_ms": statistics.median(col("latency_ms")),
    }


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    rows = []
    for path in sys.argv[1:]:
        with open(path) as f:
            rows += list(csv.DictReader(f))
    for name, value in figures(rows).items():
        print(f"{name:24s} {value:.4f}" if isinstance(value, float) else f"{name:24s} {value}")


if __name__ == "__main__":
    main()
