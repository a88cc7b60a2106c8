#!/usr/bin/env python3
"""What periodic boundaries cost: settle_spheres (40 x 40 x nz spheres of R = 1 mm on the 2.2 mm
lattice falling onto a floor, scenarios/benchmarks/settle_spheres.py) inside its four side walls,
against the same spheres in an x-y periodic cell of the same 88 mm side with the floor alone.
Repetitions interleaved in one process; prints each layout's sphere-steps per second (median)
and their ratio, and how many contacts at the end go through an image.

    .venv/bin/python scenarios/benchmarks/periodic.py --nz 10 --steps 4000 --reps 3
"""
from __future__ import annotations

import argparse
import statistics
import sys

import _common

_common.threads_from_argv()
import clumpdem as cd  # noqa: E402
import numpy as np  # noqa: E402

SPACING = 2.2e-3


def build(nx: int, nz: int, periodic: bool) -> cd.World:
    mat = _common.glass(cd)
    length = nx * SPACING
    if periodic:
        world = cd.World(gravity=(0, 0, -9.81))
        world.set_interaction(mat, mat, restitution=0.5, friction=0.5)
        world.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=mat)
        world.set_periodic(axis="x", lower=0.0, upper=length)
        world.set_periodic(axis="y", lower=0.0, upper=length)
    else:
        world = _common.new_world(cd, mat, length)
    ball = cd.Template.sphere(radius=_common.RADIUS, material=mat)
    _common.fill_lattice(world, ball, nx, nz, SPACING, seed=1)
    _common.finish_setup(world)
    return world


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--nx", type=int, default=40)
    ap.add_argument("--nz", type=int, default=10)
    ap.add_argument("--steps", type=int, default=4000)
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args()
    rates = {"walls": [], "periodic": []}
    through = 0
    total = 0
    for _ in range(args.reps):
        for layout in rates:
            world = build(args.nx, args.nz, layout == "periodic")
            loop = _common.timed_loop(world, args.steps)
            rates[layout].append(world.n_spheres * args.steps / loop)
            if layout == "periodic":
                c = world.contacts()
                a, b = c["body"][:, 0], c["body"][:, 1]
                pair = b >= 0
                x = world.body_position
                d = np.abs(x[a[pair]] - x[b[pair]])[:, :2]
                through = int(np.count_nonzero((d > 0.5 * args.nx * SPACING).any(axis=1)))
                total = int(np.count_nonzero(pair))
    print(f"periodic benchmark: {args.nx} x {args.nx} x {args.nz} spheres, {args.steps} steps, {args.reps} reps, "
          f"threads={args.threads}, isa={cd.World.vector_kernel_isa or 'none'}")
    med = {k: statistics.median(v) for k, v in rates.items()}
    for k, v in rates.items():
        print(f"  {k:9s} sphere_steps_per_s={med[k]:.4g} (runs: {', '.join(f'{r:.4g}' for r in v)})")
    print(f"  periodic / walls = {med['periodic'] / med['walls']:.3f}; contacts at the end: {total} sphere pairs, "
          f"{through} through an image")
    return 0


if __name__ == "__main__":
    sys.exit(main())
