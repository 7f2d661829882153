# fishbeam: from fish kinematics and CFD flow fields to internal bending moments.
# `snakemake --cores 2` makes every per-trial output and the validation summaries.

from snakemake.utils import min_version

min_version("8.0")


configfile: "config/config.yaml"


include: "workflow/rules/common.smk"


wildcard_constraints:
    trial="|".join(map(__import__("re").escape, TRIALS)),
    chunk=r"\d+",
    offset=r"\d+(\.\d+)?",


include: "workflow/rules/bundled.smk"
include: "workflow/rules/imports.smk"
include: "workflow/rules/frames.smk"
include: "workflow/rules/fluid.smk"
include: "workflow/rules/inverse.smk"
include: "workflow/rules/power.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/uncertainty.smk"
include: "workflow/rules/reference.smk"


onsuccess:
    print(run_summary())


rule all:
    default_target: True
    input:
        trial_targets(),
        validation_targets(),
