#!/usr/bin/env python3
"""Benchmark of the paper's two-clump experiment (issue 4): two P2(16, 30) clumps (union mass
properties at h = 7) in the paper's box for the full 5 s at dt = 1e-5 s. Prints steps per
second, sphere-steps per second, and the sphere-pair distance tests per step of the contact
loop (the neighbour-list candidates, sampled every --chunk: mean and largest; the midphase keeps
them small).

    .venv/bin/python scenarios/benchmarks/two_clumps.py [--duration 5] [--chunk 0.01]
"""
from __future__ import annotations

import argparse
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import paper_clumps as pc  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description="two-clump benchmark")
    ap.add_argument("--duration", type=float, default=5.0, help="simulated time, s")
    ap.add_argument("--chunk", type=float, default=0.01, help="sampling interval of the pair counts, s")
    ap.add_argument("--h", type=int, default=7, help="mass accuracy of the clumps")
    args = ap.parse_args()

    t = pc.p2(args.h)
    world = pc.build_world(t, t)
    world.step(1)  # first neighbour build and forces, outside the timed loop
    steps_per_chunk = max(1, round(args.chunk / world.dt))
    chunks = max(1, round(args.duration / args.chunk))
    pairs = walls = max_pairs = 0
    start = time.perf_counter()
    for _ in range(chunks):
        world.step(steps_per_chunk)
        pairs += world.sphere_pair_candidates
        walls += world.wall_pair_candidates
        max_pairs = max(max_pairs, world.sphere_pair_candidates)
    loop = time.perf_counter() - start
    steps = chunks * steps_per_chunk
    print(f"two_clumps P2(16,30) h={args.h}: {world.n_spheres} spheres, {steps} steps, {loop:.2f} s")
    print(f"steps_per_s={steps / loop:.4g} sphere_steps_per_s={world.n_spheres * steps / loop:.4g}")
    print(f"sphere_pair_tests_per_step={pairs / chunks:.1f} wall_pair_tests_per_step={walls / chunks:.1f} "
          f"max_sphere_pair_tests_per_step={max_pairs} neighbor_rebuilds={world.neighbor_rebuilds}")


if __name__ == "__main__":
    main()
