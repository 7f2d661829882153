"""Fluid forces on production-size IBAMR dumps: time and memory per dump, with and without the
moving control volume, against the raw read of the patches the stage touches.

Writes (with fishbeam's own IBAMR-format writer, into a temporary folder deleted afterwards) two
hierarchies around the bundled larva (3.8 mm, its kinematics and morphology) as production runs
of the method have them: 4 levels, ratio 2, finest cell l/250 (15.2 um, the method's 15.1 um),
every level cut into patches of at most 32^3 (h1, about 600 patches) or 22^3 cells (h2, about
2000), over 8 or 16 processor-cluster files, with the variables IBAMR writes (U, P, Omega node;
F, Div U cell), 1-D big-endian float32, chunked, shuffle + deflate. Then, per hierarchy and
setting, one fresh process runs the fluid stage on every dump in turn, as a chunk job does (what
``ibamr_chunk`` does per dump; its once-per-chunk set-up, the quadrature rule included, is not
timed), and reports per dump wall and CPU seconds, the process's peak resident memory so far
(``ru_maxrss``: Python and libraries included; a chunk's peak must not grow with its dumps), the
patches and bytes read, and the raw read of the touched P and U patches with h5py
(decompression included) in the same process after the stage, then the same patches read as the
stage reads them (:meth:`fishbeam.fluid.ibamr.reader.VisItDump.read_stored`, which inflates with
libdeflate: faster than h5py's read). The per-dump cost quoted is the
median over the dumps after each process's first (the first also pays the process's one-off
costs, printed on its own).

On h1 the method's own whole-field algorithm (every patch read, gradient fields formed on whole
levels, :class:`fishbeam.fluid.ibamr.sampler.WholeFieldSampler`) runs once on one dump, without the correction,
for comparison. Last line: ``ratio <stage with the correction / raw read of the touched
patches with h5py>`` on h1; the line before it also gives the stage over its own read.
Run: .venv/bin/python benchmarks/fluid_scale.py [--dumps 4]   (about 5 minutes here)
"""

import argparse
import json
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
from _record import recorded  # noqa: E402  (benchmarks/_record.py: the docs' benchmark page)

HIERARCHIES = {"h1": (32, 8), "h2": (22, 16)}  # largest patch (cells per axis), processor files


def write_trial(folder, n_dumps):
    """Kinematics, morphology, head frame and the dumps of both hierarchies under ``folder``."""
    from fishbeam.body.frames import orientation_dataset
    from fishbeam.validation.reference.larva import LarvaTrial

    larva = LarvaTrial()
    kin = larva.kinematics()
    kin.to_netcdf(folder / "kinematics.nc")
    larva.morphology().to_netcdf(folder / "morphology.nc")
    orientation_dataset(kin).to_netcdf(folder / "frame.nc")
    with ProcessPoolExecutor(2) as pool:  # the two hierarchies side by side, one core each
        jobs = [pool.submit(_write_hierarchy, folder, name, n_dumps) for name in HIERARCHIES]
        for job in jobs:
            print(job.result(), flush=True)


def _write_hierarchy(folder, name, n_dumps):
    from fishbeam.validation.reference.production import write_production_dumps

    size, files = HIERARCHIES[name]
    t0 = time.time()
    levels, dumps = write_production_dumps(folder / name, n_dumps, size, files)
    disk = sum(f.stat().st_size for f in dumps[0].glob("*.samrai")) / 1e6
    cells = sum(int(np.prod(u - a + 1)) for L in levels for a, u in L.boxes)
    return (
        f"{name}: {sum(len(L.boxes) for L in levels)} patches (per level {[len(L.boxes) for L in levels]}, at most "
        f"{size}^3 cells, {files} processor files), {cells / 1e6:.1f} M cells, {disk:.0f} MB per dump on disk "
        f"(U, P, Omega, F, Div U); {n_dumps} dumps written in {time.time() - t0:.0f} s"
    )


