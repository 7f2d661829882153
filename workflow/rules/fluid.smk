# Fluid forces per trial: IBAMR dumps in chunks (one job each, at the nominal offset fluid.offset
# and at each of uncertainty.offsets, by the one extraction rule) gathered into one file per
# offset, or another fluid source (precomputed, rft, ebt). World frame only: the head frame comes
# from the fictitious-force stage and is applied once, by the inverse stage. The chunk files are
# kept (about 10 kB per dump here): re-running a gather (an edit of its code) then re-reads them
# instead of re-extracting every dump.


import math


def _dump_folders(folder):
    """The dump folders of a trial, in the order fishbeam.fluid.ibamr.reader.list_dumps gives."""
    if os.path.isfile(os.path.join(folder, "summary.samrai")):
        return [Path(folder)]
    found = [p for p in Path(folder).iterdir() if p.is_dir() and re.fullmatch(r"visit_dump\.\d+", p.name)]
    return sorted(found, key=lambda p: int(p.name.split(".")[1]))


def chunk_dumps(w):
    """The inputs of one fluid-force chunk: every file of its own dumps, and the summary of every
    other dump (the grid that fixes the offset in finest cells): a changed dump re-extracts its
    own chunk only. A folder this workflow makes itself (the bundled larva) is its own input."""
    folder = TRIALS[w.trial]["dumps"]
    if _produced_here(folder) or not os.path.isdir(folder):
        return [folder]
    dumps = _dump_folders(folder)
    chunk = int(w.chunk)
    mine = dumps[chunk * DUMPS_PER_CHUNK : (chunk + 1) * DUMPS_PER_CHUNK]
    files = [str(p / "summary.samrai") for p in dumps if p not in mine and (p / "summary.samrai").exists()]
    for p in mine:
        files += sorted(str(f) for f in p.rglob("*") if f.is_file())
    return sorted(files)


def dump_count(trial):
    """Number of dumps of an ibamr trial; a folder this workflow writes (the bundled larva) is counted
    once its checkpoint has run."""
    folder = TRIALS[trial]["dumps"]
    if _produced_here(folder):
        checkpoints.bundled_larva.get()
    if not os.path.isdir(folder):
        raise ValueError(f"trial '{trial}': dump folder {folder} does not exist (manifest column 'dumps')")
    return len(_dump_folders(folder))


def chunk_files(pattern, trial, **wildcards):
    """The chunk files of a trial's dumps: one per ``fluid.dumps_per_chunk`` dumps."""
    n = max(1, math.ceil(dump_count(trial) / DUMPS_PER_CHUNK))
    return expand(pattern, trial=trial, chunk=range(n), **wildcards)


def chunk_runtime(w):
    """Minutes a fluid-force job asks for: its dumps times ``fluid.job.seconds_per_dump``, at least 10."""
    return max(10, math.ceil(DUMPS_PER_CHUNK * config["fluid"]["job"]["seconds_per_dump"] / 60))


def fluid_inputs(w):
    """Inputs of the fluid_forces step: the chunks of an ibamr trial, or the files other sources need."""
    row = TRIALS[w.trial]
    if row["fluid_source"] == "ibamr":
        return {
            "chunks": chunk_files(
                rules.fluid_forces_chunk.output[0], w.trial, offset=offset_label(config["fluid"]["offset"])
            )
        }
    if row["fluid_source"] == "precomputed":
        return {"precomputed": row["fluid_forces"], "kinematics": row["kinematics"]}
    return {
        "kinematics": row["kinematics"],
        "morphology": row["morphology"],
        "frame": rules.fictitious_forces.output[0].format(trial=w.trial),
    }


rule fluid_forces_chunk:
    input:
        dumps=chunk_dumps,
        kinematics=trial_file("kinematics"),
        morphology=trial_file("morphology"),
        frame=rules.fictitious_forces.output[0],
    output:
        "results/{trial}/fluid_chunks/offset{offset}/chunk{chunk}.nc",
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
        chunks=lambda w: chunk_files(rules.fluid_forces_chunk.output[0], w.trial, offset=w.offset),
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
