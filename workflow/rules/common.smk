# Config and manifest validation, manifest helpers and the library hash shared by all rules.

import hashlib
import math
import os
from pathlib import Path

import jsonschema
import pandas as pd
import yaml
from snakemake.utils import validate

validate(config, schema="../schemas/config.schema.yaml")

BASE = Path(workflow.basedir)
LIB = BASE / "src" / "fishbeam"
with open(BASE / "workflow" / "schemas" / "trials.schema.yaml") as fh:
    TRIAL_SCHEMA = jsonschema.Draft202012Validator(yaml.safe_load(fh))
NUMERIC = ["fluid_density", "viscosity", "cfd_length_unit", "cfd_time_unit", "cfd_mass_unit"]
PATH_COLUMNS = {"kinematics": "always", "morphology": "always", "dumps": "ibamr", "fluid_forces": "precomputed"}


def lib_hash(*modules):
    """Hash of the named library modules (relative to src/fishbeam), passed as a param so that
    editing the library re-runs exactly the rules whose code changed."""
    h = hashlib.sha256()
    for m in sorted(set(modules) | {"io.py", "__init__.py"}):
        h.update(m.encode())
        h.update((LIB / m).read_bytes())
    return h.hexdigest()[:16]


def _produced_here(path):
    """Files under results/ are made by this workflow (the bundled trial); they need not exist yet."""
    rel = os.path.relpath(path, os.getcwd())
    return rel.split(os.sep)[0] == "results"


def load_manifest(path):
    """Read, validate and resolve the trial manifest; stop with a message naming trial and column."""
    path = Path(path)
    if not path.exists():
        raise ValueError(f"trial manifest {path}: file does not exist (config key 'trials')")
    df = pd.read_csv(path, sep="\t", dtype=str, keep_default_na=False, comment="#")
    missing = [c for c in ["trial", "kinematics", "morphology", "fluid_source"] + NUMERIC if c not in df.columns]
    if missing:
        raise ValueError(f"trial manifest {path}: missing column(s) {', '.join(missing)}")
    for col in ("dumps", "fluid_forces"):
        if col not in df.columns:
            df[col] = ""
    if df["trial"].duplicated().any():
        raise ValueError(f"trial manifest {path}: trial '{df['trial'][df['trial'].duplicated()].iloc[0]}' appears twice")
    rows = {}
    for _, r in df.iterrows():
        row = dict(r)
        t = row["trial"] or "<empty>"
        for col in NUMERIC:
            try:
                row[col] = float(row[col])
            except ValueError:
                raise ValueError(f"trial manifest {path}: trial '{t}', column '{col}': '{row[col]}' is not a number")
            if not (math.isfinite(row[col]) and row[col] > 0):
                raise ValueError(f"trial manifest {path}: trial '{t}', column '{col}': {row[col]} must be a positive number (SI)")
        for err in TRIAL_SCHEMA.iter_errors({k: (v if v != "" else None) for k, v in row.items()}):
            col = err.path[0] if err.path else "?"
            raise ValueError(f"trial manifest {path}: trial '{t}', column '{col}': {err.message}")
        for col, when in PATH_COLUMNS.items():
            if when != "always" and row["fluid_source"] != when:
                continue
            if not row[col]:
                raise ValueError(f"trial manifest {path}: trial '{t}', column '{col}' is empty but fluid_source is '{row['fluid_source']}'")
            full = os.path.normpath(os.path.join(path.parent, row[col]))
            rel = os.path.relpath(full, os.getcwd())
            if not os.path.exists(full) and not _produced_here(full):
                raise ValueError(f"trial manifest {path}: trial '{t}', column '{col}': {full} does not exist")
            row[col] = rel
        rows[row["trial"]] = row
    if not rows:
        raise ValueError(f"trial manifest {path}: no trials")
    return rows


TRIALS = load_manifest(config["trials"])


def trial(wildcards):
    return TRIALS[wildcards.trial]


def trial_file(column):
    return lambda w: TRIALS[w.trial][column]


def surface_params():
    f = config["fluid"]
    return {k: f[k] for k in ("offset", "n_segments", "rings_per_segment", "points_per_ring")}


def fluid_inputs(w):
    """Inputs of the fluid_forces step: the chunks of an ibamr trial, or the files other sources need."""
    row = TRIALS[w.trial]
    if row["fluid_source"] == "ibamr":
        n = config["fluid"]["chunks"]
        return {"chunks": expand("results/{trial}/fluid_chunks/chunk{chunk}.nc", trial=w.trial, chunk=range(n))}
    if row["fluid_source"] == "precomputed":
        return {"precomputed": row["fluid_forces"], "kinematics": row["kinematics"]}
    return {"kinematics": row["kinematics"], "morphology": row["morphology"]}


def validation_targets():
    return [
        "results/validation/cantilever.json",
        "results/validation/cantilever.png",
        "results/validation/reconstruction.json",
        "results/validation/reconstruction.png",
        "results/validation/offset.json",
        "results/validation/offset.png",
    ] + (["results/validation/larva_comparison.json", "results/validation/larva_comparison.png"]
         if {"larva", "larva-truth"} <= set(TRIALS) else []) + (
        ["results/validation/reduced_comparison.json", "results/validation/reduced_comparison.png"]
        if {"larva", "larva-rft", "larva-ebt"} <= set(TRIALS) else [])


def trial_targets():
    out = []
    for t in TRIALS:
        out += [f"results/{t}/{f}" for f in ("fluid_forces.nc", "fictitious_forces.nc", "internal_forces.nc",
                                             "power.nc", "maps.png", "maps.pdf")]
    return out