def run_one(folder, hierarchy, dumps_wanted, control, read_all=False):
    """The child: the fluid stage on ``dumps_wanted`` one after another in this process (as a
    chunk runs them), each followed by the raw read of what it touched (prints JSON, one row
    per dump)."""
    import h5py
    import xarray as xr

    from fishbeam.fluid.ibamr.extraction import (
        CFDUnits,
        ControlVolume,
        IBAMRCase,
        SurfaceParameters,
        dump_terms,
        finest_cell,
        quadrature_points,
    )
    from fishbeam.fluid.ibamr.reader import VisItDump, list_dumps
    from fishbeam.body.kinematics import FrameInterpolator, KinematicsInterpolator
    from fishbeam.body.morphology import on_grid

    def load(name):
        with xr.open_dataset(folder / name) as ds:
            return ds.load()

    kin, morph, frame = load("kinematics.nc"), load("morphology.nc"), load("frame.nc")
    dumps = list_dumps(folder / hierarchy)
    units = CFDUnits(1e-3, 1e-3, 1e-6)
    finest = finest_cell(dumps, units)
    surface, cvol = SurfaceParameters(), ControlVolume(enabled=control)
    # what fishbeam.fluid.ibamr.extraction.ibamr_chunk does once per chunk ...
    ki = KinematicsInterpolator(kin)
    morph = on_grid(morph, ki.s)
    offset = surface.offset_m(finest)
    counts = cvol.counts(morph, surface, offset, finest)
    points = quadrature_points(counts, surface.points_per_ring) if control else 0
    rows = []
    for dump in dumps_wanted:
        # ... and per dump, on a dump this process keeps open (timed)
        w0, c0 = time.perf_counter(), time.process_time()
        with VisItDump.open(dumps[dump]) as d:
            dump_terms(
                d,
                ki,
                FrameInterpolator(frame),
                morph,
                IBAMRCase(units=units, fluid_density=1000.0, viscosity=0.8301e-3, surface=surface, control=cvol),
                offset=offset,
                counts=counts,
                read_all=read_all,
            )
            wall, cpu = time.perf_counter() - w0, time.process_time() - c0
            peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # MiB (Linux reports kB)
            touched = [d.patches[i] for i in sorted(d.patches_read)]
            n_patches, bytes_read = len(d.patches), d.bytes_read
        files = {}
        r0 = time.perf_counter()
        nbytes = 0
        for p in touched:
            if p.cluster not in files:
                files[p.cluster] = h5py.File(dumps[dump] / f"processor_cluster.{p.cluster:05d}.samrai", "r")
            g = files[p.cluster][f"processor.{p.processor:05d}/level.{p.level:05d}/patch.{p.number:05d}"]
            for comp in ("P", "U.00", "U.01", "U.02"):
                nbytes += g[comp][()].nbytes
        raw = time.perf_counter() - r0
        for f in files.values():
            f.close()
        with VisItDump.open(dumps[dump]) as again:  # the same patches read as the stage reads them
            o0 = time.perf_counter()
            for p in touched:
                again.read_stored(p, "P")
                again.read_stored(p, "U")
            own = time.perf_counter() - o0
        rows.append(
            {
                "dump": dump,
                "wall": wall,
                "cpu": cpu,
                "peak_mib": peak,
                "patches_read": len(touched),
                "patches_total": n_patches,
                "bytes_read": bytes_read,
                "raw_read": raw,
                "own_read": own,
                "raw_bytes": nbytes,
                "quadrature_points": points,
            }
        )
    print(json.dumps(rows))


