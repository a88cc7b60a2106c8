"""Reading voxel images as a scanning user has them: raw volumes, .npy, HDF5 datasets and
stacks of 2-D TIFF/PNG slices. Every reader returns a 3-D boolean NumPy array with axis 0
along x (pass it to :meth:`clumpdem.Template.from_voxels`).

Grey-level data become occupancy by ``value > threshold`` (default: ``value > 0``, i.e. a
binary image); ``invert=True`` takes the dark phase instead.
"""
from __future__ import annotations

import glob as _glob
import os

import numpy as np

__all__ = ["read_raw", "read_npy", "read_hdf5", "read_slices", "to_occupancy"]


def to_occupancy(data, threshold: float | None = None, invert: bool = False) -> np.ndarray:
    """A 3-D boolean array from a 3-D numeric or boolean array."""
    a = np.asarray(data)
    if a.ndim != 3:
        raise ValueError(f"a voxel image must be 3-D (got {a.ndim} dimensions, shape {a.shape})")
    if a.dtype == bool:
        occ = a
    elif a.dtype.kind in "biuf":
        if a.dtype.kind == "f" and not np.isfinite(a).all():
            raise ValueError("the voxel image contains NaN or infinite values")
        occ = a > (0 if threshold is None else threshold)
    else:
        raise ValueError(f"a voxel image must be numeric or boolean (got dtype {a.dtype})")
    if invert:
        occ = ~occ
    if not occ.any():
        raise ValueError("the voxel image is empty (no occupied voxel)")
    return np.ascontiguousarray(occ)


def _existing(path) -> str:
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise ValueError(f"no such file: '{path}'")
    return path


def read_raw(path, shape, dtype="uint8", order: str = "C", offset: int = 0, threshold=None,
             invert: bool = False) -> np.ndarray:
    """A headerless raw volume of ``shape`` (nx, ny, nz) elements of ``dtype`` (NumPy notation,
    e.g. ``"uint8"``, ``"<u2"``, ``"float32"``) after ``offset`` header bytes; ``order="F"`` when
    x varies fastest in the file (the usual layout of CT exports), ``"C"`` when z does."""
    path = _existing(path)
    shape = tuple(int(s) for s in shape)
    if len(shape) != 3 or min(shape) <= 0:
        raise ValueError(f"shape must be three positive sizes (got {shape})")
    dt = np.dtype(dtype)
    need = offset + dt.itemsize * int(np.prod(shape))
    size = os.path.getsize(path)
    if size != need:
        raise ValueError(f"'{path}' has {size} bytes, but shape {shape} of {dt} after {offset} header bytes needs {need}")
    data = np.fromfile(path, dtype=dt, offset=offset).reshape(shape, order=order)
    return to_occupancy(data, threshold, invert)


def read_npy(path, threshold=None, invert: bool = False) -> np.ndarray:
    """A 3-D array saved with ``numpy.save``."""
    path = _existing(path)
    try:
        data = np.load(path, allow_pickle=False)
    except (ValueError, OSError) as e:
        raise ValueError(f"cannot read '{path}' as a .npy file: {e}") from None
    return to_occupancy(data, threshold, invert)


def read_hdf5(path, dataset: str, threshold=None, invert: bool = False) -> np.ndarray:
    """A 3-D dataset of an HDF5 file (h5py)."""
    import h5py

    path = _existing(path)
    try:
        with h5py.File(path, "r") as f:
            if dataset not in f:
                raise ValueError(f"'{path}' has no dataset '{dataset}' (it has: {', '.join(f.keys())})")
            data = f[dataset][()]
    except OSError as e:
        raise ValueError(f"cannot read '{path}' as an HDF5 file: {e}") from None
    return to_occupancy(data, threshold, invert)


def read_slices(paths, threshold=None, invert: bool = False) -> np.ndarray:
    """A stack of 2-D slices (TIFF, PNG or anything Pillow reads), one file per z, given as a
    list of paths or a glob pattern (sorted by name). Slice rows become y, columns x; the
    result has shape (nx, ny, nz). Multi-page TIFF files contribute every page."""
    from PIL import Image, ImageSequence

    if isinstance(paths, (str, os.PathLike)):
        pattern = os.fspath(paths)
        paths = sorted(_glob.glob(pattern))
        if not paths:
            raise ValueError(f"no slice files match '{pattern}'")
    planes = []
    for p in paths:
        p = _existing(p)
        try:
            with Image.open(p) as im:
                for page in ImageSequence.Iterator(im):
                    a = np.asarray(page.convert("F") if page.mode not in ("1", "L", "I;16", "I", "F") else page)
                    if a.ndim != 2:
                        raise ValueError(f"slice '{p}' is not a 2-D grey image")
                    planes.append(a)
        except OSError as e:
            raise ValueError(f"cannot read slice '{p}': {e}") from None
    if len({pl.shape for pl in planes}) != 1:
        raise ValueError(f"slices differ in size: {sorted({pl.shape for pl in planes})}")
    stack = np.stack(planes, axis=-1)  # (rows = y, columns = x, z)
    return to_occupancy(np.transpose(stack, (1, 0, 2)), threshold, invert)
