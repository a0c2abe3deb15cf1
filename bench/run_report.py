#!/usr/bin/env python3
"""The tables of bench/run_report.sh, from `pidloc run` output folders.

  run_report.py override CONFIG OUT section.key=value ...   a copy of CONFIG with keys replaced
  run_report.py tables --drives RUN... [--kidnapped RUN...] [--gap RUN START_M LENGTH_M]
                       [--burst RUN...] [--rate RUN...]

The kidnapped and gap runs also get a table of their relocalization searches (searches.csv).

Every figure is the horizontal (east, north) error against the run's ground truth.
"""
import argparse
import csv
import json
import math
import statistics
import sys


def positions(path):
    return [(float(l.split()[3]), float(l.split()[7])) for l in open(path) if l.strip()]


def errors(run, estimate):
    truth = positions(f"{run}/ground_truth.txt")
    est = positions(f"{run}/{estimate}.txt")
    travelled, d = [0.0], 0.0
    for a, b in zip(truth, truth[1:]):
        d += math.dist(a, b)
        travelled.append(d)
    return [math.dist(a, b) for a, b in zip(truth, est)], travelled


def name(run):
    return run.rstrip("/").split("/")[-1]


def first_within(err, travelled, limit, since=0.0):
    """Distance travelled (from `since`) after which the error stays below `limit` for 50 m."""
    for i, (e, s) in enumerate(zip(err, travelled)):
        if s < since or e > limit:
            continue
        j = i
        while j < len(err) and travelled[j] - s < 50.0 and err[j] <= limit:
            j += 1
        if j == len(err) or travelled[j] - s >= 50.0:
            return s - since
    return math.inf


def at(err, travelled, distance):
    for e, s in zip(err, travelled):
        if s >= distance:
            return e
    return math.nan


def distance(metres):
    return "never" if math.isinf(metres) else f"{metres:.0f} m"


def odometry_nees(m, key):
    """The odometry's NEES over 1, 10 and 100 frames (3 when honest): `key` is
    translation_nees_mean or rotation_nees_mean."""
    stretches = m.get("odometry_consistency")
    if not stretches:
        return "-"
    return " / ".join("%.2f" % s[key] if s.get(key) is not None else "-" for s in stretches)


def axes_nees(c):
    """The online NEES of each axis alone (along / across / yaw; 1 when honest)."""
    keys = ("nees_along_mean", "nees_across_mean", "nees_yaw_mean")
    if any(c.get(k) is None for k in keys):
        return "-"
    return " / ".join("%.2f" % c[k] for k in keys)


def drives_table(runs):
    print("| drive | frames | odometry | fused | online | fused ≤ odo | online ≤ odo | "
          "online NEES | along / across / yaw | cov. 95 % | odometry NEES 1 / 10 / 100 frames: "
          "translation | rotation | losses / recoveries / re-anchored | frames/s |")
    print("| --- | ---: | ---: | ---: | ---: | :---: | :---: | ---: | ---: | ---: | ---: | ---: | "
          ":---: | ---: |")
    fused_all, nees_sum, nees_frames, ok = [], 0.0, 0, True
    for run in runs:
        m = json.load(open(f"{run}/metrics.json"))
        f, o, n = (m[k]["ape_horizontal_m"]["rmse"] for k in ("fused", "online", "odometry"))
        c = m["online_consistency"]
        r = m["relocalization"]
        fused_all.append(f)
        nees_sum += c["nees_mean"] * c["frames"]
        nees_frames += c["frames"]
        ok = ok and f <= n and o <= n
        print(f"| {name(run)} | {m['frames']} | {n:.2f} m | {f:.2f} m | {o:.2f} m | "
              f"{'yes' if f <= n else '**no**'} | {'yes' if o <= n else '**no**'} | "
              f"{c['nees_mean']:.2f} | {axes_nees(c)} | {c['coverage_95']:.2f} | "
              f"{odometry_nees(m, 'translation_nees_mean')} | "
              f"{odometry_nees(m, 'rotation_nees_mean')} | "
              f"{len(r['losses'])} / {len(r['recoveries'])} / {len(r.get('reanchors', []))} | "
              f"{m['timings']['frames_per_second']:.0f} |")
    print(f"\nfused ≤ odometry (smoothed and online) on every drive: {'yes' if ok else 'NO'}; "
          f"fused median {statistics.median(fused_all):.2f} m, worst {max(fused_all):.2f} m; "
          f"online x-y-yaw NEES over all {nees_frames} frames {nees_sum / nees_frames:.2f}")


