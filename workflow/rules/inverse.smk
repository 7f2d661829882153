# Inverse dynamics per trial (section 3): N, Q, M along the body.


rule internal_forces:
    input:
        fictitious="results/{trial}/fictitious_forces.nc",
        fluid="results/{trial}/fluid_forces.nc",
        morphology=trial_file("morphology"),
    output:
        "results/{trial}/internal_forces.nc",
    params:
        inverse=config["inverse"],
        lib=lib_hash("inverse.py", "splines.py", "beam.py", "loads.py", "morphology.py", "stages.py"),
    conda:
        "../envs/fishbeam.yaml"
    log:
        "logs/{trial}/internal_forces.log",
    resources:
        mem_mb=2000,
        runtime=20,
    script:
        "../scripts/internal_forces.py"
