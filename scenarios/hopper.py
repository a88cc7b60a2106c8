#!/usr/bin/env python3
"""A conical hopper discharging through its orifice, against Beverloo's correlation.

The hopper, written by this script as an ASCII STL file, is a cone of half-angle 30 degrees from
the vertical, open at the bottom (the orifice, diameter D at z = 0) and joined at its top to a
cylinder of radius 30 mm (open at the top): 64 segments around, the cone in rings of about a
grain's size, the cylinder in four. The polygon is inscribed in the circles (its orifice is
D cos(pi/64) = 0.9988 D across the flats). Grains: spheres of d = 3 mm (rho = 2500 kg/m^3,
E = 1e7 Pa, nu = 0.3, e = 0.5, mu = 0.5 between grains and with the hopper), dt = 2e-5 s.

Per orifice size (D/d = 5, 6.5 and 8 by default): the grains start on a jittered simple cubic
lattice (spacing 1.15 d) inside the hopper, the orifice closed by a plane at z = 0, and settle
for --settle s. The bulk density rho_b is measured in the settled fill (the grain centres in the
part of the bed at least 2 d from the walls, the lid and the free surface, over that part's
volume). The lid then drops away (5 m/s for 0.02 s, then at rest 0.1 m below), the grains
that fall below z = -10 d are removed (world.remove_bodies), and the discharged mass (the grains
below z = -d) is sampled every 5 ms until --max-fraction of the fill has left (or --duration).
The run also stops when nothing more has left in 0.2 s. The mass flow rate W is the slope of a
least-squares line through the samples between 20 % and 80 % of the mass discharged by the end. Beverloo's correlation W_B = C rho_b sqrt(g) (D - k d)^2.5 is given
for C = 0.58, k = 1.5, as is the C that fits each measurement with k = 1.5. Beverloo's
correlation is for flat-bottomed silos: a 30-degree cone discharges faster, so a ratio above 1
is expected; --half-angle 90 makes the bottom flat (an annulus around the orifice) for the
correlation's own case (docs/validation.md "Hopper discharge").

It prints a table, writes the figures as JSON (--json), the settling of the largest orifice's
fill as HDF5 (--out; removal needs the recording closed, so the discharge is not recorded) and a
picture (the discharged mass against time with the fits, and the largest case mid-discharge).

    .venv/bin/python scenarios/hopper.py                            # results/hopper.json, hopper.png
    .venv/bin/python scenarios/hopper.py --half-angle 90 --json results/hopper_flat.json --png hopper_flat.png
    .venv/bin/python scenarios/hopper.py --quick --json /tmp/h.json   # a smoke run, seconds
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from drum import write_stl  # noqa: E402  (the same ASCII STL writer)

D_GRAIN, DENSITY, YOUNG = 3e-3, 2500.0, 1e7
R_CYL, N_AROUND = 0.030, 64
G = 9.81
SAMPLE = 5e-3  # s between samples of the discharged mass
C_BEV, K_BEV = 0.58, 1.5


# --- geometry ---------------------------------------------------------------------------------------

def hopper_geometry(orifice: float, height: float, half_angle: float):
    """The cone's height and the hopper's total height for an orifice of diameter `orifice`, a
    cone of `half_angle` (rad from the vertical; pi/2: a flat bottom) and a cylinder `height` m
    tall above the cone."""
    h_cone = (R_CYL - orifice / 2) * math.cos(half_angle) / math.sin(half_angle)
    return h_cone, h_cone + height


def hopper_triangles(orifice: float, cyl_height: float, half_angle: float) -> np.ndarray:
    """(F, 3, 3) triangles of the open cone (or flat annulus) + cylinder, normals (b - a) x (c - a)
    pointing in."""
    h_cone, top = hopper_geometry(orifice, cyl_height, half_angle)
    slant = (R_CYL - orifice / 2) / math.sin(half_angle)
    sn, cs = math.sin(half_angle), math.cos(half_angle)
    # Rings: along the cone's slant in steps of about a grain, then up the cylinder in four.
    ss = np.linspace(0.0, slant, max(4, int(math.ceil(slant / D_GRAIN))) + 1)
    levels = [(orifice / 2 + s * sn, s * cs, True) for s in ss]
    levels += [(R_CYL, z, False) for z in np.linspace(h_cone, top, 5)[1:]]
    a = np.arange(N_AROUND) * 2 * math.pi / N_AROUND
    rings = [np.stack([r * np.cos(a), r * np.sin(a), np.full(N_AROUND, z)], 1) for r, z, _ in levels]
    out = []
    for k in range(len(rings) - 1):
        lo, hi = rings[k], rings[k + 1]
        on_cone = levels[k + 1][2]
        for i in range(N_AROUND):
            j = (i + 1) % N_AROUND
            for p, q, r in ((lo[i], lo[j], hi[i]), (lo[j], hi[j], hi[i])):
                c = (p + q + r) / 3
                radial = np.array([c[0], c[1], 0.0]) / math.hypot(c[0], c[1])
                inward = -cs * radial + np.array([0.0, 0.0, sn]) if on_cone else -radial
                if np.dot(np.cross(q - p, r - p), inward) < 0:
                    q, r = r, q
                out.append((p, q, r))
    return np.array(out)


def wall_clearance(p: np.ndarray, orifice: float, half_angle: float) -> np.ndarray:
    """Distance of points p (n, 3) from the hopper's (circular) side walls, positive inside; the
    cone's distance is measured normal to its surface (a flat bottom, z = 0, is left to the
    callers, whose points are above it)."""
    h_cone = (R_CYL - orifice / 2) * math.cos(half_angle) / math.sin(half_angle)
    rho = np.hypot(p[:, 0], p[:, 1])
    z = p[:, 2]
    cone = (orifice / 2 - rho) * math.cos(half_angle) + z * math.sin(half_angle)
    cyl = R_CYL - rho
    return np.where(z < h_cone, np.minimum(cone, cyl), cyl)


def fill_sites(orifice: float, half_angle: float, n: int, rng: np.random.Generator) -> np.ndarray:
    """The n lowest sites of a simple cubic lattice (spacing 1.15 d, jittered by up to 0.05 d)
    whose grains clear the hopper's wall and the lid by 0.1 d."""
    a, r = 1.15 * D_GRAIN, D_GRAIN / 2
    m = int(math.ceil(R_CYL / a))
    k = (np.arange(-m, m) + 0.5) * a
    layers = int(math.ceil(n * a ** 3 / (0.8 * math.pi * R_CYL ** 2 * a))) + 60
    x, y, z = np.meshgrid(k, k, (np.arange(layers) + 0.5) * a + 0.1 * D_GRAIN, indexing="ij")
    p = np.stack([x.ravel(), y.ravel(), z.ravel()], 1)
    p = p[wall_clearance(p, orifice, half_angle) > r + 0.1 * D_GRAIN + 0.05 * D_GRAIN * math.sqrt(3)]
    p = p[np.lexsort((p[:, 1], p[:, 0], p[:, 2]))]
    if len(p) < n:
        raise SystemExit(f"hopper: only {len(p)} lattice sites for {n} grains")
    p = p[:n] + rng.uniform(-0.05, 0.05, (n, 3)) * D_GRAIN
    return p