def _child(folder, name, dumps, control, read_all=False):
    """Dumps one after another in a fresh process (so that its peak memory is its own)."""
    args = [str(folder), name, ",".join(map(str, dumps)), "1" if control else "0", "1" if read_all else "0"]
    out = subprocess.run([sys.executable, __file__, "--child", *args], check=True, capture_output=True, text=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--dumps", type=int, default=4, help="dumps written per hierarchy (at least 2: the baseline reads the second)"
    )
    ap.add_argument(
        "--child", nargs=5, metavar=("FOLDER", "HIERARCHY", "DUMPS", "CONTROL", "ALL"), help=argparse.SUPPRESS
    )
    args = ap.parse_args()
    if args.child:
        folder, hierarchy, dumps, control, read_all = args.child
        run_one(Path(folder), hierarchy, [int(k) for k in dumps.split(",")], control == "1", read_all == "1")
        return
    if args.dumps < 2:
        ap.error("--dumps must be at least 2 (the whole-field baseline reads the second dump)")
    folder = Path(tempfile.mkdtemp(prefix="fishbeam-scale-"))
    try:
        write_trial(folder, args.dumps)
        results = {}
        for name in HIERARCHIES:
            for control in (False, True):
                rows = _child(folder, name, list(range(args.dumps)), control)
                for k, r in enumerate(rows):
                    print(
                        f"{name} {'with' if control else 'without'} correction, dump {r['dump']}"
                        f"{' (first of the process)' if k == 0 else ''}: "
                        f"{r['wall']:.2f} s wall, {r['cpu']:.2f} s CPU, peak {r['peak_mib']:.0f} MiB, "
                        f"{r['patches_read']}/{r['patches_total']} patches read "
                        f"({r['bytes_read'] / 1e6:.0f} MB as stored), "
                        f"{r['quadrature_points']} quadrature points; raw read of the touched P, U "
                        f"{r['raw_read']:.3f} s ({r['raw_bytes'] / 1e6:.0f} MB), fishbeam's read of them "
                        f"{r['own_read']:.3f} s; ratio {r['wall'] / r['raw_read']:.2f}",
                        flush=True,
                    )
                results[name, control] = rows
        # the method's own algorithm on one dump: every patch read, gradient fields on whole levels
        (base,) = _child(folder, "h1", [1], False, read_all=True)
        print(
            f"h1 whole-field algorithm (the method's), without correction, dump 1: {base['wall']:.2f} s wall, "
            f"peak {base['peak_mib']:.0f} MiB, {base['patches_read']}/{base['patches_total']} patches read",
            flush=True,
        )
        # per dump in a chunk: the dumps after a process's first (which also pays the process's
        # one-off costs: imports, loading the compiled sampler, first reads of the files)
        steady = {key: rows[1:] or rows for key, rows in results.items()}
        med = {key: float(np.median([r["wall"] for r in rows])) for key, rows in steady.items()}
        peak = {key: max(r["peak_mib"] for r in rows) for key, rows in results.items()}
        touched = {key: float(np.median([r["patches_read"] for r in rows])) for key, rows in steady.items()}
        raw = float(np.median([r["raw_read"] for r in steady["h1", True]]))
        own = float(np.median([r["own_read"] for r in steady["h1", True]]))
        for name in HIERARCHIES:
            print(
                f"{name}: median {med[name, False]:.2f} s per dump without the correction, {med[name, True]:.2f} s "
                f"with it (x{med[name, True] / med[name, False]:.2f}; dumps after each process's first; the "
                f"first {results[name, False][0]['wall']:.2f} / {results[name, True][0]['wall']:.2f} s); "
                f"peak of the {args.dumps}-dump process {peak[name, False]:.0f} / {peak[name, True]:.0f} MiB"
            )
        per_patch = {name: med[name, True] / touched[name, True] for name in HIERARCHIES}
        print(f"cost per touched patch, h2 over h1 (with the correction): {per_patch['h2'] / per_patch['h1']:.2f}")
        print(
            f"a 1000-dump trial (h1, with the correction): {1000 * med['h1', True] / 3600:.2f} core-hours; "
            f"jobs of peak {peak['h1', True]:.0f} MiB: {int(24 * 1024 // peak['h1', True])} fit in 24 GiB"
        )
        print(
            f"h1 dump 1 without correction: the whole-field algorithm takes "
            f"{base['wall'] / results['h1', False][1]['wall']:.1f} times fishbeam's stage (its dump 1, "
            f"the second of its process)"
        )
        print(
            f"h1 with the correction: median {med['h1', True]:.3f} s per dump; raw read of the touched P, U "
            f"with h5py {raw:.3f} s, fishbeam's own read of them (libdeflate, fishbeam.fluid.ibamr.hdf5_chunks) "
            f"{own:.3f} s: the stage is {med['h1', True] / own:.2f} times its own read"
        )
        print(f"ratio {med['h1', True] / raw:.2f}")
    finally:
        shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    if "--child" in sys.argv:  # a child prints its rows for the parent; only the parent records
        main()
    else:
        with recorded(__file__):
            main()
