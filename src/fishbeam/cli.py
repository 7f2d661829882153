"""The ``fishbeam`` command.

``fishbeam inspect-dump PATH [--json]``: what an IBAMR VisIt dump (or every dump of a ``viz_*``
folder) holds: time, iteration, levels with patches and cell sizes, the domain box, variables
with centring, depth and min/max, so that a user can see at once whether fishbeam reads the
files as IBAMR wrote them; every processor-cluster file it lists is opened, so a truncated one
is reported.

``fishbeam eel3d-inputs RUN_DIR OUT_DIR``: ``kinematics.nc`` and ``morphology.nc`` of a run of
IBAMR's ConstraintIB eel3d example (its input file, ``eel3d.vertex``, ``console.log``, the
``Eel3d/`` tables and a ``viz_*`` dump folder in RUN_DIR), see :mod:`fishbeam.eel3d`.
"""

from __future__ import annotations

import argparse
import json
import sys

from .ibamr import VisItDump, list_dumps
from .eel3d import eel_inputs, table_names
from .io import InputError, save_dataset


def _fmt(v):
    return "-" if v is None else f"{v:.6g}"


def _print_dump(info, out):
    out.write(f"{info['path']}\n")
    out.write(
        f"  time {info['time']:.9g}  iteration {info['iteration']}  {info['dimension']}-D  "
        f"processor-cluster files {info['processor_cluster_files']}\n"
    )
    out.write(f"  domain {info['domain_lower']} .. {info['domain_upper']}\n")
    out.write("  level  patches      cells  dx                                   ratio      box\n")
    for L in info["levels"]:
        dx = ", ".join(f"{v:.6g}" for v in L["dx"])
        ratio = "-" if L["ratio_to_coarser"] is None else "x".join(str(int(r)) for r in L["ratio_to_coarser"])
        out.write(
            f"  {L['level']:5d}  {L['patches']:7d}  {L['cells']:9d}  {dx:36s} {ratio:10s} "
            f"{L['box_lower']} .. {L['box_upper']}\n"
        )
    out.write("  variable      centring  depth  min .. max\n")
    for v in info["variables"]:
        rng = "; ".join(f"{_fmt(a)} .. {_fmt(b)}" for a, b in zip(v["min"], v["max"]))
        out.write(f"  {v['name']:12s}  {v['centring']:8s}  {v['depth']:5d}  {rng}\n")


def inspect_dump(args) -> int:
    try:
        infos = []
        for path in list_dumps(args.path):
            with VisItDump.open(path) as d:
                d.check_files()
                infos.append(d.describe())
    except InputError as exc:
        sys.stderr.write(f"fishbeam inspect-dump: {exc}\n")
        return 2
    if args.json:
        json.dump(infos if len(infos) > 1 else infos[0], sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        for info in infos:
            _print_dump(info, sys.stdout)
    return 0


def eel3d_inputs(args) -> int:
    from pathlib import Path

    run = Path(args.run_dir)
    names = table_names(run)
    try:
        viz = sorted(p for p in run.glob("viz_*") if p.is_dir())
        if not viz:
            raise InputError(f"{run}: holds no viz_* dump folder")
        kin, morph, info = eel_inputs(
            run / args.input,
            run / "eel3d.vertex",
            names["com"],
            names["rot"],
            names["trans"],
            list_dumps(viz[0])[0],
            run / "console.log",
        )
    except InputError as exc:
        sys.stderr.write(f"fishbeam eel3d-inputs: {exc}\n")
        return 2
    out = Path(args.out_dir)
    save_dataset(kin, out / "kinematics.nc", "eel3d_inputs", info)
    save_dataset(morph, out / "morphology.nc", "eel3d_inputs", info)
    sys.stdout.write(f"wrote {out / 'kinematics.nc'} ({kin.sizes['time']} times) and {out / 'morphology.nc'}\n")
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="fishbeam", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("inspect-dump", help="show what an IBAMR VisIt dump holds")
    p.add_argument("path", help="a visit_dump.NNNNN folder, its summary.samrai, or a viz_* folder")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=inspect_dump)
    e = sub.add_parser("eel3d-inputs", help="kinematics.nc and morphology.nc of an IBAMR eel3d run")
    e.add_argument("run_dir", help="the run folder (input file, eel3d.vertex, console.log, Eel3d/, viz_*/)")
    e.add_argument("out_dir", help="where to write kinematics.nc and morphology.nc")
    e.add_argument("--input", default="input3d_small", help="the run's input file name (default input3d_small)")
    e.set_defaults(func=eel3d_inputs)
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
