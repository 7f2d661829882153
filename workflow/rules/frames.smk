# Head frame and fictitious forces per trial (S13-S15): the one place the head frame is derived.


rule fictitious_forces:
    input:
        kinematics=trial_file("kinematics"),
        morphology=trial_file("morphology"),
    output:
        "results/{trial}/fictitious_forces.nc",
    log:
        "logs/{trial}/fictitious_forces.log",
    benchmark:
        "logs/{trial}/benchmarks/fictitious_forces.tsv"
    conda:
        "../envs/fishbeam.yaml"
    resources:
        mem_mb=2000,
        runtime=20,
    params:
        frames=config["frames"],
        units=trial_units,
        lib=lib_hash("fictitious_forces.py"),
    script:
        "../scripts/fictitious_forces.py"
