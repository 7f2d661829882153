"""Run one job of the workflow outside Snakemake's scheduler, in this Python process, for
debugging (pypsa-eur's ``mock_snakemake`` pattern, by output file instead of rule name)::

    python workflow/scripts/_standalone.py results/larva/power.nc
    python -m pdb workflow/scripts/_standalone.py results/larva/power.nc
    python -m cProfile -s cumtime workflow/scripts/_standalone.py results/eel3d/fluid_chunks/offset3/chunk0.nc
    python workflow/scripts/_standalone.py results/larva/power.nc --configfile my_override.yaml

The workflow is parsed as Snakemake parses it (the same config, manifest and input functions),
the rule that makes the file is found with its wildcards, and its script runs with the
``snakemake`` object a job would get: the same input, output, params, log and config. Its
inputs must exist (run the workflow up to them first); nothing is recorded in ``.snakemake``,
so a later ``snakemake`` run still plans the job. :func:`job_object` gives the object alone, to
run a script's lines by hand in an interactive session.
"""

from __future__ import annotations

import argparse
import os
import runpy
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def job_object(target: str, configfiles=(), root: Path = ROOT):
    """The ``snakemake`` object of the job that makes ``target`` (a path relative to ``root``),
    and the path of its script."""
    from snakemake.api import SnakemakeApi  # first: snakemake.dag and snakemake.workflow import each other
    from snakemake.settings.types import ConfigSettings, DAGSettings, OutputSettings, ResourceSettings

    configfiles = [Path(f).resolve() for f in configfiles]
    os.chdir(root)
    with SnakemakeApi(OutputSettings()) as api:
        wf = api.workflow(ResourceSettings(), ConfigSettings(configfiles=configfiles), snakefile=Path("Snakefile"))
        wf.dag(DAGSettings(targets={target}))
        workflow = wf._workflow  # the workflow parsed, as `snakemake` parses it
        return _job(workflow, target)


def _job(workflow, target):
    workflow.global_resources = {}
    rules = [r for r in workflow.rules if r.script and r.is_producer(target)]
    if not rules:
        raise SystemExit(f"{target}: no rule with a script makes this file")
    rule = rules[0]
    import snakemake.dag  # after snakemake.api (job_object): the two import each other
    import snakemake.jobs
    from snakemake.io import is_flagged
    from snakemake.script import Snakemake

    dag = snakemake.dag.DAG(workflow, rules=[rule])
    while True:  # inputs a checkpoint decides: its outputs are taken as made if they exist, as a run takes them
        job = snakemake.jobs.Job(rule, dag, rule.get_wildcards(target), targetfile=target)
        pending = {str(f) for f in job.input if is_flagged(f, "checkpoint_target")}
        if not pending:
            break
        made = set()
        for f in pending:
            checkpoint = next(r for r in workflow.rules if r.is_checkpoint and r.is_producer(f))
            made |= set(checkpoint.expand_output(checkpoint.get_wildcards(f))[0])
        absent = sorted(f for f in made if not Path(f).exists())
        if absent or made <= workflow.checkpoints.created_output:
            needed = ", ".join(absent or pending)
            raise SystemExit(f"{target}: the job's inputs depend on {needed}: run the workflow up to it")
        workflow.checkpoints.created_output.update(made)
    missing = [f for f in job.input if not Path(f).exists()]
    if missing:
        needed = ", ".join(missing[:5])
        raise SystemExit(f"{target}: the job's inputs are missing ({needed}): run the workflow up to them")
    for path in [*job.output, *job.log]:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
    script = (Path(rule.basedir.get_path_or_uri(secret_free=True)) / rule.script).resolve()
    obj = Snakemake(
        job.input,
        job.output,
        job.params,
        job.wildcards,
        job.threads,
        job.resources,
        job.log,
        workflow.config,
        rule.name,
        None,
        scriptdir=str(script.parent),
    )
    return obj, script


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("target", help="the output file of the job to run, relative to the project folder")
    ap.add_argument("--configfile", nargs="+", default=[], help="config files laid over config/config.yaml")
    args = ap.parse_args(argv)
    obj, script = job_object(args.target, args.configfile)
    sys.path.insert(0, str(script.parent))  # the scripts import _common as under Snakemake
    print(f"running {script.relative_to(ROOT)} for {args.target} (rule {obj.rule})", file=sys.stderr)
    runpy.run_path(str(script), init_globals={"snakemake": obj}, run_name="__main__")


if __name__ == "__main__":
    main()
