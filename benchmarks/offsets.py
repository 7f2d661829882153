"""Every offset in one pass: a trial's extraction at its three offsets (``fluid.offset`` and the
uncertainty stage's ``uncertainty.offsets``: 3, 2 and 4 finest cells) against one offset alone.

Before the one-pass extraction each offset was a pass of its own over every dump (three passes);
now a chunk job reads each dump once and samples the three surfaces (and control volumes) from
the patches it read. Two cases, each setting in a fresh process (so that its peak memory is its
own), with the moving control volume on:

1. IBAMR's own eel3d run (``data/ibamr-eel3d``, 6 dumps of 3 levels): the chunk stage
   (``ibamr_chunks``) on all its dumps;
2. the production-size hierarchy h1 of ``benchmarks/fluid_scale.py`` (602 patches, finest cell
   l/250, written here into a temporary folder): the per-dump stage (``dump_terms_at``) on 3
   dumps, the fastest of the dumps after the process's first.

Each setting runs in ``REPEATS`` processes, one offset and three taken in turn, and the fastest
of each is kept (the machine's speed drifts over minutes).

Printed per case: seconds for one offset, for three in one pass, and for three passes (today's
cost before), the peak memory of each process, and the ratios. Last line: ``ratio <three
offsets in one pass over one offset, on h1>``.
Run: .venv/bin/python benchmarks/offsets.py   (about 4 minutes here)
"""

from __future__ import annotations

import argparse
import json
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from _record import recorded

ROOT = Path(__file__).resolve().parents[1]
OFFSETS = (3.0, 2.0, 4.0)
H1 = (32, 8)  # largest patch (cells per axis), processor files: fluid_scale.py's h1
REPEATS = 3  # processes per case and number of offsets, taken in turn


def _eel(offsets):
    from fishbeam.adapters.eel3d import eel_inputs, table_names
    from fishbeam.body.frames import head_frame
    from fishbeam.fluid.ibamr.extraction import ControlVolume, IBAMRCase, ibamr_chunks
    from fishbeam.fluid.ibamr.reader import list_dumps
    from fishbeam.units import CFDUnits

    run = ROOT / "data" / "ibamr-eel3d"
    n = table_names(run)
    kin, morph, _ = eel_inputs(
        run / "input3d_small", run / "eel3d.vertex", n["com"], n["rot"], n["trans"],
        run / "viz_eel3d" / "visit_dump.00040", console_log=run / "console.log",
    )  # fmt: skip
    frame = head_frame(kin, morph)
    case = IBAMRCase(
        1.0, 0.000139953646, CFDUnits(nondimensional=True), control=ControlVolume(True, body_volume=0.00339508)
    )
    dumps = list_dumps(run / "viz_eel3d")
    t0 = time.perf_counter()
    ibamr_chunks(dumps, kin, frame, morph, case, offsets=list(offsets))
    return {"seconds": time.perf_counter() - t0, "dumps": len(dumps)}


def _h1(folder, offsets):
    import xarray as xr

    from fishbeam.body.kinematics import FrameInterpolator, KinematicsInterpolator
    from fishbeam.body.morphology import on_grid
    from fishbeam.fluid.ibamr.extraction import CFDUnits, ControlVolume, IBAMRCase, SurfaceParameters, finest_cell
    from fishbeam.fluid.ibamr.dumpterms import dump_terms_at
    from fishbeam.fluid.ibamr.reader import VisItDump, list_dumps

    def load(name):
        with xr.open_dataset(folder / name) as ds:
            return ds.load()

    kin, morph, frame = load("kinematics.nc"), load("morphology.nc"), load("frame.nc")
    dumps = list_dumps(folder / "h1")
    units = CFDUnits(1e-3, 1e-3, 1e-6)
    finest = finest_cell(dumps, units)
    ki, cvol = KinematicsInterpolator(kin), ControlVolume(enabled=True)
    morph = on_grid(morph, ki.s)
    case = IBAMRCase(units=units, fluid_density=1000.0, viscosity=0.8301e-3, control=cvol)
    surfaces = []
    for o in offsets:  # what ibamr_chunks does once per chunk
        surface = SurfaceParameters(offset=o)
        offset = surface.offset_m(finest)
        surfaces.append((offset, cvol.counts(morph, surface, offset, finest)))
    walls = []
    for path in dumps:
        w0 = time.perf_counter()
        with VisItDump.open(path) as d:
            dump_terms_at(d, ki, FrameInterpolator(frame), morph, case, surfaces=surfaces)
        walls.append(time.perf_counter() - w0)
    return {"seconds": float(np.min(walls[1:])), "first": walls[0], "dumps": len(dumps)}


def _child(case, offsets, folder=""):
    out = subprocess.run(
        [sys.executable, __file__, "--child", case, ",".join(map(str, offsets)), str(folder)],
        check=True,
        capture_output=True,
        text=True,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--child", nargs=3, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        case, offsets, folder = args.child
        offsets = [float(o) for o in offsets.split(",")]
        r = _eel(offsets) if case == "eel3d" else _h1(Path(folder), offsets)
        r["peak_mib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        print(json.dumps(r))
        return
    folder = Path(tempfile.mkdtemp(prefix="fishbeam-offsets-"))
    ratios = {}
    try:
        sys.path.insert(0, str(Path(__file__).parent))
        from fishbeam.body.frames import orientation_dataset
        from fishbeam.validation.reference.larva import LarvaTrial
        from fishbeam.validation.reference.production import write_production_dumps

        larva = LarvaTrial()
        kin = larva.kinematics()
        kin.to_netcdf(folder / "kinematics.nc")
        larva.morphology().to_netcdf(folder / "morphology.nc")
        orientation_dataset(kin).to_netcdf(folder / "frame.nc")
        t0 = time.time()
        write_production_dumps(folder / "h1", 3, *H1)
        print(f"h1: 3 production-size dumps written in {time.time() - t0:.0f} s", flush=True)
        for case in ("eel3d", "h1"):
            # one and three offsets in turn, the fastest of each kept: this machine's speed drifts
            # by up to twice over minutes, and a drift within one pair must not decide the ratio
            runs = {1: [], 3: []}
            for _ in range(REPEATS):
                for k in runs:
                    runs[k].append(_child(case, OFFSETS[:k], folder))
            one, three = (min(runs[k], key=lambda r: r["seconds"]) for k in (1, 3))
            per = "per dump (fastest after the first)" if case == "h1" else f"for its {one['dumps']} dumps"
            ratios[case] = three["seconds"] / one["seconds"]
            print(
                f"{case}, control volume on, seconds {per}: one offset {one['seconds']:.2f} s "
                f"(peak {one['peak_mib']:.0f} MiB); three in one pass {three['seconds']:.2f} s "
                f"(peak {three['peak_mib']:.0f} MiB); three passes (before) {3 * one['seconds']:.2f} s; "
                f"three in one pass over one offset {ratios[case]:.2f}",
                flush=True,
            )
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    print(f"three offsets in one pass over one offset: eel3d {ratios['eel3d']:.2f}, h1 {ratios['h1']:.2f} (bar 1.3)")
    print(f"ratio {ratios['h1']:.2f}")


if __name__ == "__main__":
    if "--child" in sys.argv:
        main()
    else:
        with recorded(__file__):
            main()
