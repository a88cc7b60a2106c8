#!/usr/bin/env python3
"""Broadphase back ends compared: seconds per find_pairs call on DEM-like boxes.

Scenes (the boxes the World hands its broadphase: sphere radius R = 1 mm plus half the skin,
0.1 mm, on every side):

- ``lattice nz=10`` and ``lattice nz=40``: settle_spheres' start, 40 x 40 x nz spheres on a
  simple cubic lattice of spacing 2.2 mm (16,000 and 64,000 boxes; each box touches its 26
  neighbours' exactly at faces, edges and corners).
- ``packed``: a settled-like dense packing, about 64,000 spheres on a face-centred cubic
  lattice dilated to random-close-packing density (solid fraction 0.64, nearest centres
  2.1 mm apart), every centre jittered by up to 0.1 mm, in the same 88 mm wide box.

Each back end (a fresh one per run, ``_core.time_broadphase``) gets one untimed call (so kept
state is warm), then ``--repeats`` timed calls alternating between the boxes moved by up to 2%
of their size and the boxes as built (boxes move between neighbour rebuilds, and a back end
that keeps state pays for updating it), three runs; the median of the three per-call means is
printed, with the pair count (the same for every back end, checked). The brute force runs
only up to ``--brute-max`` boxes.

    .venv/bin/python scenarios/benchmarks/broadphase.py
    .venv/bin/python scenarios/benchmarks/broadphase.py --nx 8 --nz 2 --repeats 1   # tiny
"""
from __future__ import annotations

import argparse
import statistics

import numpy as np

from clumpdem import _core

RADIUS = 1e-3
HALF_SKIN = 1e-4
SPACING = 2.2e-3


def lattice_boxes(nx: int, nz: int) -> tuple[np.ndarray, np.ndarray]:
    i, j, k = np.meshgrid(np.arange(nx), np.arange(nx), np.arange(nz), indexing="ij")
    centres = (np.stack([i.ravel(), j.ravel(), k.ravel()], axis=1) + 0.5) * SPACING
    h = RADIUS + HALF_SKIN
    return centres - h, centres + h


def packed_boxes(nx: int, n_target: int, seed: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """FCC at solid fraction 0.64, jittered, footprint nx * 2.2 mm square, about n_target spheres."""
    fraction = 0.64
    a = (4 * (4.0 / 3.0) * np.pi * RADIUS**3 / fraction) ** (1.0 / 3.0)  # cubic cell side
    width = nx * SPACING
    cells = max(1, int((width - 2 * RADIUS) // a))
    layers = max(1, int(round(n_target / (4 * cells * cells))))
    basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    i, j, k = np.meshgrid(np.arange(cells), np.arange(cells), np.arange(layers), indexing="ij")
    corners = np.stack([i.ravel(), j.ravel(), k.ravel()], axis=1)
    centres = ((corners[:, None, :] + basis[None, :, :]).reshape(-1, 3) * a) + RADIUS
    rng = np.random.default_rng(seed)
    centres = centres + rng.uniform(-1e-4, 1e-4, centres.shape)
    h = RADIUS + HALF_SKIN
    return centres - h, centres + h


def time_one(name: str, lower: np.ndarray, upper: np.ndarray, repeats: int) -> tuple[float, int]:
    runs = [_core.time_broadphase(name, lower, upper, repeats) for _ in range(3)]
    counts = {pairs for _, pairs in runs}
    assert len(counts) == 1, f"{name}: pair count changed between runs: {counts}"
    return statistics.median(seconds for seconds, _ in runs), counts.pop()


def main() -> None:
    ap = argparse.ArgumentParser(description="broadphase back ends, seconds per call")
    ap.add_argument("--nx", type=int, default=40)
    ap.add_argument("--nz", type=int, nargs="+", default=[10, 40])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--brute-max", type=int, default=20000)
    ap.add_argument("--no-packed", action="store_true", help="skip the dense packing scene")
    args = ap.parse_args()

    scenes = [(f"lattice nz={nz}", *lattice_boxes(args.nx, nz)) for nz in args.nz]
    if not args.no_packed:
        scenes.append(("packed", *packed_boxes(args.nx, args.nx * args.nx * max(args.nz))))
    names = [n for n in _core.broadphase_names() if n != "brute_force"] + ["brute_force"]

    print(f"{'scene':<16} {'boxes':>7} {'back end':<12} {'ms/call':>9} {'pairs':>9} {'vs fastest':>10}")
    for label, lower, upper in scenes:
        n = len(lower)
        rows = []
        for name in names:
            if name == "brute_force" and n > args.brute_max:
                continue
            if name == "ode" and n > 100000:
                continue  # ODE's hash space allocates n^2/8 bytes a call
            seconds, pairs = time_one(name, lower, upper, args.repeats)
            rows.append((name, seconds, pairs))
        counts = {pairs for _, _, pairs in rows}
        assert len(counts) == 1, f"{label}: back ends disagree on the pair count: {rows}"
        fastest = min(seconds for _, seconds, _ in rows)
        for name, seconds, pairs in rows:
            print(f"{label:<16} {n:>7} {name:<12} {1e3 * seconds:>9.3f} {pairs:>9} {seconds / fastest:>9.1f}x")
        best = min(rows, key=lambda r: r[1])
        print(f"{label:<16} fastest: {best[0]}")


if __name__ == "__main__":
    main()