def bulk_density(p: np.ndarray, orifice: float, half_angle: float, mass: float,
                 rng: np.random.Generator) -> tuple[float, float, float]:
    """rho_b from the grain centres in the core of the bed (>= 2 d from the wall, the lid and the
    free surface), over the core's volume (Monte Carlo, 4e5 points); and the surface height
    (the 98th percentile of the centres' heights + d/2) and the core's volume."""
    surface = float(np.quantile(p[:, 2], 0.98)) + D_GRAIN / 2
    lo, hi = 2 * D_GRAIN, surface - 2 * D_GRAIN
    if hi <= lo:
        return float("nan"), surface, 0.0

    def inside(q):
        return (wall_clearance(q, orifice, half_angle) >= 2 * D_GRAIN) & (q[:, 2] >= lo) & (q[:, 2] <= hi)

    box = (2 * R_CYL) ** 2 * (hi - lo)
    q = np.column_stack([rng.uniform(-R_CYL, R_CYL, 400000), rng.uniform(-R_CYL, R_CYL, 400000),
                         rng.uniform(lo, hi, 400000)])
    volume = box * inside(q).mean()
    return float(inside(p).sum() * mass / volume), surface, float(volume)


def beverloo(rho_b: float, orifice: float, c: float = C_BEV, k: float = K_BEV) -> float:
    return c * rho_b * math.sqrt(G) * (orifice - k * D_GRAIN) ** 2.5


