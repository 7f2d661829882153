"""The ``fishbeam`` command.

``fishbeam inspect-dump PATH [--json]``: what an IBAMR VisIt dump (or every dump of a ``viz_*``
folder) holds: time, iteration, levels with patches and cell sizes, the domain box, variables
with centring, depth and min/max, so that a user can see at once whether fishbeam reads the
files as IBAMR wrote them.
"""

from __future__ import annotations

import argparse
import json
import sys

from .ibamr import VisItDump, list_dumps
from .io import InputError


def _fmt(v):
    return "-" if v is None else f"{v:.6g}"


def _print_dump(info, out):
    out.write(f"{info['path']}\n")
    out.write(f"  time {info['time']:.9g}  iteration {info['iteration']}  {info['dimension']}-D  "
              f"processor-cluster files {info['processor_cluster_files']}\n")
    out.write(f"  domain {info['domain_lower']} .. {info['domain_upper']}\n")
    out.write("  level  patches      cells  dx                                   ratio      box\n")
    for L in info["levels"]:
        dx = ", ".join(f"{v:.6g}" for v in L["dx"])
        ratio = "-" if L["ratio_to_coarser"] is None else "x".join(str(int(r)) for r in L["ratio_to_coarser"])
        out.write(f"  {L['level']:5d}  {L['patches']:7d}  {L['cells']:9d}  {dx:36s} {ratio:10s} "
                  f"{L['box_lower']} .. {L['box_upper']}\n")
    out.write("  variable      centring  depth  min .. max\n")
    for v in info["variables"]:
        rng = "; ".join(f"{_fmt(a)} .. {_fmt(b)}" for a, b in zip(v["min"], v["max"]))
        out.write(f"  {v['name']:12s}  {v['centring']:8s}  {v['depth']:5d}  {rng}\n")


def inspect_dump(args) -> int:
    try:
        infos = []
        for path in list_dumps(args.path):
            with VisItDump.open(path) as d:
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


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="fishbeam", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("inspect-dump", help="show what an IBAMR VisIt dump holds")
    p.add_argument("path", help="a visit_dump.NNNNN folder, its summary.samrai, or a viz_* folder")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=inspect_dump)
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
