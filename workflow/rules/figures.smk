# Figures per trial, drawn by one job: the maps (curvature, bending moment, power, fluid force;
# the moments about both axes), the uncertainty figure and the figures of what the moment is made
# of and of its waves. One job rather than three: each job pays its Python start-up and imports
# (matplotlib, xarray) again, and the three always re-run together.


rule trial_figures:
    input:
        fictitious=rules.fictitious_forces.output[0],
        internal=rules.internal_forces.output[0],
        power=rules.power.output[0],
        fluid=fluid_forces_of,
        uncertainty=rules.uncertainty.output[0],
        gathered=gathers_of(),
        contributions=rules.actuation.output.contributions,
        muscle=rules.actuation.output.muscle,
        waves=rules.actuation.output.waves,
    output:
        maps_png=report(
            "results/{trial}/maps.png",
            caption="../report/maps.rst",
            category="Trials",
            subcategory="{trial}",
        ),
        maps_pdf="results/{trial}/maps.pdf",
        spatial_png=report(
            "results/{trial}/spatial_maps.png",
            caption="../report/spatial_maps.rst",
            category="Trials",
            subcategory="{trial}",
        ),
        spatial_pdf="results/{trial}/spatial_maps.pdf",
        uncertainty_png=report(
            "results/{trial}/uncertainty.png",
            caption="../report/uncertainty.rst",
            category="Trials",
            subcategory="{trial}",
        ),
        uncertainty_pdf="results/{trial}/uncertainty.pdf",
        actuation_png=report(
            "results/{trial}/actuation.png",
            caption="../report/actuation.rst",
            category="Trials",
            subcategory="{trial}",
        ),
        actuation_pdf="results/{trial}/actuation.pdf",
        waves_png=report(
            "results/{trial}/waves.png",
            caption="../report/waves.rst",
            category="Trials",
            subcategory="{trial}",
        ),
        waves_pdf="results/{trial}/waves.pdf",
    log:
        "logs/{trial}/figures.log",
    benchmark:
        "logs/{trial}/benchmarks/figures.tsv"
    conda:
        "../envs/fishbeam.yaml"
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        units=trial_units,
        lib=lib_hash("trial_figures.py"),
    script:
        "../scripts/trial_figures.py"
