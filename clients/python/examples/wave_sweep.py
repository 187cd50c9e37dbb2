#!/usr/bin/env python3
"""Crawl speed against the magnetization wave vector (the paper's Fig. 5b).

Submits one crawling-robot job per wave vector k (theta_i = theta0 + k (i - 1) d), spread over
one or more daemons, waits for all of them and prints the crawl speed per field cycle of each.

    PYTHONPATH=build/python python3 clients/python/examples/wave_sweep.py \\
        --spec examples/crawl_anti_6d_reference.json --servers 127.0.0.1:50051 [--quick]

k is given as wavelengths in pitches: "6" is k = +pi/(6 d) (symplectic), "-6" k = -pi/(6 d)
(antiplectic, the reference "anti 6d"), "0" a uniform magnetization. A data file named by
geometry.lammps_data.path is read here and sent inline, so the daemons need no shared disk.
"""
import argparse
import math
import os
import sys

import metachron


def inline_data(spec, spec_path):
    lam = spec.geometry.lammps_data
    if spec.geometry.WhichOneof("source") == "lammps_data" and lam.path:
        path = lam.path if os.path.isabs(lam.path) else os.path.join(os.path.dirname(spec_path), lam.path)
        with open(path, "rb") as f:
            lam.content = f.read()
        lam.path = ""


def pitch_m(spec):
    if spec.geometry.WhichOneof("source") == "carpet":
        return spec.geometry.carpet.pitch_m
    return 0.004  # the reference robots' 4 mm (an imported mesh: mean spacing of its cilia)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--spec", required=True, help="base job spec (protobuf JSON)")
    ap.add_argument("--servers", default=os.environ.get("METACHRON_SERVER", "127.0.0.1:50051"),
                    help="comma-separated daemon addresses")
    ap.add_argument("--wavelengths", default="-20,-10,-6,0,6,10,20",
                    help="wave vectors as signed wavelengths in pitches (0 = uniform)")
    ap.add_argument("--theta0", type=float, default=90.0, help="angle of cilium 1, degrees")
    ap.add_argument("--quick", action="store_true", help="one field cycle only (a smoke test)")
    args = ap.parse_args()

    base = metachron.load_spec(args.spec)
    inline_data(base, args.spec)
    d = pitch_m(base)
    if args.quick:
        period = 360.0 / base.field.rotation_rate_deg_per_s if base.field.rotation_rate_deg_per_s else 1.0
        base.solver.duration_s = base.field.start_time_s + period
    specs, labels = [], []
    for w in (float(x) for x in args.wavelengths.split(",")):
        spec = metachron.load_spec(base)
        k = 0.0 if w == 0 else math.copysign(math.pi / (abs(w) * d), w)
        spec.magnetization.wave.theta0_deg = args.theta0
        spec.magnetization.wave.wave_vector_rad_per_m = k
        spec.name = f"wave-k{k:+.1f}"
        specs.append(spec)
        labels.append((w, k))

    results = metachron.sweep(specs, args.servers.split(","))
    print(f"{'wavelength':>10} {'k (rad/m)':>10} {'state':>10} {'speed (mm/cycle)':>17}  daemon")
    failed = 0
    for (w, k), r in zip(labels, results):
        speed = r.summary.get("displacement_per_cycle_mm") if r.summary else None
        shown = "-" if speed is None else f"{speed:+.4f}"
        print(f"{('uniform' if w == 0 else f'{w:+g} d'):>10} {k:10.1f} {r.state:>10} {shown:>17}  {r.address}")
        for warning in (r.summary or {}).get("warnings", []):
            print(f"{'':>10} WARNING {warning}")
        failed += r.state != "SUCCEEDED"
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
