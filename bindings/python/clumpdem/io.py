"""Reading voxel images as a scanning user has them: raw volumes, .npy, HDF5 datasets and
stacks of 2-D TIFF/PNG slices. Every reader returns a 3-D boolean NumPy array with axis 0
along x (pass it to :meth:`clumpdem.Template.from_voxels`).

Grey-level data become occupancy by ``value > threshold`` (default: ``value > 0``, i.e. a
binary image); ``invert=True`` takes the dark phase instead.
"""
from __future__ import annotations

import glob as _glob
from io import BytesIO as _BytesIO
import math
import operator
import os

import numpy as np
import numpy.lib.format as npformat

__all__ = ["read_raw", "read_npy", "read_hdf5", "read_slices", "to_occupancy", "DEFAULT_MAX_BYTES", "SLICE_FORMATS"]


def to_occupancy(data, threshold: float | None = None, invert: bool = False) -> np.ndarray:
    """A 3-D boolean array from a 3-D numeric or boolean array."""
    a = np.asarray(data)
    if a.ndim != 3:
        raise ValueError(f"a voxel image must be 3-D (got {a.ndim} dimensions, shape {a.shape})")
    occ = _occupied(a, threshold, invert)
    if not occ.any():
        raise ValueError("the voxel image is empty (no occupied voxel)")
    return np.ascontiguousarray(occ)


def _occupied(a: np.ndarray, threshold, invert: bool) -> np.ndarray:
    """value > threshold (a boolean array as it is), inverted on request; any shape."""
    if a.dtype == bool:
        occ = a
    elif a.dtype.kind in "biuf":
        if a.dtype.kind == "f" and not np.isfinite(a).all():
            raise ValueError("the voxel image contains NaN or infinite values")
        occ = a > (0 if threshold is None else threshold)
    else:
        raise ValueError(f"a voxel image must be numeric or boolean (got dtype {a.dtype})")
    return ~occ if invert else occ


# The most bytes a reader decodes (the raw data before thresholding): a file that would need
# more is refused before anything is allocated; pass max_bytes= to allow more.
DEFAULT_MAX_BYTES = 2 << 30
# The image formats read_slices reads (Pillow format names).
SLICE_FORMATS = ("TIFF", "PNG", "BMP", "JPEG", "PPM")


def _fspath(path, what="file") -> str:
    """os.fspath, refusing what the C library would truncate or misread."""
    try:
        path = os.fspath(path)
    except TypeError:
        raise ValueError(f"{what} name must be a str or os.PathLike (got {type(path).__name__})") from None
    if isinstance(path, bytes):
        path = os.fsdecode(path)
    if "\0" in path:
        raise ValueError(f"{what} name {path!r} contains a NUL byte")
    if not path:
        raise ValueError(f"{what} name is empty")
    return path


def _existing(path) -> str:
    path = _fspath(path)
    if not os.path.isfile(path):
        raise ValueError(f"no such file: '{path}'")
    return path


def _check_size(path, what: str, nbytes: int, max_bytes) -> None:
    limit = DEFAULT_MAX_BYTES if max_bytes is None else int(max_bytes)
    if nbytes > limit:
        raise ValueError(f"'{path}': {what} needs {nbytes} bytes ({nbytes / 2**30:.3g} GiB), more than the limit of "
                         f"{limit} bytes; pass max_bytes= to allow more")


def _voxel_dtype(path, dtype) -> np.dtype:
    try:
        dt = np.dtype(dtype)
    except (TypeError, ValueError) as e:
        raise ValueError(f"'{path}': {dtype!r} is not a NumPy dtype ({e})") from None
    if dt.hasobject or dt.fields is not None or dt.subdtype is not None or dt.kind not in "biuf":
        raise ValueError(f"'{path}': a voxel image must be of a boolean, integer or float dtype (got {dt})")
    return dt


def _shape3(path, shape) -> tuple:
    try:
        shape = tuple(operator.index(s) for s in shape)
    except TypeError:
        raise ValueError(f"'{path}': shape must be three positive integers (got {shape!r})") from None
    if len(shape) != 3 or min(shape) <= 0:
        raise ValueError(f"'{path}': shape must be three positive integers (got {shape})")
    return shape


