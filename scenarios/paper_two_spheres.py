#!/usr/bin/env python3
"""The paper's experiment 1 (method.md section 6): two spheres in a steel box.

Box x, y in [-2, 2] m, z in [0, 4] m (steel: E = 1e11 Pa, nu = 0.3, rho = 7800 kg/m^3);
spheres of radius 0.03 m (E = 1e5 Pa, nu = 0.3, rho = 500 kg/m^3) start at (-1, 0, 0.5) and
(1, 0, 0.5) at 2 m/s toward each other, fall, bounce on the floor, collide, fly apart to the
side walls and back. e = 0.9 and mu = 0.5 for every contact (the paper gives neither), 5 s of
simulated time at dt = 1e-5 s.

Writes results/paper_two_spheres.h5 (see docs/file-format.md) and results/paper_two_spheres.png
(both centres in the x-z plane and y over time, like the paper's figure 4).

    .venv/bin/python scenarios/paper_two_spheres.py [--duration 5] [--dt 1e-5] [--friction 0.5]
"""
from __future__ import annotations

import argparse
import os
import time

import clumpdem as cd

RADIUS = 0.03


def build_world(friction: float = 0.5, restitution: float = 0.9, dt: float = 1e-5,
                broadphase: str = "grid") -> cd.World:
    """The paper's scene, ready to run."""
    soft = cd.Material(young_modulus=1e5, poisson_ratio=0.3, density=500.0, name="soft")
    steel = cd.Material(young_modulus=1e11, poisson_ratio=0.3, density=7800.0, name="steel")
    world = cd.World(gravity=(0, 0, -9.81), broadphase=broadphase)
    # The paper's contacts are soft (E = 1e5 Pa) by design: overlaps reach about 15 % of the
    # radius, which the overlap warning (docs/method.md, run-time guards) would report.
    world.warn_overlap = False
    world.set_interaction(soft, soft, restitution=restitution, friction=friction)
    world.set_interaction(soft, steel, restitution=restitution, friction=friction)
    world.add_box(lower=(-2, -2, 0), upper=(2, 2, 4), material=steel)
    ball = cd.Template.sphere(radius=RADIUS, material=soft)
    world.add_body(ball, position=(-1, 0, 0.5), velocity=(2, 0, 0))
    world.add_body(ball, position=(1, 0, 0.5), velocity=(-2, 0, 0))
    world.dt = dt
    return world


def plot(h5_path: str, png_path: str, title: str) -> None:
    """Both centres in the x-z plane and y(t), from the HDF5 file alone."""
    import h5py
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with h5py.File(h5_path, "r") as f:
        t = f["time"][:]
        p = f["body/position"][: len(t)]
    fig, (ax_xz, ax_y) = plt.subplots(1, 2, figsize=(12, 4.5))
    for b, style in ((0, "C0-"), (1, "C3-")):
        ax_xz.plot(p[:, b, 0], p[:, b, 2], style, lw=1, label=f"sphere {b + 1}")
        ax_y.plot(t, p[:, b, 1], style, lw=1, label=f"sphere {b + 1}")
    ax_xz.set(xlabel="x, m", ylabel="z, m", title="centres in the x-z plane", xlim=(-2, 2))
    ax_y.set(xlabel="t, s", ylabel="y, m", title="y over time")
    for ax in (ax_xz, ax_y):
        ax.grid(alpha=0.3)
        ax.legend()
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(png_path, dpi=120)
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--duration", type=float, default=5.0, help="simulated time, s")
    ap.add_argument("--dt", type=float, default=1e-5, help="time step, s")
    ap.add_argument("--friction", type=float, default=0.5)
    ap.add_argument("--every", type=float, default=1e-3, help="recording interval, s")
    ap.add_argument("--out", default="results/paper_two_spheres", help="output path without extension")
    args = ap.parse_args()

    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    world = build_world(friction=args.friction, dt=args.dt)
    world.record(args.out + ".h5", every=args.every, overwrite=True)
    start = time.perf_counter()
    world.run(duration=args.duration)
    wall = time.perf_counter() - start
    world.close()
    plot(args.out + ".h5", args.out + ".png",
         f"Two spheres, e = 0.9, mu = {args.friction}, dt = {args.dt:g} s")
    p = world.body_position
    print(f"simulated {world.time:.3f} s in {world.step_count} steps, {wall:.2f} s wall time")
    print(f"final centres: {p[0].round(4).tolist()}  {p[1].round(4).tolist()}")
    print(f"max |y| = {abs(p[:, 1]).max():.3g} m, x1 + x2 = {p[0, 0] + p[1, 0]:.3g} m")
    print(f"wrote {args.out}.h5 and {args.out}.png")


if __name__ == "__main__":
    main()
