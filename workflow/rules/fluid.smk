# Fluid forces per trial: IBAMR dumps in chunks (one job each), gathered; or a precomputed file.

CHUNKS = config["fluid"]["chunks"]


rule fluid_forces_chunk:
    input:
        dumps=trial_file("dumps"),
        kinematics=trial_file("kinematics"),
        morphology=trial_file("morphology"),
    output:
        temp("results/{trial}/fluid_chunks/chunk{chunk}.nc"),
    params:
        chunk=lambda w: int(w.chunk),
        n_chunks=CHUNKS,
        surface=surface_params(),
        variables={"pressure": config["fluid"]["pressure_variable"], "velocity": config["fluid"]["velocity_variable"]},
        head_fraction=config["frames"]["head_fraction"],
        plane=config["frames"]["plane"],
        trial=lambda w: {k: TRIALS[w.trial][k] for k in ("viscosity", "cfd_length_unit", "cfd_time_unit", "cfd_mass_unit")},
        lib=lib_hash("fluidforces.py", "amr.py", "ibamr.py", "surface.py", "traction.py", "frames.py", "morphology.py", "stages.py"),
    conda:
        "../envs/fishbeam.yaml"
    log:
        "logs/{trial}/fluid_chunk{chunk}.log",
    resources:
        mem_mb=4000,
        runtime=120,
    script:
        "../scripts/fluid_forces_chunk.py"


rule fluid_forces:
    input:
        unpack(fluid_inputs),
    output:
        "results/{trial}/fluid_forces.nc",
    params:
        source=lambda w: TRIALS[w.trial]["fluid_source"],
        fluid=lambda w: {k: TRIALS[w.trial][k] for k in ("fluid_density", "viscosity")},
        reduced=lambda w: config["reduced_order"] if TRIALS[w.trial]["fluid_source"] in ("rft", "ebt") else {},
        derivative_scheme=config["frames"]["derivative_scheme"],
        head_fraction=config["frames"]["head_fraction"],
        plane=config["frames"]["plane"],
        lib=lib_hash("loads.py", "fluidforces.py", "frames.py", "reduced.py", "derivatives.py"),
    conda:
        "../envs/fishbeam.yaml"
    log:
        "logs/{trial}/fluid_forces.log",
    resources:
        mem_mb=2000,
        runtime=20,
    script:
        "../scripts/fluid_forces.py"
