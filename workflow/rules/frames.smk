# Head frame and fictitious forces per trial (S13-S15).


rule fictitious_forces:
    input:
        kinematics=trial_file("kinematics"),
        morphology=trial_file("morphology"),
    output:
        "results/{trial}/fictitious_forces.nc",
    params:
        frames=config["frames"],
        lib=lib_hash("frames.py", "derivatives.py", "morphology.py", "stages.py"),
    conda:
        "../envs/fishbeam.yaml"
    log:
        "logs/{trial}/fictitious_forces.log",
    resources:
        mem_mb=2000,
        runtime=20,
    script:
        "../scripts/fictitious_forces.py"