def read_raw(path, shape, dtype="uint8", order: str = "C", offset: int = 0, threshold=None,
             invert: bool = False, max_bytes: int | None = None) -> np.ndarray:
    """A headerless raw volume of ``shape`` (nx, ny, nz) elements of ``dtype`` (NumPy notation,
    e.g. ``"uint8"``, ``"<u2"``, ``"float32"``) after ``offset`` header bytes; ``order="F"`` when
    x varies fastest in the file (the usual layout of CT exports), ``"C"`` when z does.
    The file's size must be exactly ``offset`` plus the data; at most ``max_bytes`` of data
    (default :data:`DEFAULT_MAX_BYTES`, 2 GiB)."""
    path = _existing(path)
    shape = _shape3(path, shape)
    dt = _voxel_dtype(path, dtype)
    if order not in ("C", "F"):
        raise ValueError(f"'{path}': order must be 'C' or 'F' (got {order!r})")
    try:
        offset = operator.index(offset)
    except TypeError:
        raise ValueError(f"'{path}': offset must be an integer number of bytes (got {offset!r})") from None
    if offset < 0:
        raise ValueError(f"'{path}': offset must be >= 0 (got {offset})")
    count = math.prod(shape)
    need = offset + dt.itemsize * count
    size = os.path.getsize(path)
    if size != need:
        raise ValueError(f"'{path}' has {size} bytes, but shape {shape} of {dt} after {offset} header bytes needs {need}")
    _check_size(path, f"shape {shape} of {dt}", dt.itemsize * count, max_bytes)
    try:
        data = np.fromfile(path, dtype=dt, count=count, offset=offset).reshape(shape, order=order)
    except (OSError, ValueError) as e:
        raise ValueError(f"cannot read '{path}' as a raw volume: {e}") from None
    return to_occupancy(data, threshold, invert)


NPY_MAX_HEADER = 10000  # bytes of a .npy header (numpy.lib.format's max_header_size)


def read_npy(path, threshold=None, invert: bool = False, max_bytes: int | None = None) -> np.ndarray:
    """A 3-D array saved with ``numpy.save`` (format versions 1.0 and 2.0; no pickles, no
    structured dtypes). The header is checked before any data is read: a 3-D shape, a
    boolean or numeric dtype, and no more data than the file holds and ``max_bytes`` allows."""
    path = _existing(path)
    try:
        with open(path, "rb") as fp:
            try:
                version = npformat.read_magic(fp)
            except Exception as e:  # noqa: BLE001 - numpy raises several types for a bad magic
                raise ValueError(f"not a .npy file ({e})") from None
            if version not in ((1, 0), (2, 0)):
                raise ValueError(f"unsupported .npy format version {version[0]}.{version[1]} (expected 1.0 or 2.0)")
            # The header's length, checked before NumPy reads that many bytes (a 36-byte file
            # declaring a 2 GB header was a MemoryError: regressions/py_npy/75ca28777879).
            width = 2 if version == (1, 0) else 4
            raw = fp.read(width)
            left = os.fstat(fp.fileno()).st_size - fp.tell()
            hlen = int.from_bytes(raw, "little")
            if len(raw) < width or hlen > left:
                raise ValueError(f"the header declares {hlen if len(raw) == width else '?'} bytes but the file holds "
                                 f"only {max(left, 0)} after the header's length")
            if hlen > NPY_MAX_HEADER:
                raise ValueError(f"the header declares {hlen} bytes (at most {NPY_MAX_HEADER}, as NumPy's own limit)")
            fp.seek(-width, os.SEEK_CUR)
            header = (npformat.read_array_header_1_0 if version == (1, 0) else npformat.read_array_header_2_0)(fp)
            shape, fortran, dt = header
            dt = _voxel_dtype(path, dt)
            if len(shape) != 3:
                raise ValueError(f"a voxel image must be 3-D (got shape {shape})")
            count = math.prod(shape)
            nbytes = count * dt.itemsize
            start = fp.tell()
            size = os.fstat(fp.fileno()).st_size
            if size - start < nbytes:
                raise ValueError(f"the header declares shape {shape} of {dt} ({nbytes} bytes) but the file holds "
                                 f"only {size - start} bytes of data")
            _check_size(path, f"shape {shape} of {dt}", nbytes, max_bytes)
            data = np.fromfile(fp, dtype=dt, count=count)
            if data.size != count:
                raise ValueError(f"the file ends after {data.size} of {count} elements")
            data = data.reshape(shape, order="F" if fortran else "C")
    except ValueError as e:
        msg = str(e)
        raise ValueError(msg if msg.startswith(f"'{path}'") else f"cannot read '{path}' as a .npy file: {msg}") from None
    except MemoryError:
        raise
    except Exception as e:  # noqa: BLE001 - EOFError, SyntaxError, TokenError, OSError, ...
        raise ValueError(f"cannot read '{path}' as a .npy file: {type(e).__name__}: {e}") from None
    return to_occupancy(data, threshold, invert)


