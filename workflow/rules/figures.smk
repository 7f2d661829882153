# Figures per trial and the validation figures that compare trials.


rule trial_maps:
    input:
        fictitious="results/{trial}/fictitious_forces.nc",
        internal="results/{trial}/internal_forces.nc",
        power="results/{trial}/power.nc",
        fluid="results/{trial}/fluid_forces.nc",
    output:
        png=report("results/{trial}/maps.png", caption="../report/maps.rst", category="Trials", subcategory="{trial}"),
        pdf="results/{trial}/maps.pdf",
    params:
        lib=lib_hash("plots.py", "signals.py"),
    conda:
        "../envs/fishbeam.yaml"
    log:
        "logs/{trial}/maps.log",
    script:
        "../scripts/trial_maps.py"
