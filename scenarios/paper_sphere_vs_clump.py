#!/usr/bin/env python3
"""The paper's experiment 3 (method.md section 6): a sphere against a clump P2(16, 30), h = 7.

The scene of scenarios/paper_clumps.py: body 0 (x = -1) is the exact sphere, body 1 (x = +1)
the clump P2(16, 30) with the union's mass properties at h = 7. Three runs: two spheres (the
reference), sphere vs clump with the engine's default tangential damping (zeta_t = zeta_n, from
e = 0.9), and sphere vs clump with zeta_t = 0.5 (the paper's second case).

Writes <out>_sphere.h5, <out>_default.h5, <out>_zt0.5.h5 and <out>.png, and prints the wall
times and each run's maximum deviation from the two-sphere run, per body and axis.

    .venv/bin/python scenarios/paper_sphere_vs_clump.py [--duration 5] [--zeta-t 0.5]
"""
from __future__ import annotations

import argparse

import paper_clumps as pc


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    pc.add_common_args(ap)
    ap.add_argument("--h", type=int, default=7, help="mass accuracy of the clump")
    ap.add_argument("--zeta-t", type=float, default=0.5, help="tangential damping ratio, second case")
    ap.add_argument("--out", default="results/paper_sphere_vs_clump", help="output path prefix")
    args = ap.parse_args()

    kw, ref, runs = pc.sphere_reference(args)
    tpl = pc.p2(args.h)
    for zt, tag, style in ((None, "default", "--"), (args.zeta_t, f"zt{args.zeta_t:g}", ":")):
        out = f"{args.out}_{tag}"
        wall = pc.run_case(pc.build_world(pc.sphere(), tpl, tangential_damping_ratio=zt, **kw),
                           out, args.duration, args.every)
        dev = pc.deviation(out + ".h5", ref + ".h5")
        zlabel = "zeta_t = zeta_n (default)" if zt is None else f"zeta_t = {zt:g}"
        print(f"sphere vs P2(16,30) h = {args.h}, {zlabel}: {wall:.2f} s wall time")
        pc.print_deviation(dev, ("sphere", "clump"))
        runs.append((out + ".h5", f"sphere vs P2(16,30) h={args.h}, {zlabel}", style))
    pc.plot_runs(runs, args.out + ".png",
                 f"Sphere (x0 = -1) vs clump P2(16,30) (x0 = +1), h = {args.h}, {args.duration:g} s")
    print(f"wrote {args.out}_*.h5 and {args.out}.png")


if __name__ == "__main__":
    main()
