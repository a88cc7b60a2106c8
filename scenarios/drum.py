#!/usr/bin/env python3
"""A rotating drum with a triangle-mesh wall (../shared/benchmarks/drum/README.md).

A drum of radius 0.05 m and length 0.03 m (axis y) with flat end caps, written by this script as
an ASCII STL file (3840 triangles: 96 segments around, 8 along the axis, caps in 12 rings),
turns about +y at 2 pi / period rad/s (30 rpm for the default period of 2 s) from t = 0. Inside,
2640 spheres (R = 1.5 mm, rho = 2500 kg/m^3, E = 1e7 Pa, nu = 0.3, e = 0.5, mu = 0.5 between
grains and with the drum) start at rest on a simple cubic lattice of spacing 3.9 mm (centres at
(i + 1/2) 3.9 mm) inside r < 0.046 m, |y| < 0.0135 m. dt = 1e-5 s.

Over t in [--measure-from, --duration] every 0.05 s it measures the dynamic angle of repose two
ways (the direction of the bed's centroid seen from the axis, and a line fitted to the free
surface) and the torque of the grains on the drum about its axis; it prints their means and
spreads, the loop time and sphere-steps per second, writes the HDF5 trajectory (walls included:
docs/file-format.md) and a picture of the bed at the end.

    .venv/bin/python scenarios/drum.py                       # 4 s, drum.h5, drum.png
    .venv/bin/python scenarios/drum.py --duration 1 --measure-from 0.5 --out /tmp/d.h5 --png ''

Side by side with LIGGGHTS: scenarios/benchmarks/compare.py --case drum.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time

import numpy as np

R_DRUM, LENGTH, N_AROUND, N_ALONG, N_RINGS = 0.05, 0.03, 96, 8, 12
RADIUS, DENSITY, SPACING = 1.5e-3, 2500.0, 3.9e-3
FILL_RADIUS, FILL_HALF_LENGTH = 0.046, 0.0135
SAMPLE_EVERY = 0.05  # s between measurements (and frames)


# --- geometry ---------------------------------------------------------------------------------------

def drum_triangles() -> np.ndarray:
    """(F, 3, 3) triangles of the closed drum, normals (b - a) x (c - a) pointing into it."""
    def ring(r, y, n):
        a = np.arange(n) * 2 * math.pi / n
        return np.stack([r * np.cos(a), np.full(n, y), r * np.sin(a)], 1)

    tris = []
    ys = np.linspace(-LENGTH / 2, LENGTH / 2, N_ALONG + 1)
    for k in range(N_ALONG):  # the side, two triangles per quad
        lo, hi = ring(R_DRUM, ys[k], N_AROUND), ring(R_DRUM, ys[k + 1], N_AROUND)
        for i in range(N_AROUND):
            j = (i + 1) % N_AROUND
            tris += [(lo[i], hi[i], lo[j]), (lo[j], hi[i], hi[j])]
    for y in (-LENGTH / 2, LENGTH / 2):  # the caps: rings of about equal width joined by angle
        rings = [np.array([[0.0, y, 0.0]])]
        for m in range(1, N_RINGS + 1):
            n = N_AROUND if m == N_RINGS else max(6, round(N_AROUND * m / N_RINGS))
            rings.append(ring(R_DRUM * m / N_RINGS, y, n))
        for m in range(1, N_RINGS + 1):
            inner, outer = rings[m - 1], rings[m]
            if len(inner) == 1:
                for i in range(len(outer)):
                    tris.append((inner[0], outer[i], outer[(i + 1) % len(outer)]))
                continue
            # Walk both rings by angle, each step advancing the one whose next point comes first.
            ang = lambda p: math.atan2(p[2], p[0]) % (2 * math.pi)  # noqa: E731
            i = o = 0
            ni, no = len(inner), len(outer)
            while i < ni or o < no:
                next_i = ang(inner[(i + 1) % ni]) + (2 * math.pi if i + 1 >= ni else 0)
                next_o = ang(outer[(o + 1) % no]) + (2 * math.pi if o + 1 >= no else 0)
                if o < no and (i >= ni or next_o <= next_i):
                    tris.append((inner[i % ni], outer[o % no], outer[(o + 1) % no]))
                    o += 1
                else:
                    tris.append((inner[i % ni], outer[o % no], inner[(i + 1) % ni]))
                    i += 1
    out = []
    for t in tris:  # orient inward: towards the axis on the side, into the drum on the caps
        a, b, c = (np.asarray(p, float) for p in t)
        centre = (a + b + c) / 3
        on_cap = abs(abs(centre[1]) - LENGTH / 2) < 1e-12
        inward = np.array([0.0, -np.sign(centre[1]), 0.0]) if on_cap else np.array([-centre[0], 0.0, -centre[2]])
        if np.dot(np.cross(b - a, c - a), inward) < 0:
            b, c = c, b
        out.append((a, b, c))
    return np.array(out)


def write_stl(path: str, tris: np.ndarray, name: str = "drum") -> None:
    """An ASCII STL file of the (n, 3, 3) triangles, each facet's normal from its winding."""
    with open(path, "w") as f:
        f.write(f"solid {name}\n")
        for a, b, c in tris:
            n = np.cross(b - a, c - a)
            n /= np.linalg.norm(n)
            f.write(f"facet normal {n[0]:.9e} {n[1]:.9e} {n[2]:.9e}\n outer loop\n")
            for p in (a, b, c):
                f.write(f"  vertex {p[0]:.9e} {p[1]:.9e} {p[2]:.9e}\n")
            f.write(" endloop\nendfacet\n")
        f.write(f"endsolid {name}\n")


