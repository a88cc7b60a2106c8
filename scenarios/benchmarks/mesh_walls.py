#!/usr/bin/env python3
"""Mesh walls at size: a wavy floor of 2 n^2 triangles (n x n cells, z = 2 mm sin(x/1 cm) sin(y/1 cm)),
loaded with add_mesh (topology and the midphase's tree), then a layer of spheres (R = 1 mm on a
2.2 mm lattice over the middle of the floor) settling on it. Prints the seconds and the peak
resident memory of add_mesh, and the contact stage's seconds per step, per midphase.

    .venv/bin/python scenarios/benchmarks/mesh_walls.py --cells 708   # 10^6 triangles
"""
from __future__ import annotations

import argparse
import resource
import time

import numpy as np

import clumpdem as cd


def floor(n: int, size: float):
    xs = np.linspace(-size / 2, size / 2, n + 1)
    x, y = np.meshgrid(xs, xs, indexing="xy")
    z = 0.002 * np.sin(x / 0.01) * np.sin(y / 0.01)
    v = np.stack([x.ravel(), y.ravel(), z.ravel()], 1)
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="xy")
    a = (j * (n + 1) + i).ravel()
    t = np.concatenate([np.stack([a, a + 1, a + n + 2], 1), np.stack([a, a + n + 2, a + n + 1], 1)])
    return v, t


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cells", type=int, default=708, help="cells per side (2 cells^2 triangles)")
    ap.add_argument("--size", type=float, default=0.4, help="floor edge, m")
    ap.add_argument("--spheres", type=int, default=40, help="spheres per side of the layer")
    ap.add_argument("--steps", type=int, default=4000)
    ap.add_argument("--midphase", default="bullet,brute_force")
    args = ap.parse_args()
    v, t = floor(args.cells, args.size)
    grain = cd.Material(young_modulus=1e7, poisson_ratio=0.3, density=2500.0, name="grain")
    for midphase in args.midphase.split(","):
        w = cd.World(threads=1)
        w.set_interaction(grain, grain, restitution=0.5, friction=0.5)
        rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        t0 = time.perf_counter()
        w.add_mesh(vertices=v, triangles=t, material=grain, midphase=midphase)
        add_s = time.perf_counter() - t0
        rss1 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        ball = cd.Template.sphere(radius=1e-3, material=grain)
        k = (np.arange(args.spheres) - args.spheres / 2) * 2.2e-3
        for x in k:
            for y in k:
                w.add_body(ball, position=(x, y, 0.0032))
        w.dt = 5e-6
        t0 = time.perf_counter()
        w.step(1)  # the first rebuild: broadphase, sphere-mesh candidates through the midphase
        first_s = time.perf_counter() - t0
        w.reset_stage_times()
        t0 = time.perf_counter()
        w.step(args.steps)
        loop = time.perf_counter() - t0
        st = w.stage_times
        print(f"mesh_walls midphase={midphase} triangles={len(t)} add_mesh_s={add_s:.3f} "
              f"add_mesh_peak_rss_growth_MB={(rss1 - rss0) / 1024:.0f} spheres={w.n_bodies} steps={args.steps} "
              f"loop_s={loop:.3f} contacts_s_per_step={st['contacts'] / args.steps:.3e} "
              f"first_step_s={first_s:.3e} neighbor_lists_s={st['neighbor_lists']:.3f} "
              f"rebuilds={w.neighbor_rebuilds} sphere_wall={w.contact_counts()['sphere_wall']}", flush=True)


if __name__ == "__main__":
    main()
