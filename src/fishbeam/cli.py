"""The ``fishbeam`` command.

``fishbeam inspect-dump PATH [--json]``: what an IBAMR VisIt dump (or every dump of a ``viz_*``
folder) holds: time, iteration, levels with patches and cell sizes, the domain box, variables
with centring, depth and min/max, so that a user can see at once whether fishbeam reads the
files as IBAMR wrote them; every processor-cluster file it lists is opened, so a truncated one
is reported.

``fishbeam import-kinematics FILE --format dlc|sleap|csv|npy [--settings YAML] [options] -o OUT``:
``kinematics.nc`` from a tracker's midline keypoints (DeepLabCut, SLEAP, plain CSV or NumPy), see
:mod:`fishbeam.adapters.trackers`; every option is also a key of the settings file.

``fishbeam eel3d-inputs RUN_DIR OUT_DIR``: ``kinematics.nc`` and ``morphology.nc`` of a run of
IBAMR's ConstraintIB eel3d example (its input file, ``eel3d.vertex``, ``console.log``, the
``Eel3d/`` tables and a ``viz_*`` dump folder in RUN_DIR), see :mod:`fishbeam.adapters.eel3d`.
"""

from __future__ import annotations

import argparse
import json
import sys

from fishbeam.adapters.eel3d import eel_inputs, table_names
from fishbeam.adapters.trackers import FORMATS, import_kinematics, settings_from_mapping
from fishbeam.fluid.ibamr.reader import VisItDump, list_dumps
from fishbeam.io import InputError, OutputError, save_dataset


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
        if not run.is_dir():
            raise InputError(f"{run}: the run folder does not exist")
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
            console_log=run / "console.log",
        )
        out = Path(args.out_dir)
        save_dataset(kin, out / "kinematics.nc", "eel3d_inputs", info)
        save_dataset(morph, out / "morphology.nc", "eel3d_inputs", info)
    except (InputError, OSError) as exc:
        sys.stderr.write(f"fishbeam eel3d-inputs: {exc}\n")
        return 2
    sys.stdout.write(f"wrote {out / 'kinematics.nc'} ({kin.sizes['time']} times) and {out / 'morphology.nc'}\n")
    return 0


def _check_output(out, inputs):
    """Refuse an output path that is one of the inputs (it would overwrite the tracker's file) or
    a folder, before anything is read."""
    for p in inputs:
        if p.exists() and out.exists() and out.resolve() == p.resolve():
            raise OutputError(f"{out}: is the input file itself; writing it would overwrite it (give another -o)")
    if out.is_dir():
        raise OutputError(f"{out}: is a folder; give the kinematics.nc file to write (-o)")


def import_kinematics_cmd(args) -> int:
    from pathlib import Path

    import yaml

    try:
        values = {}
        if args.settings:
            with open(args.settings) as fh:
                values = yaml.safe_load(fh) or {}
            if not isinstance(values, dict):
                raise InputError(f"{args.settings}: not a mapping of import settings")
        for key in (
            "fps",
            "scale",
            "keypoints",
            "individual",
            "n_nodes",
            "length",
            "min_likelihood",
            "max_gap",
            "smoothing",
            "frames",
        ):
            v = getattr(args, key)
            if v is not None:
                values[key] = v
        if args.y_up:
            values["y_down"] = False
        settings = settings_from_mapping(values, args.settings or "command line")
        _check_output(Path(args.output), [Path(args.file)] + ([Path(args.settings)] if args.settings else []))
        kin = import_kinematics(args.file, args.format, settings)
        save_dataset(kin, Path(args.output), "import_kinematics", {"format": args.format, **settings.__dict__})
    except (InputError, OSError) as exc:
        sys.stderr.write(f"fishbeam import-kinematics: {exc}\n")
        return 2
    sys.stdout.write(
        f"wrote {args.output}: {kin.sizes['time']} frames, {kin.sizes['s']} nodes, body length "
        f"{kin.attrs['body_length']:.6g} m (raw lengths {kin.attrs['raw_length_relative_range']}), "
        f"{kin.attrs['points_filled']} points filled\n"
    )
    return 0


class _Parser(argparse.ArgumentParser):
    """argparse, with a hint where it takes a negative number in exponent form for an option."""

    def error(self, message):
        if "expected one argument" in message:
            message += " (a negative value such as -1e-5 must be written --option=-1e-5)"
        super().error(message)


def main(argv=None) -> int:
    parser = _Parser(prog="fishbeam", description=__doc__.splitlines()[0])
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
    k = sub.add_parser("import-kinematics", help="kinematics.nc from DeepLabCut, SLEAP, CSV or NumPy midline tracks")
    k.add_argument("file", help="the tracker's file")
    k.add_argument("--format", required=True, choices=FORMATS, help="dlc (.h5/.csv), sleap (analysis .h5), csv, npy")
    k.add_argument("-o", "--output", required=True, help="kinematics.nc to write")
    k.add_argument("--settings", help="YAML file of import settings (the options below override it)")
    k.add_argument("--fps", type=float, help="frames per second")
    k.add_argument("--scale", type=float, help="metres per pixel (file unit)")
    k.add_argument("--y-up", action="store_true", help="the file's y axis points up (default: down, as in images)")
    k.add_argument("--keypoints", help="head-to-tail keypoint names, comma-separated (default: the file's order)")
    k.add_argument("--individual", help="the animal to take (default: the only one)")
    k.add_argument("--n-nodes", dest="n_nodes", type=int, help="centreline nodes (default 41)")
    k.add_argument("--length", type=float, help="body length [m] (default: the median frame's)")
    k.add_argument(
        "--min-likelihood",
        dest="min_likelihood",
        type=float,
        help="tracked points below it become gaps (default 0.6; 0 keeps all)",
    )
    k.add_argument("--max-gap", dest="max_gap", type=int, help="longest gap filled, frames (default 5)")
    k.add_argument("--smoothing", type=float, help="Gaussian smoothing in time, s (default 0)")
    k.add_argument("--frames", help="first,last frame kept (inclusive)")
    k.set_defaults(func=import_kinematics_cmd)
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
