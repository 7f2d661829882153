# Fluid forces per trial: IBAMR dumps in chunks (one job each) gathered into one file, or another
# fluid source (precomputed, rft, ebt). World frame only: the head frame comes from the
# fictitious-force stage and is applied once, by the inverse stage.

CHUNKS = config["fluid"]["chunks"]


rule fluid_forces_chunk:
    input:
        dumps=trial_dumps,
        kinematics=trial_file("kinematics"),
        morphology=trial_file("morphology"),
        frame=rules.fictitious_forces.output[0],
    output:
        temp("results/{trial}/fluid_chunks/chunk{chunk}.nc"),
    log:
        "logs/{trial}/fluid_chunk{chunk}.log",
    conda:
        "../envs/fishbeam.yaml"
    resources:
        mem_mb=4000,
        runtime=120,
    params:
        checks=config["checks"],
        dumps=trial_file("dumps"),
        chunk=lambda w: int(w.chunk),
        n_chunks=CHUNKS,
        surface=surface_params(),
        control=control_volume_params,
        variables={"pressure": config["fluid"]["pressure_variable"], "velocity": config["fluid"]["velocity_variable"]},
        fluid=lambda w: {k: TRIALS[w.trial][k] for k in ("fluid_density", "viscosity")},
        units=trial_units,
        lib=lib_hash("fluid_forces_chunk.py"),
    script:
        "../scripts/fluid_forces_chunk.py"


def fluid_inputs(w):
    """Inputs of the fluid_forces step: the chunks of an ibamr trial, or the files other sources need."""
    row = TRIALS[w.trial]
    if row["fluid_source"] == "ibamr":
        return {"chunks": expand(rules.fluid_forces_chunk.output[0], trial=w.trial, chunk=range(CHUNKS))}
    if row["fluid_source"] == "precomputed":
        return {"precomputed": row["fluid_forces"], "kinematics": row["kinematics"]}
    return {
        "kinematics": row["kinematics"],
        "morphology": row["morphology"],
        "frame": rules.fictitious_forces.output[0].format(trial=w.trial),
    }


rule fluid_forces:
    input:
        unpack(fluid_inputs),
    output:
        "results/{trial}/fluid_forces.nc",
    log:
        "logs/{trial}/fluid_forces.log",
    conda:
        "../envs/fishbeam.yaml"
    resources:
        mem_mb=2000,
        runtime=20,
    params:
        checks=config["checks"],
        source=lambda w: TRIALS[w.trial]["fluid_source"],
        fluid=lambda w: {k: TRIALS[w.trial][k] for k in ("fluid_density", "viscosity")},
        reduced=lambda w: (config["reduced_order"] if TRIALS[w.trial]["fluid_source"] in ("rft", "ebt") else {}),
        derivative_scheme=config["frames"]["derivative_scheme"],
        units=trial_units,
        lib=lib_hash("fluid_forces.py"),
    script:
        "../scripts/fluid_forces.py"
