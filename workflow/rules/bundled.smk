# The bundled default trial: kinematics, morphology, true fluid forces and IBAMR-format dumps,
# written by the workflow itself (no outside data needed).


rule bundled_larva:
    output:
        kinematics="results/bundled/larva/kinematics.nc",
        morphology="results/bundled/larva/morphology.nc",
        truth="results/bundled/larva/true_fluid_forces.nc",
        dumps=directory("results/bundled/larva/viz_larva"),
    params:
        cfg=config["bundled"]["larva"],
        lib=lib_hash("reference/larva.py", "reference/dumps.py", "reference/flows.py", "morphology.py"),
    conda:
        "../envs/fishbeam.yaml"
    log:
        "logs/bundled/larva.log",
    resources:
        mem_mb=2000,
        runtime=30,
    script:
        "../scripts/bundled_larva.py"