def lattice() -> np.ndarray:
    """The starting positions: the simple cubic lattice (i + 1/2) a inside the fill cylinder."""
    n = int(math.ceil(FILL_RADIUS / SPACING)) + 1
    k = (np.arange(-n, n) + 0.5) * SPACING
    x, y, z = np.meshgrid(k, k, k, indexing="ij")
    p = np.stack([x.ravel(), y.ravel(), z.ravel()], 1)
    keep = (p[:, 0] ** 2 + p[:, 2] ** 2 <= FILL_RADIUS ** 2) & (np.abs(p[:, 1]) <= FILL_HALF_LENGTH)
    return p[keep]


# --- measurements (shared with compare.py --case drum for LIGGGHTS's dumps) ------------------------

def centroid_angle(p: np.ndarray) -> float:
    """Degrees: the tilt of the bed, from the direction of its centroid seen from the axis (a bed
    with a flat free surface is symmetric about the perpendicular to its surface through the axis);
    positive when the bed is raised on the side the drum turns towards (+x for rotation about +y,
    which carries the bottom towards +x)."""
    cx, cz = p[:, 0].mean(), p[:, 2].mean()
    return math.degrees(math.atan2(cx, -cz))


def surface_angle(p: np.ndarray, radius: float = RADIUS) -> float:
    """Degrees: the slope of a line fitted to the free surface (the highest grain per 3 mm bin of
    x over the middle 60 % of the bed's width, in the xz-plane), positive when the surface rises
    towards +x."""
    x, z = p[:, 0], p[:, 2]
    lo, hi = np.quantile(x, 0.2), np.quantile(x, 0.8)
    edges = np.arange(lo, hi + 1e-12, 2 * radius)
    xs, zs = [], []
    for a, b in zip(edges[:-1], edges[1:]):
        sel = (x >= a) & (x < b)
        if sel.any():
            top = np.argmax(z[sel])
            xs.append(x[sel][top])
            zs.append(z[sel][top])
    if len(xs) < 3:
        return float("nan")
    slope = np.polyfit(xs, zs, 1)[0]
    return math.degrees(math.atan(slope))


def summary(values: list[float]) -> dict:
    a = np.asarray(values, float)
    return {"mean": float(a.mean()), "std": float(a.std()), "min": float(a.min()), "max": float(a.max()),
            "n": int(a.size)}


# --- the run ---------------------------------------------------------------------------------------

