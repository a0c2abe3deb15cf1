#!/usr/bin/env python3
"""Fits the fixes' error model (pipeline/fix_error_model.h) on calibration data.

    tools/fix_error_model.py [--single-frame FRAME_ERRORS_CSV] RUN_DIR [RUN_DIR ...]

Each RUN_DIR is a finished `pidloc run` folder (fixes.csv, ground_truth.txt) of a calibration
drive: one that the reported results never use. For every fix PIDLoc measured from a prediction
within --max-start metres of the truth it takes the prediction's error e_p and the fix's error
e_m, and fits
    e_m = s e_p + n                         (the echo slope s, pooled over x and y; s_yaw for yaw)
then the residuals' mean squared whitened error kappa (n / sigma, sigma the fix's own 1-sigma),
and their integrated correlation time tau = 1 + 2 sum_k rho(k) over consecutive fixes of a run
(the sum stops at the first lag whose correlation is not positive). It prints the three
localization keys of configs/run.yaml: echo_slope_xy, echo_slope_yaw and covariance_inflation
(kappa tau).

Inside the loop a prediction carries the earlier fixes' errors, and those are correlated with
the next fix's, so a slope fitted on loop fixes mixes the echo with that correlation. With
--single-frame (the frame_errors.csv of `pidloc eval --split calib --plot DIR`: independent
uniform starts on the calibration areas) the slopes come from there instead, and the loop runs
give only kappa and tau.
"""
import argparse
import csv
import math
import os
import sys


def wrap(a):
    return (a + 180.0) % 360.0 - 180.0


def truth_poses(run):
    """x, y, yaw (deg) per frame from ground_truth.txt (KITTI rows, map frame)."""
    poses = []
    with open(os.path.join(run, "ground_truth.txt")) as f:
        for line in f:
            v = [float(x) for x in line.split()]
            if len(v) != 12:
                continue
            poses.append((v[3], v[7], math.degrees(math.atan2(v[4], v[0]))))
    return poses


def read_fixes(run, max_start):
    path = os.path.join(run, "fixes.csv")
    truth = truth_poses(run)
    rows = []
    with open(path) as f:
        for r in csv.DictReader(f):
            if not r["measured_x"]:
                continue
            k = int(r["frame"])
            if "true_x" in r and r["true_x"]:
                t = (float(r["true_x"]), float(r["true_y"]), float(r["true_yaw_deg"]))
            elif k < len(truth):
                t = truth[k]
            else:
                continue
            p = (float(r["predicted_x"]), float(r["predicted_y"]), float(r["predicted_yaw_deg"]))
            m = (float(r["measured_x"]), float(r["measured_y"]), float(r["measured_yaw_deg"]))
            ep = (p[0] - t[0], p[1] - t[1], wrap(p[2] - t[2]))
            em = (m[0] - t[0], m[1] - t[1], wrap(m[2] - t[2]))
            if math.hypot(ep[0], ep[1]) > max_start:
                continue
            sigma = (float(r["sigma_x"]), float(r["sigma_y"]), float(r["sigma_yaw_deg"]))
            rows.append((ep, em, sigma))
    if not rows:
        sys.exit(f"{path}: no measured fix with a prediction within {max_start} m")
    return rows


def slope(pairs):
    num = sum(a * b for a, b in pairs)
    den = sum(a * a for a, _ in pairs)
    return num / den if den > 0 else 0.0


def correlation_time(series, max_lag=30):
    """tau = 1 + 2 sum rho(k) of the pooled series (each a run's whitened residuals)."""
    var = sum(x * x for s in series for x in s) / max(1, sum(len(s) for s in series))
    tau = 1.0
    for lag in range(1, max_lag + 1):
        prod = [s[i] * s[i + lag] for s in series for i in range(len(s) - lag)]
        if not prod:
            break
        rho = sum(prod) / len(prod) / var
        if rho <= 0.0:
            break
        tau += 2.0 * rho
    return tau


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--single-frame", help="frame_errors.csv of pidloc eval on a calibration split")
    ap.add_argument("--max-start", type=float, default=10.0,
                    help="m; fixes whose prediction was further off are left out (default 10)")
    args = ap.parse_args()
    runs = [read_fixes(r, args.max_start) for r in args.runs]
    fixes = [f for run in runs for f in run]
    if args.single_frame:
        with open(args.single_frame) as f:
            rows = list(csv.DictReader(f))
        s_xy = slope([(float(r["start_error_" + a + "_m"]), float(r["error_" + a + "_m"]))
                      for r in rows for a in ("x", "y")])
        s_yaw = slope([(float(r["start_error_yaw_deg"]), float(r["error_yaw_deg"])) for r in rows])
        print(f"slopes from {len(rows)} single-frame estimates ({args.single_frame})")
    else:
        s_xy = slope([(ep[i], em[i]) for ep, em, _ in fixes for i in (0, 1)])
        s_yaw = slope([(ep[2], em[2]) for ep, em, _ in fixes])
    s_xy, s_yaw = min(max(s_xy, 0.0), 0.95), min(max(s_yaw, 0.0), 0.95)
    gains = (s_xy, s_xy, s_yaw)

    def whitened(run, axis):
        return [(em[axis] - gains[axis] * ep[axis]) / sigma[axis] for ep, em, sigma in run]

    kappa_axis = [sum(w * w for run in runs for w in whitened(run, a)) / len(fixes) for a in range(3)]
    kappa = sum(kappa_axis) / 3.0
    tau = correlation_time([whitened(run, a) for run in runs for a in (0, 1)])
    tau_yaw = correlation_time([whitened(run, 2) for run in runs])
    print(f"{len(fixes)} fixes from {len(runs)} run(s), predictions within {args.max_start:g} m")
    print(f"echo slope: x-y {s_xy:.3f}, yaw {s_yaw:.3f}")
    print(f"residuals' mean squared whitened error: x {kappa_axis[0]:.2f}, y {kappa_axis[1]:.2f}, "
          f"yaw {kappa_axis[2]:.2f} (kappa {kappa:.2f})")
    print(f"correlation time over consecutive fixes: x-y {tau:.2f}, yaw {tau_yaw:.2f}")
    print("configs/run.yaml, localization:")
    print(f"  echo_slope_xy: {s_xy:.2f}")
    print(f"  echo_slope_yaw: {s_yaw:.2f}")
    print(f"  covariance_inflation: {max(1.0, kappa * max(tau, tau_yaw)):.1f}")


if __name__ == "__main__":
    main()
