#!/usr/bin/python3
"""How far apart two runs' tip paths are: the RMS of the cilia tips' x-z distance over the
times both files hold (t > 0), in mm and in % of the cilium length, overall and per time.

  scripts/tips_rms.py A B [--length-mm L] [--per-cilium T]

A and B are each a `metachron run` tips.csv (frame,time_s,cilium,x_m,y_m,z_m) or a
`build/bench/implicit_profile --tips` file (t_s, then x, z in mm per cilium). Times are matched
to 0.1 ms. --per-cilium T also prints each cilium's distance at time T (s). docs/solvers.md
uses it for the implicit-against-explicit tip figures.
"""
import argparse
import math
import sys


def load(path):
    """{(time rounded to 0.1 ms, cilium): (x_mm, z_mm)}"""
    tips = {}
    with open(path) as f:
        lines = [l for l in f.read().split('\n') if l]
    if not lines:
        sys.exit(f"tips_rms: {path}: empty")
    try:
        if lines[0].startswith('frame'):
            for l in lines[1:]:
                v = l.split(',')
                tips[(round(float(v[1]), 4), int(v[2]))] = (float(v[3]) * 1e3, float(v[5]) * 1e3)
        else:
            for l in lines:
                v = [float(x) for x in l.split(',')]
                for c in range((len(v) - 1) // 2):
                    tips[(round(v[0], 4), c + 1)] = (v[1 + 2 * c], v[2 + 2 * c])
    except (ValueError, IndexError) as e:
        sys.exit(f"tips_rms: {path}: not a tips file ({e})")
    return tips


def rms(a, b, keys):
    return math.sqrt(sum((a[k][0] - b[k][0]) ** 2 + (a[k][1] - b[k][1]) ** 2 for k in keys) / len(keys))


def main():
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('a')
    p.add_argument('b')
    p.add_argument('--length-mm', type=float, default=4.0, help='cilium length (default 4 mm, the decks\')')
    p.add_argument('--per-cilium', type=float, metavar='T')
    o = p.parse_args()
    a, b = load(o.a), load(o.b)
    keys = sorted(k for k in a if k in b and k[0] > 0)
    if not keys:
        sys.exit("tips_rms: the two files share no time after t = 0")
    times = sorted({k[0] for k in keys})
    r = rms(a, b, keys)
    print(f"{len(keys)} tips at {len(times)} times ({times[0]}-{times[-1]} s): "
          f"RMS {r:.3f} mm = {100 * r / o.length_mm:.1f} % of {o.length_mm:g} mm")
    for t in times:
        print(f"  t {t:.4f} s: {rms(a, b, [k for k in keys if k[0] == t]):.3f} mm")
    if o.per_cilium is not None:
        t = round(o.per_cilium, 4)
        for k in (k for k in keys if k[0] == t):
            print(f"  cilium {k[1]:2d}: {math.hypot(a[k][0] - b[k][0], a[k][1] - b[k][1]):.3f} mm")


if __name__ == '__main__':
    main()
