#!/usr/bin/env python3
"""Converts a clumpdem template file of format_version 1 (or 2 in the HDF5 1.8 layout) to format_version 2 in the 1.10 layout.

Version 1 stored its strings as variable-length HDF5 strings and the provenance as one attribute
per key; reading those from a damaged file crashes libhdf5 1.10 (H5HG_read, H5Aiterate2), so
clumpdem no longer reads them (docs/file-format.md, "Template files"). This script reads the old
file with h5py and writes the same template in version 2 (fixed-length strings, provenance as the
string datasets provenance/key and provenance/value). Use it only on files you trust: it reads
them with the code paths that version 2 avoids. Files of format_version 2 written in the HDF5 1.8
layout (superblock 0, no metadata checksums: the development versions of issue 12) are rewritten
in the 1.10 layout that load_template requires.

    python tools/upgrade_template.py OLD.clump.h5 NEW.clump.h5

NEW must not exist. Numbers and arrays are copied bit for bit.
"""
import argparse
import sys

import h5py
import numpy as np


def fixed(text) -> np.ndarray:
    """A scalar fixed-length (NUL-padded) string of exactly the UTF-8 bytes of `text`."""
    b = text.encode("utf-8") if isinstance(text, str) else bytes(text)
    return np.array(b, dtype=f"S{max(len(b), 1)}")


def fixed_list(texts) -> np.ndarray:
    bs = [t.encode("utf-8") for t in texts]
    return np.array(bs, dtype=f"S{max([len(b) for b in bs] + [1])}")


def copy_attrs(src, dst) -> None:
    for name, value in src.attrs.items():
        if isinstance(value, (str, bytes)):
            dst.attrs[name] = fixed(value)
        else:
            dst.attrs.create(name, value, dtype=src.attrs.get_id(name).dtype)


def superblock_version(path: str) -> int:
    """The HDF5 superblock version (the byte after the signature at the file's start)."""
    with open(path, "rb") as f:
        head = f.read(9)
    return head[8] if len(head) == 9 else -1


def upgrade(old: str, new: str) -> None:
    layout_110 = superblock_version(old) >= 2
    with h5py.File(old, "r") as src:
        fmt = src.attrs.get("format")
        version = src.attrs.get("format_version")
        if isinstance(fmt, bytes):
            fmt = fmt.decode("utf-8", "replace")
        if fmt != "clumpdem-template":
            raise SystemExit(f"upgrade_template: '{old}' is not a clumpdem template file (format {fmt!r})")
        if version is None or int(version) not in (1, 2):
            raise SystemExit(f"upgrade_template: '{old}' has format_version {version}, not 1 or 2: nothing to convert")
        if int(version) == 2 and layout_110:
            raise SystemExit(f"upgrade_template: '{old}' is already format_version 2 in the 1.10 layout: nothing to convert")
        # w-: refuses an existing file; the 1.10 layout (checksummed superblock and object headers).
        with h5py.File(new, "w-", libver=("v110", "v110")) as dst:
            copy_attrs(src, dst)
            dst.attrs.create("format_version", 2, dtype=np.int32)
            for name in ("sphere_centers", "sphere_radii"):
                dst.create_dataset(name, data=src[name][()], dtype=src[name].dtype)
            for group in ("material", "report"):
                copy_attrs(src[group], dst.create_group(group))
            g = dst.create_group("provenance")
            if int(version) == 2:  # already the provenance datasets
                for name in ("key", "value"):
                    g.create_dataset(name, data=src["provenance"][name][()])
                return
            prov = src["provenance"].attrs
            keys = sorted(prov.keys(), key=lambda k: k.encode("utf-8"))  # std::map order: bytes
            values = [prov[k].decode("utf-8") if isinstance(prov[k], bytes) else str(prov[k]) for k in keys]
            g.create_dataset("key", data=fixed_list(keys))
            g.create_dataset("value", data=fixed_list(values))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old", help="template file of format_version 1 (or 2 in the 1.8 layout)")
    ap.add_argument("new", help="output path (must not exist)")
    args = ap.parse_args(argv)
    try:
        upgrade(args.old, args.new)
    except FileExistsError:
        raise SystemExit(f"upgrade_template: '{args.new}' already exists")
    print(f"upgrade_template: wrote '{args.new}' (format_version 2)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
