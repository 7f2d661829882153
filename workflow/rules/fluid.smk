# Fluid forces per trial: IBAMR dumps in chunks (one job each, reading each dump once for the
# nominal offset fluid.offset and every one of uncertainty.offsets) gathered into one file per
# offset, or another fluid source (precomputed, rft, ebt). World frame only: the head frame comes
# from the fictitious-force stage and is applied once, by the inverse stage. The chunk files are
# kept (about 10 kB per dump here): re-running a gather (an edit of its code) then re-reads them
# instead of re-extracting every dump.


rule fluid_forces_chunk:
    input:
        dumps=chunk_dumps,
        kinematics=trial_file("kinematics"),
        morphology=trial_file("morphology"),
        frame=rules.fictitious_forces.output[0],
    output:
        [CHUNK_FILE.format(trial="{trial}", offset=offset_label(o), chunk="{chunk}") for o in EXTRACTED_OFFSETS],
    log:
        "logs/{trial}/fluid_chunk{chunk}.log",
    benchmark:
        "logs/{trial}/benchmarks/fluid_chunk{chunk}.tsv"
    conda:
        "../envs/fishbeam.yaml"
    resources:
        mem_mb=config["fluid"]["job"]["mem_mb"],
        runtime=chunk_runtime,
    params:
        dumps=trial_file("dumps"),
        chunk=lambda w: int(w.chunk),
        dumps_per_chunk=DUMPS_PER_CHUNK,
        surface=surface_params(),
        offsets=EXTRACTED_OFFSETS,
        control=control_volume_params,
        variables={"pressure": config["fluid"]["pressure_variable"], "velocity": config["fluid"]["velocity_variable"]},
        pressure_reference=config["fluid"]["pressure_reference"],
        fluid=fluid_params,
        units=trial_units,
        lib=lib_hash("fluid_forces_chunk.py"),
    script:
        "../scripts/fluid_forces_chunk.py"


checkpoint fluid_forces:
    input:
        unpack(fluid_inputs),
    output:
        "results/{trial}/fluid_forces.nc",
    log:
        "logs/{trial}/fluid_forces.log",
    benchmark:
        "logs/{trial}/benchmarks/fluid_forces.tsv"
    conda:
        "../envs/fishbeam.yaml"
    resources:
        mem_mb=2000,
        runtime=20,
    params:
        source=lambda w: TRIALS[w.trial]["fluid_source"],
        fluid=fluid_params,
        reduced=lambda w: (config["reduced_order"] if TRIALS[w.trial]["fluid_source"] in ("rft", "ebt") else {}),
        derivative_scheme=config["frames"]["derivative_scheme"],
        units=trial_units,
        lib=lib_hash("fluid_forces.py"),
    script:
        "../scripts/fluid_forces.py"


checkpoint fluid_forces_offset:
    input:
        chunks=lambda w: chunk_files(CHUNK_FILE, w.trial, offset=w.offset),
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
