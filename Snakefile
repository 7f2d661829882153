# fishbeam: from fish kinematics and CFD flow fields to internal bending moments.
# `snakemake --cores 2` makes every per-trial output and the validation summaries.

from snakemake.utils import min_version

min_version("8.0")


configfile: "config/config.yaml"


# every rule is one thread: keep numpy's BLAS to one too, so that jobs side by side do not
# oversubscribe the cores they were given (a user's own setting wins)
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    __import__("os").environ.setdefault(_var, "1")


include: "workflow/rules/common.smk"
include: "workflow/rules/inputs.smk"


wildcard_constraints:
    trial="|".join(map(__import__("re").escape, TRIALS)),
    chunk=r"\d+",
    n=r"\d+",
    offset=r"\d+(\.\d+)?(e[-+]\d+)?",  # offset_label: a float as %g writes it (2e-05 m)


include: "workflow/rules/bundled.smk"
include: "workflow/rules/imports.smk"
include: "workflow/rules/frames.smk"
include: "workflow/rules/fluid.smk"
include: "workflow/rules/inverse.smk"
include: "workflow/rules/power.smk"
include: "workflow/rules/uncertainty.smk"
include: "workflow/rules/actuation.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/reference.smk"


onsuccess:
    print(run_summary())


rule all:
    default_target: True
    input:
        trial_targets(),
        cohort_targets(),
        validation_targets(),
