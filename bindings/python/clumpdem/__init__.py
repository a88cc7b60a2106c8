"""clumpdem: discrete element method for rigid clumps of spheres.

The compiled engine lives in ``clumpdem._core``; this package adds the Python conveniences
(a progress bar for :meth:`World.run`). The Bullet, ODE and HDF5 parts are the private modules
``_bullet``, ``_ode`` and ``_hdf5``, which ``_core`` imports on first use (``World(broadphase=
"bullet")``, ``World.record``, ``Template.save`` / ``load``), so ``import clumpdem`` maps none of
their libraries. All quantities are SI (m, kg, s, N, rad).
Arrays returned by :class:`World` and :class:`Template` properties are NumPy *copies*.
"""
from __future__ import annotations

import sys

from ._core import Material, Template, contact_models
from ._core import World as _World
from . import io

__all__ = ["Material", "Template", "World", "contact_models", "io"]
__version__ = "0.1.0"


class World(_World):
    """The simulation world. See ``docs/python-api.md``.

    ``World(gravity=(0, 0, -9.81), broadphase="grid", threads=1)``; broadphase is one of
    ``"grid"`` (the core's uniform grid, the default and the fastest), ``"bullet"`` (Bullet's
    btDbvtBroadphase), ``"bullet_sap"``, ``"ode"`` (ODE's hash space), ``"ode_sap"`` or ``"brute_force"``; all give
    the same pairs, so the same trajectory (``docs/python-api.md``, "Broadphase names").
    """

    def run(self, duration: float, dt: float | None = None, progress: bool | None = None) -> None:
        """Advance by ``round(duration / dt)`` steps, with the GIL released.

        ``dt`` (s) sets :attr:`dt` first. A progress bar is shown on a terminal (stderr is a
        TTY) unless ``progress=False``; otherwise the run is silent.
        """
        if dt is not None:
            self.dt = dt
        if progress is None:
            progress = sys.stderr.isatty()
        if not progress:
            self._run(duration)
            return
        # The same step count as _run (checked there: no overflow, a clear error for an absurd
        # duration / dt), in chunks of about 1 %, with a bar on stderr.
        total = self._steps_for(duration)
        chunk = max(1, total // 100)
        done = 0
        bar = _ProgressBar("run")
        try:
            while done < total:
                n = min(chunk, total - done)
                self.step(n)
                done += n
                bar(done / total, f"  t = {self.time:.4g} s")
        finally:
            bar.close()


class _ProgressBar:
    """A progress bar on stderr, called with the fraction done (and a note after it): template
    generation (``Template.*(progress=True)``, the default when stderr is a terminal) and
    :meth:`World.run`."""

    def __init__(self, label: str):
        self.label = label
        self.open = False

    def __call__(self, fraction: float, note: str = "") -> bool:
        bar = "#" * int(40 * fraction)
        sys.stderr.write(f"\r{self.label} [{bar:<40}] {100 * fraction:5.1f} %{note}")
        sys.stderr.flush()
        self.open = True
        if fraction >= 1.0:
            self.close()
        return True

    def close(self) -> None:
        if self.open:
            sys.stderr.write("\n")
            sys.stderr.flush()
            self.open = False
