#!/usr/bin/env python3
"""Copy IBAMR VisIt dumps keeping only the variables fishbeam needs.

    tools/trim_ibamr_dumps.py SOURCE_VIZ_DIR DEST_VIZ_DIR [--keep P U]

``summary.samrai`` and ``dumps.visit`` are copied unchanged; every ``processor_cluster.*.samrai``
is rewritten with only the datasets of the kept variables (``P``; ``U.00``, ``U.01``, ``U.02``),
copied by HDF5 itself, so their chunking, filters (shuffle, deflate) and byte order stay as IBAMR
wrote them. The summary still lists the dropped variables; reading one fails with a "dataset
missing" error naming the file.
"""

import argparse
import re
import shutil
from pathlib import Path

import h5py


def trim(src: Path, dst: Path, keep):
    dst.mkdir(parents=True, exist_ok=True)
    if (src / "dumps.visit").exists():
        shutil.copy2(src / "dumps.visit", dst / "dumps.visit")
    pattern = re.compile(r"^(%s)(\.\d\d)?$" % "|".join(map(re.escape, keep)))
    for dump in sorted(p for p in src.iterdir() if p.is_dir() and p.name.startswith("visit_dump.")):
        out = dst / dump.name
        out.mkdir(exist_ok=True)
        shutil.copy2(dump / "summary.samrai", out / "summary.samrai")
        for cluster in sorted(dump.glob("processor_cluster.*.samrai")):
            with h5py.File(cluster, "r") as fin, h5py.File(out / cluster.name, "w") as fout:

                def visit(name, obj):
                    if isinstance(obj, h5py.Dataset) and pattern.match(name.rsplit("/", 1)[-1]):
                        parent = name.rsplit("/", 1)[0]
                        fin.copy(obj, fout.require_group(parent), name=name.rsplit("/", 1)[-1])

                fin.visititems(visit)


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("source", type=Path)
    ap.add_argument("dest", type=Path)
    ap.add_argument("--keep", nargs="+", default=["P", "U"])
    a = ap.parse_args()
    trim(a.source, a.dest, a.keep)
