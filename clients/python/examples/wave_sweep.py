#!/usr/bin/env python3
"""Crawl speed against the magnetization wave vector (the paper's Fig. 5b), over a daemon.

Starts from a crawling preset fetched from the daemon (GetPreset: no C++ build or data files on
this side), in the fast faithful mode (the decks' noise, multi-rate explicit step), submits one
job per wave vector and seed, and prints each wave vector's crawl per field cycle as the mean
and standard error over the seeds, as the jobs end.

    PYTHONPATH=build/python python3 clients/python/examples/wave_sweep.py --servers 127.0.0.1:50051

Cost: one 1.2-s field cycle of the 20-cilium crawler is about 5 min of one core (the default);
the paper's 12-s period (--period-s 12.0005) about 55 min per cycle (docs/solvers.md).
k is given as wavelengths in pitches: "6" is k = +pi/(6 d) (symplectic), "-6" k = -pi/(6 d)
(antiplectic, the reference "anti 6d"), "0" a uniform magnetization.
"""
import argparse
import json
import math
import os
import statistics
import sys

import metachron


def fast_faithful(spec, period_s, cycles):
    """The validated fast mode at period_s: multi-rate explicit, automatic step, the preset's noise."""
    spec.solver.method = spec.solver.EXPLICIT
    spec.solver.multi_rate = True
    spec.solver.time_step_s = 0
    spec.field.rotation_rate_deg_per_s = 360.0 / period_s
    spec.solver.duration_s = spec.field.start_time_s + cycles * period_s
    spec.output.frame_interval_s = period_s / 120


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--servers", default=os.environ.get("METACHRON_SERVER", "127.0.0.1:50051"),
                    help="comma-separated daemon addresses (jobs go to them in turn)")
    ap.add_argument("--preset", default="crawl-anti-6d", help="the crawling preset to start from")
    ap.add_argument("--wavelengths", default="-20,-10,-6,0,6,10,20",
                    help="wave vectors as signed wavelengths in pitches (0 = uniform); a list that starts "
                         "with a minus needs the = form: --wavelengths=-6,6")
    ap.add_argument("--theta0", type=float, default=90.0, help="angle of cilium 1, degrees")
    ap.add_argument("--period-s", type=float, default=1.2, help="field period, s (the paper's: 12.0005)")
    ap.add_argument("--cycles", type=int, default=1, help="field cycles per job")
    ap.add_argument("--seeds", default="1,2", help="noise seeds per wave vector (comma-separated)")
    ap.add_argument("--cilia", type=int, default=0, help="cilia count (0 = the preset's 20; fewer is faster)")
    ap.add_argument("--set", action="append", default=[], metavar="PATH=VALUE",
                    help="a spec override as the CLI's --set (after the fast mode), e.g. solver.threads=2")
    args = ap.parse_args()
    if args.period_s <= 0 or args.cycles < 1:
        ap.error("--period-s must be > 0 and --cycles >= 1")
    seeds = [int(s) for s in args.seeds.split(",")]
    addresses = args.servers.split(",")
    clients = [metachron.Client(a) for a in addresses]

    base = clients[0].preset(args.preset)
    if base.geometry.WhichOneof("source") != "carpet":
        ap.error(f"--preset {args.preset}: not a native carpet (use a crawl-* preset)")
    fast_faithful(base, args.period_s, args.cycles)
    if args.cilia:
        base.geometry.carpet.cilia_count = args.cilia
    for assignment in args.set:
        path, sep, value = assignment.partition("=")
        if not sep:
            ap.error(f"--set {assignment}: expected PATH=VALUE")
        try:
            value = json.loads(value)  # numbers and true/false as such; anything else as text
        except ValueError:
            pass
        metachron.set_path(base, path, value)
    if not any(a.startswith("solver.duration_s=") for a in args.set):  # the field's start may have moved
        base.solver.duration_s = base.field.start_time_s + args.cycles * args.period_s
    d = base.geometry.carpet.pitch_m

    jobs, label = [], {}
    for n, w in enumerate(float(x) for x in args.wavelengths.split(",")):
        k = 0.0 if w == 0 else math.copysign(math.pi / (abs(w) * d), w)
        for seed in seeds:
            spec = metachron.load_spec(base)
            spec.magnetization.wave.theta0_deg = args.theta0
            spec.magnetization.wave.wave_vector_rad_per_m = k
            spec.solver.seed = seed
            spec.name = f"wave-k{k:+.1f}-seed{seed}"
            job = clients[len(jobs) % len(clients)].start(spec)
            jobs.append(job)
            label[job.name] = (n, w, k, seed)
    print(f"{len(jobs)} jobs: {len(jobs) // len(seeds)} wave vectors x {len(seeds)} seeds, "
          f"{args.cycles} cycle(s) of {args.period_s:g} s each", flush=True)

    speeds, failed = {}, 0
    for job in metachron.as_completed(jobs):
        n, w, k, seed = label[job.name]
        what = f"{'uniform' if w == 0 else f'{w:+g} d'} seed {seed} ({job.name})"
        if job.state() != "SUCCEEDED":
            failed += 1
            print(f"  {what}: {job.state()} {job.status().error.message}", flush=True)
            continue
        speed = job.summary().get("displacement_per_cycle_mm")
        speeds.setdefault(n, (w, k, []))[2].append(speed)
        print(f"  {what}: {speed:+.3f} mm per cycle", flush=True)

    print(f"\n{'wavelength':>10} {'k (rad/m)':>10} {'mm per cycle':>13} {'SE':>7} {'seeds':>6}")
    for n in sorted(speeds):
        w, k, v = speeds[n]
        se = statistics.stdev(v) / math.sqrt(len(v)) if len(v) > 1 else float("nan")
        print(f"{('uniform' if w == 0 else f'{w:+g} d'):>10} {k:10.1f} {statistics.mean(v):+13.3f} {se:7.3f} {len(v):6d}")
    for c in clients:
        c.close()
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
