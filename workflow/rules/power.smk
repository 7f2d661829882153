# Power per trial (S17-S19).


rule power:
    input:
        kinematics=trial_file("kinematics"),
        morphology=trial_file("morphology"),
        fluid=fluid_forces_of,
    output:
        "results/{trial}/power.nc",
    log:
        "logs/{trial}/power.log",
    benchmark:
        "logs/{trial}/benchmarks/power.tsv"
    conda:
        "../envs/fishbeam.yaml"
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        derivative_scheme=config["frames"]["derivative_scheme"],
        smoothing=config["frames"]["smoothing"],
        units=trial_units,
        lib=lib_hash("power.py"),
    script:
        "../scripts/power.py"
