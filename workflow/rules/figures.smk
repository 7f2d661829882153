# Figures per trial.


rule trial_maps:
    input:
        fictitious=rules.fictitious_forces.output[0],
        internal=rules.internal_forces.output[0],
        power=rules.power.output[0],
        fluid=rules.fluid_forces.output[0],
    output:
        png=report(
            "results/{trial}/maps.png",
            caption="../report/maps.rst",
            category="Trials",
            subcategory="{trial}",
        ),
        pdf="results/{trial}/maps.pdf",
    log:
        "logs/{trial}/maps.log",
    conda:
        "../envs/fishbeam.yaml"
    params:
        units=trial_units,
        lib=lib_hash("trial_maps.py"),
    script:
        "../scripts/trial_maps.py"
