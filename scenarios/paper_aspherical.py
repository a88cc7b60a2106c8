#!/usr/bin/env python3
"""The paper's experiment 4 (method.md section 6): P4(16, 85) turned by 90 degrees vs P2(16, 30).

In the paper (section 4, figure 3) P4(16, 85) is the same sphere of radius 0.03 m built on the
dim = 16 grid at sparsity 85: fewer spheres (747 there, 1168 here) and a rougher surface, which
the paper calls "aspherical". So here it is ``sphere_clump(dim=16, sparsity=85)``, not an
ellipsoid. The paper turns it by 90 degrees without naming the axis; the default here is a turn
of its grid frame about the world y axis (normal to the x-z plane of the motion), --axis picks
another. Both clumps take the union's mass properties at h = 3 (the paper's figure 7).

Three runs: two spheres (the reference), P4 turned (x = -1) vs P2 (x = +1), and the same with
P4 not turned. Writes <out>_sphere.h5, <out>_turned.h5, <out>_straight.h5 and <out>.png, and
prints the wall times and the maximum deviations from the two-sphere run.

    .venv/bin/python scenarios/paper_aspherical.py [--duration 5] [--axis y] [--h 3]
"""
from __future__ import annotations

import argparse

import paper_clumps as pc


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    pc.add_common_args(ap)
    ap.add_argument("--h", type=int, default=3, help="mass accuracy of both clumps")
    ap.add_argument("--axis", choices=("x", "y", "z"), default="y", help="axis of the 90 degree turn")
    ap.add_argument("--out", default="results/paper_aspherical", help="output path prefix")
    args = ap.parse_args()

    kw, ref, runs = pc.sphere_reference(args)
    a, b = pc.p4(args.h), pc.p2(args.h)
    print(f"P4(16,85): {a.n_spheres} spheres, volume error {a.report()['volume_error']:+.4f}, "
          f"smoothness {a.report()['smoothness']:.3f}; P2(16,30): {b.n_spheres} spheres, "
          f"smoothness {b.report()['smoothness']:.3f}")
    turn = pc.rotation_about(args.axis, 90.0)
    for tag, t, style, label in (("turned", turn, "--", f"P4 turned 90 deg about {args.axis} vs P2"),
                                 ("straight", None, ":", "P4 not turned vs P2")):
        out = f"{args.out}_{tag}"
        wall = pc.run_case(pc.build_world(a, b, turn_a=t, **kw), out, args.duration, args.every)
        dev = pc.deviation(out + ".h5", ref + ".h5")
        print(f"{label}, h = {args.h}: {wall:.2f} s wall time")
        pc.print_deviation(dev, ("P4", "P2"))
        runs.append((out + ".h5", label, style))
    pc.plot_runs(runs, args.out + ".png",
                 f"P4(16,85) (x0 = -1) vs P2(16,30) (x0 = +1), h = {args.h}, {args.duration:g} s")
    print(f"wrote {args.out}_*.h5 and {args.out}.png")


if __name__ == "__main__":
    main()
