"""Helpers for workflow scripts: logging to snakemake.log and to the console, the CFD units.

The workflow's code hash follows a script's imports into this module, at any depth (its
``_codehash``): an edit of a library module this one imports re-runs the jobs whose scripts use it.

Progress lines go to the rule's log file; warnings and errors go to the log and to the console
(the terminal Snakemake runs in), so a bad input is reported where the user looks, with the
message that names the file, the variable and the cause.
"""

import logging
import sys
import traceback
import warnings

import xarray as xr

from fishbeam.units import CFDUnits

# Where numbagg is installed (the trackers extra brings it), xarray's reductions compile its
# gufuncs on first use, in every job's process: 0.5-1.5 CPU s a job, for arrays of a few
# thousand values that numpy reduces in microseconds (measured on the default run, 2026-12-24)
xr.set_options(use_numbagg=False)


def setup_logging(snakemake):
    """Log INFO to the rule's log file, WARNING and above also to the console; uncaught errors
    are logged with their message on the console and the traceback in the log."""
    log = snakemake.log[0] if snakemake.log else None
    rule = getattr(snakemake, "rule", "fishbeam")
    wc = dict(snakemake.wildcards.items()) if hasattr(snakemake, "wildcards") else {}
    where = rule + (f" [{', '.join(f'{k}={v}' for k, v in wc.items())}]" if wc else "")
    console = logging.StreamHandler(sys.__stderr__)
    console.setLevel(logging.WARNING)
    console.setFormatter(logging.Formatter(f"fishbeam {where}: %(levelname)s: %(message)s"))
    handlers = [console]
    if log:
        handlers.append(logging.FileHandler(log, mode="w"))
        handlers[-1].setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(message)s"))
    logging.basicConfig(level=logging.INFO, handlers=handlers, force=True)
    logger = logging.getLogger("fishbeam")

    def show_warning(message, category, filename, lineno, file=None, line=None):
        logger.warning("%s", message)

    warnings.showwarning = show_warning

    def hook(exc_type, exc, tb):
        if log:
            with open(log, "a") as fh:
                traceback.print_exception(exc_type, exc, tb, file=fh)
        logging.getLogger().error("%s: %s", exc_type.__name__, exc)

    sys.excepthook = hook
    return logger


def cfd_units(params):
    """CFDUnits of a trial from the rule's ``units`` param."""
    u = params.units
    return CFDUnits(u["length"], u["time"], u["mass"], bool(u["nondimensional"]))


def unit_attributes(params):
    """Global attributes that label a trial's outputs with its unit system."""
    return {"unit_system": cfd_units(params).label}


def nondimensional(params) -> bool:
    """Whether a trial's CFD run is nondimensional (the rule's ``units`` param)."""
    return bool(params.units["nondimensional"])


def fluid_properties(params):
    """(fluid density [kg m-3], viscosity [Pa s]) of a trial from the rule's ``fluid`` param."""
    return params.fluid["fluid_density"], params.fluid["viscosity"]
