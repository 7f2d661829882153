# Uncertainty of N, Q and M per trial: tracking noise (Monte Carlo), surface offset (ibamr trials:
# the fluid forces at uncertainty.offsets, from fluid.smk) and spline basis, each through the
# trial's own stages; with the tissue model, of the passive and muscle moments (the tissue's
# parameters a source of their own), and of the wave descriptors.


rule uncertainty:
    input:
        kinematics=trial_file("kinematics"),
        morphology=trial_file("morphology"),
        fluid=fluid_forces_of,
        internal=rules.internal_forces.output[0],
        offsets=uncertainty_offsets,
    output:
        "results/{trial}/uncertainty.nc",
    log:
        "logs/{trial}/uncertainty.log",
    benchmark:
        "logs/{trial}/benchmarks/uncertainty.tsv"
    conda:
        "../envs/fishbeam.yaml"
    resources:
        mem_mb=4000,
        runtime=60,
    params:
        frames=config["frames"],
        inverse=inverse_params,
        level=config["uncertainty"]["level"],
        n_control=config["uncertainty"]["n_control"],
        tracking=tracking_noise_params,
        source=lambda w: TRIALS[w.trial]["fluid_source"],
        fluid=fluid_params,
        reduced=lambda w: (config["reduced_order"] if TRIALS[w.trial]["fluid_source"] in ("rft", "ebt") else {}),
        tissue=tissue_params,
        units=trial_units,
        lib=lib_hash("uncertainty.py"),
    script:
        "../scripts/uncertainty.py"