def read_hdf5(path, dataset: str, threshold=None, invert: bool = False, max_bytes: int | None = None) -> np.ndarray:
    """A 3-D dataset of an HDF5 file (h5py). At most ``max_bytes`` of data (the dataset's
    uncompressed size; default 2 GiB) are read."""
    import h5py

    path = _existing(path)
    if not isinstance(dataset, str):
        raise ValueError(f"'{path}': the dataset name must be a str (got {type(dataset).__name__})")
    if "\0" in dataset:
        raise ValueError(f"'{path}': dataset name {dataset!r} contains a NUL byte")
    try:
        with h5py.File(path, "r") as f:
            if dataset not in f:
                raise ValueError(f"'{path}' has no dataset '{dataset}' (it has: {', '.join(f.keys())})")
            d = f[dataset]
            if not isinstance(d, h5py.Dataset):
                raise ValueError(f"'{path}': '{dataset}' is a {type(d).__name__}, not a dataset")
            dt = _voxel_dtype(path, d.dtype)
            if d.ndim != 3:
                raise ValueError(f"'{path}': dataset '{dataset}' must be 3-D (got shape {d.shape})")
            _check_size(path, f"dataset '{dataset}' of shape {d.shape} and {dt}", math.prod(d.shape) * dt.itemsize,
                        max_bytes)
            data = d[()]
    except ValueError as e:
        msg = str(e)
        raise ValueError(msg if msg.startswith(f"'{path}'") else f"cannot read '{path}' as an HDF5 file: {msg}") from None
    except MemoryError:
        raise
    except Exception as e:  # noqa: BLE001 - h5py raises OSError, KeyError, TypeError, RuntimeError
        raise ValueError(f"cannot read '{path}' as an HDF5 file: {type(e).__name__}: {e}") from None
    return to_occupancy(data, threshold, invert)


def read_slices(paths, threshold=None, invert: bool = False, max_bytes: int | None = None) -> np.ndarray:
    """A stack of 2-D slices (TIFF, PNG or anything Pillow reads), one file per z, given as a
    list of paths or a glob pattern (sorted by name). Slice rows become y, columns x; the
    result has shape (nx, ny, nz). Multi-page TIFF files contribute every page. At most
    ``max_bytes`` of decoded slices (default 2 GiB). Formats: :data:`SLICE_FORMATS`."""
    from PIL import Image, ImageSequence

    if isinstance(paths, (str, bytes, os.PathLike)):
        pattern = _fspath(paths, "slice pattern")
        paths = sorted(_glob.glob(pattern))
        if not paths:
            raise ValueError(f"no slice files match '{pattern}'")
    try:
        paths = list(paths)
    except TypeError:
        raise ValueError(f"slices must be a glob pattern or a list of paths (got {type(paths).__name__})") from None
    if not paths:
        raise ValueError("no slice files given")
    # Each slice becomes occupancy as soon as it is decoded (value > threshold is the same per
    # slice as over the stack), so that the reader holds 2 bytes per voxel (the slices, then the
    # volume) and one slice decoded at up to 4 bytes per pixel: max_bytes bounds that sum.
    planes = []  # boolean, rows = y, columns = x
    held = 0  # voxels in planes
    for p in paths:
        p = _existing(p)
        # The file is read whole (bounded by max_bytes) and decoded from memory, so that a length
        # in a damaged header allocates nothing beyond it; only the formats named here are tried
        # (Pillow's sniffing of every format it knows met plugins that believe any header).
        _check_size(p, "the file", os.path.getsize(p), max_bytes)
        with open(p, "rb") as f:
            data = f.read()
        try:
            with Image.open(_BytesIO(data), formats=SLICE_FORMATS) as im:
                for page in ImageSequence.Iterator(im):
                    w, h = page.size
                    _check_size(p, f"the slices up to this one ({len(planes) + 1} planes of up to {w} x {h} pixels)",
                                2 * (held + w * h) + 4 * w * h, max_bytes)
                    a = np.asarray(page.convert("F") if page.mode not in ("1", "L", "I;16", "I", "F") else page)
                    if a.ndim != 2:
                        raise ValueError(f"slice '{p}' is not a 2-D grey image")
                    if planes and a.shape != planes[0].shape:
                        raise ValueError(f"slices differ in size: {sorted({planes[0].shape, a.shape})} ('{p}')")
                    planes.append(_occupied(a, threshold, invert))
                    held += a.size
                    del a
        except ValueError as e:
            msg = str(e)
            raise ValueError(msg if f"'{p}'" in msg else f"cannot read slice '{p}': {msg}") from None
        except MemoryError:
            raise
        except Exception as e:  # noqa: BLE001 - OSError, DecompressionBombError, SyntaxError, ...
            raise ValueError(f"cannot read slice '{p}': {type(e).__name__}: {e}") from None
    volume = np.empty((planes[0].shape[1], planes[0].shape[0], len(planes)), dtype=bool)  # (x, y, z)
    for z, pl in enumerate(planes):
        volume[:, :, z] = pl.T
    del planes
    return to_occupancy(volume)

