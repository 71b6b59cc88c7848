#!/usr/bin/env python3
"""First, middle and last samples of a soak.sh rss.csv, and each process's RSS slope in MB per 1000 keyframes
(least squares against the keyframes in the map server's store), over the whole run and over its second half.
usage: scripts/soak_summary.py build/soak/rss.csv"""
import csv
import sys


def main(path):
    rows = [r for r in csv.DictReader(open(path)) if r["stored_keyframes"]]
    if len(rows) < 3:
        sys.exit(f"{path}: fewer than 3 samples with a keyframe count")

    def line(r):
        return (f"t {r['t_s']} s, data {r['data_s']} s, {r['stored_keyframes']} keyframes: odometry "
                f"{r['odometry_mb']} MB, map server {r['map_server_mb']} MB, loop server {r['loop_server_mb']} MB")

    for name, r in (("first", rows[0]), ("middle", rows[len(rows) // 2]), ("last", rows[-1])):
        print(f"{name}: {line(r)}")
    top = max(float(r["stored_keyframes"]) for r in rows)

    def slope(column, lo):
        pts = [(float(r["stored_keyframes"]), float(r[column])) for r in rows if float(r["stored_keyframes"]) >= lo]
        mx = sum(x for x, _ in pts) / len(pts)
        my = sum(y for _, y in pts) / len(pts)
        sxx = sum((x - mx) ** 2 for x, _ in pts)
        return float("nan") if sxx == 0 else sum((x - mx) * (y - my) for x, y in pts) / sxx * 1000

    for column in ("odometry_mb", "map_server_mb", "loop_server_mb"):
        print(f"{column}: {slope(column, 0):.1f} MB per 1000 keyframes over the run, "
              f"{slope(column, top / 2):.1f} over its second half ({top / 2:.0f} to {top:.0f} keyframes)")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "build/soak/rss.csv")