def flow_rate(t: np.ndarray, m: np.ndarray, total: float) -> tuple[float, float, int]:
    """Slope (kg/s) of the least-squares line through the samples with 20 % <= m <= 80 % of
    `total` (the discharged mass at the end), its standard error, and the number of samples."""
    sel = (m >= 0.2 * total) & (m <= 0.8 * total)
    if sel.sum() < 3:
        return float("nan"), float("nan"), int(sel.sum())
    (slope, icpt), cov = np.polyfit(t[sel], m[sel], 1, cov=True)
    return float(slope), float(math.sqrt(cov[0, 0])), int(sel.sum())


# --- one orifice -----------------------------------------------------------------------------------

def run_case(cd, ratio: float, args, rng: np.random.Generator, record: str = "") -> tuple[dict, np.ndarray | None]:
    orifice = ratio * D_GRAIN
    half_angle = math.radians(args.half_angle)
    tris = hopper_triangles(orifice, args.cylinder, half_angle)
    stl = f"{args.stl_prefix}_D{ratio:g}.stl"
    write_stl(stl, tris, "hopper")
    grain = cd.Material(young_modulus=YOUNG, poisson_ratio=0.3, density=DENSITY, name="grain")
    world = cd.World(gravity=(0, 0, -G), threads=args.threads)
    world.set_interaction(grain, grain, restitution=0.5, friction=0.5)
    hopper = world.add_mesh(stl, material=grain, midphase=args.midphase)
    lid = world.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=grain)
    ball = cd.Template.sphere(radius=D_GRAIN / 2, material=grain)
    mass = DENSITY * math.pi / 6 * D_GRAIN ** 3
    for p in fill_sites(orifice, half_angle, args.grains, rng):
        world.add_body(ball, position=tuple(p))
    world.dt = args.dt
    n0 = world.n_bodies
    if record:
        if os.path.exists(record):
            os.remove(record)
        world.record(record, every=0.05)
    t0 = time.perf_counter()
    world.run(args.settle)
    world.close()  # the recording ends here: removal needs it closed
    settle_s = time.perf_counter() - t0
    ke = world.kinetic_energy()
    rho_b, surface, core_volume = bulk_density(world.body_position, orifice, half_angle, mass, rng)
    fill_mass = n0 * mass
    print(f"D/d = {ratio:g}: {len(tris)} triangles, {n0} grains settled for {args.settle:g} s "
          f"({settle_s:.1f} s): KE {ke:.3g} J, surface at z = {1e3 * surface:.1f} mm, "
          f"rho_b = {rho_b:.1f} kg/m^3 (phi = {rho_b / DENSITY:.3f}, core {1e6 * core_volume:.1f} cm^3)", flush=True)

    # Open: the lid drops away, then stops well below the cut.
    t_open = world.time
    world.set_wall_motion(lid, velocity=(0, 0, -5.0))
    cut = -10 * D_GRAIN
    steps = int(round(SAMPLE / args.dt))
    times, discharged, removed = [0.0], [0.0], 0
    lid_moving, snapshot = True, None
    t1 = time.perf_counter()
    while world.time - t_open < args.duration - 1e-12:
        world.step(steps)
        if lid_moving and world.time - t_open >= 0.02 - 1e-12:
            world.set_wall_motion(lid, velocity=(0, 0, 0))
            lid_moving = False
        z = world.body_position[:, 2]
        gone = np.nonzero(z < cut)[0]
        if gone.size:
            world.remove_bodies(gone)
            removed += int(gone.size)
            z = world.body_position[:, 2]
        out = removed + int(np.count_nonzero(z < -D_GRAIN))
        times.append(world.time - t_open)
        discharged.append(out * mass)
        if snapshot is None and out >= 0.5 * n0:
            snapshot = world.body_position
        if out >= args.max_fraction * n0:
            break
        # Stalled (a flat bottom keeps its dead zones): nothing more left in the last 0.2 s.
        back = int(round(0.2 / SAMPLE))
        if out > 0 and len(discharged) > back and discharged[-1] == discharged[-1 - back]:
            break
    loop_s = time.perf_counter() - t1
    t, m = np.array(times), np.array(discharged)
    w, w_err, n_fit = flow_rate(t, m, float(m[-1]))
    w_bev = beverloo(rho_b, orifice)
    w_bev_06 = beverloo(0.6 * DENSITY, orifice)
    c_fit = w / (rho_b * math.sqrt(G) * (orifice - K_BEV * D_GRAIN) ** 2.5)
    res = {
        "D_over_d": ratio, "D_m": orifice, "grains": n0, "triangles": int(len(tris)),
        "settle_s": args.settle, "kinetic_energy_settled_J": ke, "surface_z_m": surface,
        "rho_b": rho_b, "packing_fraction": rho_b / DENSITY, "fill_mass_kg": fill_mass,
        "W_kg_s": w, "W_stderr_kg_s": w_err, "fit_samples": n_fit,
        "W_beverloo_kg_s": w_bev, "ratio": w / w_bev, "C_fit_k1.5": c_fit,
        "W_beverloo_rho0.6_kg_s": w_bev_06,
        "discharged_fraction": float(m[-1] / fill_mass), "discharge_time_s": float(t[-1]),
        "removed": removed, "loop_s": loop_s, "settle_wall_s": settle_s,
        "t": t.tolist(), "m": m.tolist(),
    }
    print(f"  discharged {100 * res['discharged_fraction']:.0f} % in {t[-1]:.3f} s ({loop_s:.1f} s): "
          f"W = {w:.4g} +- {w_err:.2g} kg/s ({n_fit} samples), Beverloo {w_bev:.4g} kg/s, "
          f"ratio {w / w_bev:.3f}, C = {c_fit:.3f} (k = 1.5)", flush=True)
    return res, snapshot