def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--duration", type=float, default=4.0, help="s (default 4)")
    ap.add_argument("--measure-from", type=float, default=2.5, help="s (default 2.5)")
    ap.add_argument("--period", type=float, default=2.0, help="s per turn (default 2: 30 rpm)")
    ap.add_argument("--dt", type=float, default=1e-5)
    ap.add_argument("--stl", default="drum.stl", help="the drum's STL, written here (default drum.stl)")
    ap.add_argument("--out", default="drum.h5", help="HDF5 trajectory ('' for none)")
    ap.add_argument("--png", default="drum.png", help="picture of the bed at the end ('' for none)")
    ap.add_argument("--midphase", default="bullet", choices=("bullet", "brute_force"))
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--json", default="", help="write the figures here too")
    ap.add_argument("--jitter", type=float, default=0.0,
                    help="m: displace each starting position by uniform [-j, j] per coordinate (default 0: the "
                         "shared case's exact lattice, whose planes of grains stay planes until round-off breaks the "
                         "symmetry; see docs/performance.md 'Drum')")
    ap.add_argument("--seed", type=int, default=1, help="seed of the jitter")
    args = ap.parse_args()
    os.environ.setdefault("OMP_NUM_THREADS", str(args.threads))
    import clumpdem as cd

    tris = drum_triangles()
    write_stl(args.stl, tris)
    grain = cd.Material(young_modulus=1e7, poisson_ratio=0.3, density=DENSITY, name="grain")
    world = cd.World(gravity=(0, 0, -9.81), threads=args.threads)
    world.set_interaction(grain, grain, restitution=0.5, friction=0.5)
    drum = world.add_mesh(args.stl, material=grain, midphase=args.midphase)
    ball = cd.Template.sphere(radius=RADIUS, material=grain)
    start = lattice()
    if args.jitter > 0.0:
        if not args.jitter < 0.5 * (SPACING - 2 * RADIUS):
            raise SystemExit(f"--jitter {args.jitter} m would let neighbours overlap (gap {SPACING - 2 * RADIUS} m)")
        start = start + np.random.default_rng(args.seed).uniform(-args.jitter, args.jitter, start.shape)
    for p in start:
        world.add_body(ball, position=tuple(p))
    omega = 2 * math.pi / args.period
    world.set_wall_motion(drum, angular_velocity=(0.0, omega, 0.0), center=(0.0, 0.0, 0.0))
    world.dt = args.dt
    if args.out:
        if os.path.exists(args.out):
            os.remove(args.out)
        world.record(args.out, every=min(SAMPLE_EVERY, args.duration))
    print(f"drum: {len(tris)} triangles ({args.stl}), {world.n_bodies} spheres, omega = {omega:.6g} rad/s, "
          f"dt = {args.dt:g} s, {args.duration:g} s", flush=True)

    every = min(SAMPLE_EVERY, args.duration)  # a shorter run is measured once, at its end
    steps_per_sample = int(round(every / args.dt))
    n_samples = int(round(args.duration / every))
    angles_c, angles_s, torques, times = [], [], [], []
    loop = 0.0
    for k in range(n_samples):
        t0 = time.perf_counter()
        world.step(steps_per_sample)
        loop += time.perf_counter() - t0
        if world.time >= args.measure_from - 1e-9:
            p = world.body_position
            times.append(world.time)
            angles_c.append(centroid_angle(p))
            angles_s.append(surface_angle(p))
            # The grains' torque on the drum about its axis (y); the motor supplies its opposite.
            torques.append(float(world.wall_torque(drum, about=(0, 0, 0))[1]))
    world.close()
    steps = n_samples * steps_per_sample
    result = {
        "code": "clumpdem", "spheres": world.n_bodies, "triangles": int(len(tris)), "steps": steps,
        "loop_s": loop, "sphere_steps_per_s": world.n_bodies * steps / loop,
        "angle_centroid_deg": summary(angles_c), "angle_surface_deg": summary(angles_s),
        "torque_on_drum_Nm": summary(torques), "measure_from": args.measure_from, "duration": args.duration,
        "neighbor_rebuilds": world.neighbor_rebuilds,
    }
    ac, asf, tq = result["angle_centroid_deg"], result["angle_surface_deg"], result["torque_on_drum_Nm"]
    print(f"dynamic angle of repose over t in [{args.measure_from:g}, {args.duration:g}] s ({ac['n']} samples): "
          f"centroid {ac['mean']:.2f} +- {ac['std']:.2f} deg, surface fit {asf['mean']:.2f} +- {asf['std']:.2f} deg")
    print(f"torque of the grains on the drum about its axis: {tq['mean']:.5g} +- {tq['std']:.2g} N m "
          f"(drive power {-tq['mean'] * omega:.4g} W)")
    print(f"loop {loop:.2f} s for {steps} steps: sphere_steps_per_s={result['sphere_steps_per_s']:.4g}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(result, f, indent=1)
    if args.png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        p, v = world.body_position, np.linalg.norm(world.body_velocity, axis=1)
        fig, ax = plt.subplots(figsize=(5, 5))
        ax.add_patch(plt.Circle((0, 0), R_DRUM, fill=False, color="k"))
        sc = ax.scatter(p[:, 0], p[:, 2], c=v, s=4, cmap="viridis")
        fig.colorbar(sc, label="speed (m/s)")
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("z (m)")
        ax.set_title(f"t = {world.time:.2f} s: repose {ac['mean']:.1f} deg (centroid), "
                     f"{asf['mean']:.1f} deg (surface)", fontsize=9)
        fig.savefig(args.png, dpi=120, bbox_inches="tight")
        print(f"wrote {args.png}" + (f" and {args.out}" if args.out else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
