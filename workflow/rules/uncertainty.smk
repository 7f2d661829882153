# Uncertainty of N, Q and M per trial: tracking noise (Monte Carlo), surface offset (ibamr trials)
# and spline basis, each through the trial's own stages.


rule fluid_forces_offset_chunk:
    input:
        dumps=chunk_dumps,
        kinematics=trial_file("kinematics"),
        morphology=trial_file("morphology"),
        frame=rules.fictitious_forces.output[0],
    output:
        "results/{trial}/uncertainty/offset{offset}/chunk{chunk}.nc",
    log:
        "logs/{trial}/fluid_offset{offset}_chunk{chunk}.log",
    benchmark:
        "logs/{trial}/benchmarks/fluid_offset{offset}_chunk{chunk}.tsv"
    conda:
        "../envs/fishbeam.yaml"
    resources:
        mem_mb=config["fluid"]["job"]["mem_mb"],
        runtime=chunk_runtime,
    params:
        dumps=trial_file("dumps"),
        chunk=lambda w: int(w.chunk),
        dumps_per_chunk=DUMPS_PER_CHUNK,
        surface=lambda w: {**surface_params(), "offset": float(w.offset)},
        control=control_volume_params,
        variables={"pressure": config["fluid"]["pressure_variable"], "velocity": config["fluid"]["velocity_variable"]},
        pressure_reference=config["fluid"]["pressure_reference"],
        fluid=fluid_params,
        units=trial_units,
        lib=lib_hash("fluid_forces_chunk.py"),
    script:
        "../scripts/fluid_forces_chunk.py"


checkpoint fluid_forces_offset:
    input:
        chunks=lambda w: chunk_files(rules.fluid_forces_offset_chunk.output[0], w.trial, offset=w.offset),
    output:
        "results/{trial}/uncertainty/fluid_forces_offset{offset}.nc",
    log:
        "logs/{trial}/fluid_forces_offset{offset}.log",
    benchmark:
        "logs/{trial}/benchmarks/fluid_forces_offset{offset}.tsv"
    conda:
        "../envs/fishbeam.yaml"
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        surface=lambda w: {**surface_params(), "offset": float(w.offset)},
        control=control_volume_params,
        variables={"pressure": config["fluid"]["pressure_variable"], "velocity": config["fluid"]["velocity_variable"]},
        fluid=fluid_params,
        units=trial_units,
        lib=lib_hash("fluid_forces_offset.py"),
    script:
        "../scripts/fluid_forces_offset.py"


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
        inverse=config["inverse"],
        level=config["uncertainty"]["level"],
        n_control=config["uncertainty"]["n_control"],
        tracking=tracking_noise_params,
        source=lambda w: TRIALS[w.trial]["fluid_source"],
        fluid=fluid_params,
        reduced=lambda w: (config["reduced_order"] if TRIALS[w.trial]["fluid_source"] in ("rft", "ebt") else {}),
        units=trial_units,
        lib=lib_hash("uncertainty.py"),
    script:
        "../scripts/uncertainty.py"


rule uncertainty_figure:
    input:
        uncertainty=rules.uncertainty.output[0],
        gathered=gathers_of(),
    output:
        png=report(
            "results/{trial}/uncertainty.png",
            caption="../report/uncertainty.rst",
            category="Trials",
            subcategory="{trial}",
        ),
        pdf="results/{trial}/uncertainty.pdf",
    log:
        "logs/{trial}/uncertainty_figure.log",
    benchmark:
        "logs/{trial}/benchmarks/uncertainty_figure.tsv"
    conda:
        "../envs/fishbeam.yaml"
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        units=trial_units,
        lib=lib_hash("uncertainty_figure.py"),
    script:
        "../scripts/uncertainty_figure.py"