# --- the run ---------------------------------------------------------------------------------------

def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--ratios", default="5,6.5,8", help="orifice diameters D/d (default 5,6.5,8)")
    ap.add_argument("--grains", type=int, default=3000)
    ap.add_argument("--half-angle", type=float, default=30.0,
                    help="cone half-angle from the vertical, degrees (90: a flat-bottomed silo)")
    ap.add_argument("--cylinder", type=float, default=0.12, help="cylinder height above the cone, m")
    ap.add_argument("--settle", type=float, default=0.5, help="s of settling with the orifice closed")
    ap.add_argument("--duration", type=float, default=8.0, help="longest discharge, s")
    ap.add_argument("--max-fraction", type=float, default=0.9, help="stop once this fraction has left")
    ap.add_argument("--dt", type=float, default=2e-5)
    ap.add_argument("--quick", action="store_true", help="a smoke run: 400 grains, 0.1 s settling, 0.2 s")
    ap.add_argument("--stl-prefix", default="hopper", help="the STL files are <prefix>_D<D/d>.stl")
    ap.add_argument("--out", default="hopper.h5", help="HDF5 of the largest orifice's settling ('' for none)")
    ap.add_argument("--png", default="hopper.png", help="picture ('' for none)")
    ap.add_argument("--json", default="results/hopper.json", help="the figures ('' for none)")
    ap.add_argument("--midphase", default="bullet", choices=("bullet", "brute_force"))
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    if args.quick:
        args.grains, args.settle, args.duration, args.cylinder = 400, 0.1, 0.2, 0.03
    os.environ.setdefault("OMP_NUM_THREADS", str(args.threads))
    import clumpdem as cd

    ratios = [float(r) for r in args.ratios.split(",")]
    rng = np.random.default_rng(args.seed)
    print(f"hopper: cone half-angle {args.half_angle:g} deg, cylinder radius {1e3 * R_CYL:g} mm, "
          f"d = {1e3 * D_GRAIN:g} mm, {args.grains} grains, dt = {args.dt:g} s, isa={cd.World.vector_kernel_isa}",
          flush=True)
    results, snapshot = [], None
    t0 = time.perf_counter()
    for ratio in ratios:
        rec = args.out if (args.out and ratio == max(ratios)) else ""
        res, snap = run_case(cd, ratio, args, rng, rec)
        results.append(res)
        if ratio == max(ratios):
            snapshot = snap
    total_s = time.perf_counter() - t0

    print("\n| D/d | D (mm) | rho_b (kg/m^3) | W measured (kg/s) | W Beverloo (kg/s) | ratio | C fitted (k = 1.5) |")
    print("|---|---|---|---|---|---|---|")
    for r in results:
        print(f"| {r['D_over_d']:g} | {1e3 * r['D_m']:.1f} | {r['rho_b']:.0f} | {r['W_kg_s']:.4g} +- "
              f"{r['W_stderr_kg_s']:.1g} | {r['W_beverloo_kg_s']:.4g} | {r['ratio']:.3f} | {r['C_fit_k1.5']:.3f} |")
    # C fitted to all sizes at once with k fixed (least squares of W = C x).
    x = np.array([r["rho_b"] * math.sqrt(G) * (r["D_m"] - K_BEV * D_GRAIN) ** 2.5 for r in results])
    wv = np.array([r["W_kg_s"] for r in results])
    ok = np.isfinite(wv) & np.isfinite(x)
    c_all = float(np.dot(x[ok], wv[ok]) / np.dot(x[ok], x[ok])) if ok.any() else float("nan")
    print(f"C fitted to all sizes (k = 1.5): {c_all:.3f}; total {total_s:.1f} s")
    summary = {"cases": results, "C_fit_all_k1.5": c_all, "total_s": total_s, "grains": args.grains,
               "dt": args.dt, "settle_s": args.settle, "half_angle_deg": args.half_angle,
               "cylinder_radius_m": R_CYL, "d_m": D_GRAIN, "isa": cd.World.vector_kernel_isa,
               "quick": bool(args.quick), "threads": args.threads}
    if args.json:
        os.makedirs(os.path.dirname(os.path.abspath(args.json)), exist_ok=True)
        with open(args.json, "w") as f:
            json.dump(summary, f, indent=1)
        print(f"wrote {args.json}")
    if args.png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 4.5))
        for r in results:
            t, m = np.array(r["t"]), np.array(r["m"])
            line, = ax.plot(t, 1e3 * m, label=f"D/d = {r['D_over_d']:g}: W = {1e3 * r['W_kg_s']:.1f} g/s")
            sel = (m >= 0.2 * m[-1]) & (m <= 0.8 * m[-1])
            if sel.sum() >= 3:
                b = np.polyfit(t[sel], m[sel], 1)
                ax.plot(t[sel], 1e3 * np.polyval(b, t[sel]), "k--", lw=0.8)
        ax.set_xlabel("time since opening (s)")
        ax.set_ylabel("discharged mass (g)")
        ax.legend(fontsize=8)
        if snapshot is not None:
            sl = np.abs(snapshot[:, 1]) < 1.5 * D_GRAIN
            bx.scatter(snapshot[sl, 0], snapshot[sl, 2], s=3)
            r = results[ratios.index(max(ratios))]
            h_cone, top = hopper_geometry(r["D_m"], args.cylinder, math.radians(args.half_angle))
            xs = [-R_CYL, -R_CYL, -r["D_m"] / 2, None, r["D_m"] / 2, R_CYL, R_CYL]
            zs = [top, h_cone, 0.0, None, 0.0, h_cone, top]
            bx.plot(xs[:3], zs[:3], "k-", xs[4:], zs[4:], "k-")
            bx.set_ylim(-12 * D_GRAIN, r["surface_z_m"] + 3 * D_GRAIN)
            bx.set_aspect("equal")
            bx.set_title(f"D/d = {r['D_over_d']:g}, half discharged (|y| < 1.5 d)", fontsize=9)
            bx.set_xlabel("x (m)")
            bx.set_ylabel("z (m)")
        fig.savefig(args.png, dpi=110, bbox_inches="tight")
        print(f"wrote {args.png}" + (f" and {args.out}" if args.out else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
