# What the bending moment is made of per trial (one job: three small files of one trial's
# results): the part of N, Q, M from each load, the passive and muscle moments with the power
# inside the body, and the waves along the body; their figures apart (figures.smk: a figure
# edit re-draws).


rule actuation:
    input:
        fictitious=rules.fictitious_forces.output[0],
        internal=rules.internal_forces.output[0],
        morphology=trial_file("morphology"),
        power=rules.power.output[0],
        uncertainty=rules.uncertainty.output[0],
        gathered=gathers_of(),
    output:
        contributions="results/{trial}/contributions.nc",
        muscle="results/{trial}/muscle.nc",
        waves="results/{trial}/waves.nc",
    log:
        "logs/{trial}/actuation.log",
    benchmark:
        "logs/{trial}/benchmarks/actuation.tsv"
    conda:
        "../envs/fishbeam.yaml"
    resources:
        mem_mb=2000,
        runtime=20,
    params:
        tissue=tissue_params,
        derivative_scheme=config["frames"]["derivative_scheme"],
        smoothing=config["frames"]["smoothing"],
        units=trial_units,
        lib=lib_hash("actuation.py"),
    script:
        "../scripts/actuation.py"


# a manifest's trials together: adding a trial re-runs that trial's jobs and this one
rule cohort:
    input:
        waves=cohort_files("waves.nc"),
        muscle=cohort_files("muscle.nc"),
        internal=cohort_files("internal_forces.nc"),
        fictitious=cohort_files("fictitious_forces.nc"),
    output:
        table="results/cohort/cohort.tsv",
        maps="results/cohort/cohort_maps.nc",
        maps_png=report("results/cohort/cohort_maps.png", caption="../report/cohort.rst", category="Cohort"),
        maps_pdf="results/cohort/cohort_maps.pdf",
        descriptors_png=report(
            "results/cohort/cohort_descriptors.png", caption="../report/cohort.rst", category="Cohort"
        ),
        descriptors_pdf="results/cohort/cohort_descriptors.pdf",
    log:
        "logs/cohort/cohort.log",
    benchmark:
        "logs/cohort/benchmarks/cohort.tsv"
    conda:
        "../envs/fishbeam.yaml"
    resources:
        mem_mb=2000,
        runtime=20,
    params:
        trials=list(TRIALS),
        metadata=cohort_metadata(),
        by=config["cohort"]["by"],
        lib=lib_hash("cohort.py"),
    script:
        "../scripts/cohort.py"