def kidnapped_table(runs):
    print("\n| kidnapped start | start error (x-y, yaw) | recovered at | online < 1.5 m (for 50 m) from | "
          "online at 300 m | fused at 300 m | online median after 300 m |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: |")
    for run in runs:
        m = json.load(open(f"{run}/metrics.json"))
        err, s = errors(run, "online")
        fused, _ = errors(run, "fused")
        rec = m["relocalization"]["recoveries"]
        after = [e for e, d in zip(err, s) if d >= 300.0]
        start = m["initial_fix"]
        print(f"| {name(run)} | {math.hypot(start['error_x_m'], start['error_y_m']):.1f} m, "
              f"{abs(start['error_yaw_deg']):.0f}° | "
              f"{'%.0f m' % rec[0]['distance_m'] if rec else 'never'} | "
              f"{distance(first_within(err, s, 1.5))} | {at(err, s, 300.0):.2f} m | "
              f"{at(fused, s, 300.0):.2f} m | "
              f"{statistics.median(after) if after else math.nan:.2f} m |")


def searches_table(runs):
    """What the wide model's searches did while lost: a search is useful only if it lands closer
    to the truth than it started, and the window takes it only if it passes the gate. Across the
    true heading is where the wide model is good; along it a search counts only where its probes
    agreed (relocalization.h). A search taken for a look-alike is not given to the window; the
    table says how many of those really were more than 4 m off across the road."""
    print("\n| searches of | searches | accepted | start error (median) | found error (median) | "
          "across the road: start → found (median) | closer than their start | "
          "accepted but farther off than their start | placed along the road (closer there) | "
          "look-alikes (> 4 m off across) |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for run in runs:
        rows = [r for r in csv.DictReader(open(f"{run}/searches.csv")) if r["found_error_m"]]
        if not rows:
            print(f"| {name(run)} | 0 | | | | | | | | |")
            continue
        start = [float(r["start_error_m"]) for r in rows]
        found = [float(r["found_error_m"]) for r in rows]
        across = [(abs(float(r["start_across_error_m"])), abs(float(r["found_across_error_m"])))
                  for r in rows]
        accepted = [r["decision"] == "accepted" for r in rows]
        closer = sum(f < s0 for f, s0 in zip(found, start))
        worse = sum(a and f > s0 for a, f, s0 in zip(accepted, found, start))
        placed = [r for r in rows if r["along_observed"] == "1"]
        placed_closer = sum(abs(float(r["found_along_error_m"])) < abs(float(r["start_along_error_m"]))
                            for r in placed)
        lookalikes = [b for r, (_, b) in zip(rows, across)
                      if r["decision"] == "rejected_as_lookalike"]
        print(f"| {name(run)} | {len(rows)} | {sum(accepted)} | {statistics.median(start):.1f} m | "
              f"{statistics.median(found):.1f} m | "
              f"{statistics.median(a for a, _ in across):.1f} → "
              f"{statistics.median(b for _, b in across):.1f} m | {closer / len(rows):.2f} | "
              f"{worse / len(rows):.2f} | {len(placed)} ({placed_closer}) | "
              f"{len(lookalikes)} ({sum(b > 4.0 for b in lookalikes)}) |")


def gap_table(run, start, length):
    m = json.load(open(f"{run}/metrics.json"))
    err, s = errors(run, "online")
    end = start + length
    before = [e for e, d in zip(err, s) if d < start]
    print(f"\n| map gap | before it (median) | at its end | online < 1.5 m (for 50 m) after "
          f"its end | median 200 m on | losses / recoveries |")
    print("| --- | ---: | ---: | ---: | ---: | :---: |")
    later = [e for e, d in zip(err, s) if end + 200.0 <= d]
    r = m["relocalization"]
    print(f"| {name(run)}: {start:.0f}–{end:.0f} m | {statistics.median(before):.2f} m | "
          f"{at(err, s, end):.2f} m | {distance(first_within(err, s, 1.5, end))} | "
          f"{statistics.median(later) if later else math.nan:.2f} m | "
          f"{len(r['losses'])} / {len(r['recoveries'])} |")


def burst_table(runs):
    """Runs with an odometry fault injected (metrics.json's odometry_fault): how far the burst
    moved the odometry, how far the online estimate went, and how soon it was back."""
    print("\n| odometry burst | frames, per frame | online before (median 100 m) | "
          "odometry error across it | online at its end | online worst after | "
          "online < 1.5 m (for 50 m) after its end | "
          "fixes after it: accepted / gated out (100 m) | losses / recoveries |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | :---: |")
    for run in runs:
        m = json.load(open(f"{run}/metrics.json"))
        fault = m["odometry_fault"]
        first, last = fault["first_frame"], fault["first_frame"] + fault["frames"] - 1
        err, s = errors(run, "online")
        odo, _ = errors(run, "odometry")
        if last >= len(err):
            print(f"| {name(run)} | not reached ({len(err)} frames) | | | | | | | |")
            continue
        start, end = s[first], s[last]
        before = [e for e, d in zip(err, s) if start - 100.0 <= d < start]
        after = err[last:]
        fixes = [r for r in csv.DictReader(open(f"{run}/fixes.csv"))
                 if last < int(r["frame"]) and s[int(r["frame"])] < end + 100.0]
        decided = lambda d: sum(r["decision"] == d for r in fixes)
        r = m["relocalization"]
        print(f"| {name(run)}: frame {first} | {fault['frames']} × {fault['along_m']:.1f} m | "
              f"{statistics.median(before):.2f} m | {odo[first - 1]:.2f} → {odo[last]:.2f} m | "
              f"{err[last]:.2f} m | {max(after):.2f} m | "
              f"{distance(first_within(err, s, 1.5, end))} | "
              f"{decided('accepted')} / {decided('rejected_by_gate')} | "
              f"{len(r['losses'])} / {len(r['recoveries'])} |")


def rate_table(runs):
    """The longest stall is a tracker fix or a relocalization search, whichever took longest
    (runs from before metrics.json had longest_pidloc_stall_ms count the fixes only)."""
    print("\n| rate run | frames/s | PIDLoc per fix (median) | per search (median) | "
          "longest PIDLoc stall |")
    print("| --- | ---: | ---: | ---: | ---: |")
    ms = lambda s, k: "-" if not s or s.get(k) is None else f"{s[k]:.0f} ms"
    for run in runs:
        t = json.load(open(f"{run}/metrics.json"))["timings"]
        longest = t.get("longest_pidloc_stall_ms", (t["pidloc_ms"] or {}).get("max"))
        print(f"| {name(run)} | {t['frames_per_second']:.1f} | {ms(t['pidloc_ms'], 'median')} | "
              f"{ms(t.get('search_ms'), 'median')} | "
              f"{'-' if longest is None else '%.0f ms' % longest} |")


def override(config, out, assignments):
    import yaml  # python3-yaml; only this subcommand needs it

    data = yaml.safe_load(open(config)) or {}
    for a in assignments:
        key, value = a.split("=", 1)
        *sections, leaf = key.split(".")
        node = data
        for s in sections:
            node = node.setdefault(s, {})
        node[leaf] = yaml.safe_load(value)
    with open(out, "w") as f:
        yaml.safe_dump(data, f)


def main():
    if len(sys.argv) > 1 and sys.argv[1] == "override":
        override(sys.argv[2], sys.argv[3], sys.argv[4:])
        return
    p = argparse.ArgumentParser()
    p.add_argument("command", choices=["tables"])
    p.add_argument("--drives", nargs="+", required=True)
    p.add_argument("--kidnapped", nargs="*", default=[])
    p.add_argument("--gap", nargs=3)
    p.add_argument("--burst", nargs="*", default=[])
    p.add_argument("--rate", nargs="*", default=[])
    a = p.parse_args()
    drives_table(a.drives)
    if a.kidnapped:
        kidnapped_table(a.kidnapped)
    if a.gap:
        gap_table(a.gap[0], float(a.gap[1]), float(a.gap[2]))
    if a.kidnapped or a.gap:
        searches_table(a.kidnapped + ([a.gap[0]] if a.gap else []))
    if a.burst:
        burst_table(a.burst)
    if a.rate:
        rate_table(a.rate)


if __name__ == "__main__":
    main()
