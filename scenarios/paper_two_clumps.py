#!/usr/bin/env python3
"""The paper's experiment 2 (method.md section 6): two clumps P2(16, 30) against two spheres.

The scene of scenarios/paper_clumps.py (the paper's box, materials, start; e = 0.9, mu = 0.5).
Three runs: two exact spheres (the reference), two P2(16, 30) clumps with the mass properties of
the union of their spheres at the paper's accuracy h = 3, and the same at h = 7.

Writes <out>_sphere.h5, <out>_h3.h5, <out>_h7.h5 and <out>.png (the centres of mass of all three
runs over each other, in the x-z plane and y(t)), and prints the wall time of each run and the
maximum deviation of each clump run from the sphere run in x, y, z.

    .venv/bin/python scenarios/paper_two_clumps.py [--duration 5] [--out results/paper_two_clumps]
"""
from __future__ import annotations

import argparse

import paper_clumps as pc


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    pc.add_common_args(ap)
    ap.add_argument("--h", type=int, nargs="+", default=[3, 7], help="mass accuracies to run")
    ap.add_argument("--out", default="results/paper_two_clumps", help="output path prefix")
    args = ap.parse_args()

    kw, ref, runs = pc.sphere_reference(args)
    for h, style in zip(args.h, ["--", ":", "-."] * 4):
        tpl = pc.p2(h)
        rep = tpl.report()
        out = f"{args.out}_h{h}"
        wall = pc.run_case(pc.build_world(tpl, tpl, **kw), out, args.duration, args.every)
        dev = pc.deviation(out + ".h5", ref + ".h5")
        print(f"two P2(16,30), h = {h}: {tpl.n_spheres} spheres each, mass {tpl.mass:.6g} kg, "
              f"principal inertia {[float(f'{v:.6g}') for v in tpl.principal_inertia]} kg m^2, "
              f"volume error {rep['volume_error']:+.4f}; {wall:.2f} s wall time")
        print(f"  max deviation from the sphere run: {pc.fmt_dev(dev)}")
        pc.print_deviation(dev, ("", ""))
        runs.append((out + ".h5", f"two P2(16,30), h = {h}", style))
    pc.plot_runs(runs, args.out + ".png",
                 f"Two clumps P2(16,30) vs two spheres, e = 0.9, mu = {args.friction}, {args.duration:g} s")
    print(f"wrote {args.out}_*.h5 and {args.out}.png")


if __name__ == "__main__":
    main()
