#!/usr/bin/env python3
"""Benchmark settle_spheres (../shared/benchmarks/settle_spheres/README.md), clumpdem's version.

40 x 40 x nz spheres (R = 1 mm, rho = 2500 kg/m^3, E = 1e7 Pa, nu = 0.3, e = 0.5, mu = 0.5) on a
simple cubic lattice of spacing 2.2 mm (centres at (i + 1/2) 2.2 mm) fall onto a floor at z = 0
inside four side walls at x, y = 0 and 88 mm (the same material), dt = 5e-6 s, velocity
components uniform in [-0.01, 0.01] m/s. Prints the figure of merit, sphere-steps per second
of the stepping loop alone (setup excluded, as for the peers), and peak resident memory.

    .venv/bin/python scenarios/benchmarks/settle_spheres.py --nz 10 --steps 10000
    .venv/bin/python scenarios/benchmarks/settle_spheres.py --nz 40 --steps 2500
"""
from __future__ import annotations

import argparse
import resource
import time

import numpy as np

import clumpdem as cd

SPACING = 2.2e-3
RADIUS = 1e-3


def peak_rss_bytes() -> int:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def build(nx: int, nz: int, seed: int = 1, broadphase: str = "bullet") -> cd.World:
    mat = cd.Material(young_modulus=1e7, poisson_ratio=0.3, density=2500.0, name="glass")
    world = cd.World(gravity=(0, 0, -9.81), broadphase=broadphase)
    world.set_interaction(mat, mat, restitution=0.5, friction=0.5)
    length = nx * SPACING
    # Floor and four side walls; open top.
    world.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=mat)
    world.add_plane(point=(0, 0, 0), normal=(1, 0, 0), material=mat)
    world.add_plane(point=(length, 0, 0), normal=(-1, 0, 0), material=mat)
    world.add_plane(point=(0, 0, 0), normal=(0, 1, 0), material=mat)
    world.add_plane(point=(0, length, 0), normal=(0, -1, 0), material=mat)
    ball = cd.Template.sphere(radius=RADIUS, material=mat)
    rng = np.random.default_rng(seed)
    for k in range(nz):
        for j in range(nx):
            for i in range(nx):
                pos = ((i + 0.5) * SPACING, (j + 0.5) * SPACING, (k + 0.5) * SPACING)
                world.add_body(ball, position=pos, velocity=rng.uniform(-0.01, 0.01, 3))
    world.dt = 5e-6
    world.skin = 2e-4  # as the peers' neighbor 0.0002
    return world


def main() -> None:
    ap = argparse.ArgumentParser(description="settle_spheres benchmark")
    ap.add_argument("--nx", type=int, default=40)
    ap.add_argument("--nz", type=int, default=10)
    ap.add_argument("--steps", type=int, default=10000)
    ap.add_argument("--broadphase", default="bullet")
    args = ap.parse_args()

    rss0 = peak_rss_bytes()
    world = build(args.nx, args.nz, broadphase=args.broadphase)
    world.step(1)  # first neighbour build and forces, outside the timed loop
    start = time.perf_counter()
    world.step(args.steps)
    loop = time.perf_counter() - start
    n = world.n_spheres
    contacts = world.contacts()
    sphere_contacts = int((contacts["wall"] < 0).sum())
    rss = peak_rss_bytes()
    print(f"settle_spheres N={n} steps={args.steps} broadphase={world.broadphase}")
    print(f"loop_s={loop:.3f} sphere_steps_per_s={n * args.steps / loop:.4g}")
    print(f"peak_rss_bytes={rss} per_sphere={rss / n:.0f} world_per_sphere={(rss - rss0) / n:.0f}")
    print(f"contacts_per_sphere={2 * sphere_contacts / n:.3f} neighbor_rebuilds={world.neighbor_rebuilds} "
          f"ke={world.kinetic_energy():.4g} J")


if __name__ == "__main__":
    main()
