#!/usr/bin/env python3
"""Sweep of the two-clump experiment (method.md section 6, case 2) over sparsity and grid dim.

For every (dim, sparsity): the sphere clump P(dim, sparsity) with the union's mass properties at
accuracy h (default 7), two of them in the paper's scene (scenarios/paper_clumps.py), run for
--duration s (default 1.5 s: the floor bounce and the first collision of the clumps). Printed as
a Markdown table: spheres per clump, template generation time (report()['generation_time']),
simulation wall time, volume error (report()['volume_error']) and the deviation from the
two-sphere run, max over time and both bodies of |x_clump - x_sphere| per axis.

Writes <out>_sphere.h5, <out>_d<dim>_r<sparsity>.h5, <out>.md (the table) and <out>.png (the
y and x deviations over time for every case).

    .venv/bin/python scenarios/paper_sweep.py [--duration 1.5] [--dims 8 12 16] [--sparsities 30 50 85]
"""
from __future__ import annotations

import argparse
import os

import numpy as np

import paper_clumps as pc


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    pc.add_common_args(ap)
    ap.set_defaults(duration=1.5)
    ap.add_argument("--dims", type=int, nargs="+", default=[8, 12, 16])
    ap.add_argument("--sparsities", type=float, nargs="+", default=[30, 50, 85])
    ap.add_argument("--h", type=int, default=7, help="mass accuracy")
    ap.add_argument("--out", default="results/paper_sweep", help="output path prefix")
    args = ap.parse_args()

    kw = pc.world_kw(args)
    ref = args.out + "_sphere"
    wall = pc.run_case(pc.build_world(pc.sphere(), pc.sphere(), **kw), ref, args.duration, args.every)
    rows = [f"Two-clump sweep: {args.duration:g} s simulated, dt = {args.dt:g} s, mu = {args.friction:g}, "
            f"mass of the union at h = {args.h}, body-pair damping {'on' if args.body_pair_damping else 'off'}, "
            f"buried-contact filter {'off' if args.no_buried_filter else 'on'}; two spheres: {wall:.2f} s wall time", "",
            "| dim | sparsity | spheres | generation (s) | simulation (s) | volume error | "
            "max dx (m) | max dy (m) | max dz (m) |",
            "|---|---|---|---|---|---|---|---|---|"]
    curves = []
    for dim in args.dims:
        for r in args.sparsities:
            tpl = pc.clump(r, args.h, dim)
            rep = tpl.report()
            out = f"{args.out}_d{dim}_r{r:g}"
            wall = pc.run_case(pc.build_world(tpl, tpl, **kw), out, args.duration, args.every)
            dev = pc.deviation(out + ".h5", ref + ".h5").max(axis=0)
            rows.append(f"| {dim} | {r:g} | {tpl.n_spheres} | {rep['generation_time']:.3f} | {wall:.2f} | "
                        f"{rep['volume_error']:+.4f} | {dev[0]:.3g} | {dev[1]:.3g} | {dev[2]:.3g} |")
            print(rows[-1], flush=True)
            curves.append((f"P({dim},{r:g})", out + ".h5"))
    table = "\n".join(rows)
    print()
    print(table)
    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    with open(args.out + ".md", "w") as f:
        f.write(table + "\n")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t_ref, p_ref = pc.load(ref + ".h5")
    fig, (ax_x, ax_y) = plt.subplots(1, 2, figsize=(13, 4.8))
    for label, h5 in curves:
        t, p = pc.load(h5)
        n = min(len(t), len(t_ref))
        d = np.abs(p[:n] - p_ref[:n]).max(axis=1)
        ax_x.semilogy(t[:n], np.maximum(d[:, 0], 1e-16), lw=1, label=label)
        ax_y.semilogy(t[:n], np.maximum(d[:, 1], 1e-16), lw=1, label=label)
    ax_x.set(xlabel="t, s", ylabel="|x - x_sphere|, m", title="x deviation (max over bodies)")
    ax_y.set(xlabel="t, s", ylabel="|y - y_sphere|, m", title="y deviation (max over bodies)")
    for ax in (ax_x, ax_y):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, ncol=3)
    fig.tight_layout()
    fig.savefig(args.out + ".png", dpi=120)
    plt.close(fig)
    print(f"wrote {args.out}_*.h5, {args.out}.md and {args.out}.png")


if __name__ == "__main__":
    main()
