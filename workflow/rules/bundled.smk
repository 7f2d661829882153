# The bundled trials, written by the workflow itself from what the repository holds (no outside
# data needed): the synthetic larva (kinematics, morphology, true fluid forces, IBAMR-format
# dumps) and the inputs of IBAMR's own eel3d run (data/ibamr-eel3d).


checkpoint bundled_larva:
    output:
        # the paths are _manifest.BUNDLED's: the manifest's only inputs that need not exist yet
        kinematics=_manifest.BUNDLED["larva"]["kinematics"],
        morphology=_manifest.BUNDLED["larva"]["morphology"],
        truth=_manifest.BUNDLED["larva"]["truth"],
        dumps=directory(_manifest.BUNDLED["larva"]["dumps"]),
    log:
        "logs/bundled/larva.log",
    benchmark:
        "logs/bundled/benchmarks/larva.tsv"
    conda:
        "../envs/fishbeam.yaml"
    resources:
        mem_mb=2000,
        runtime=30,
    params:
        cfg=config["bundled"]["larva"],
        lib=lib_hash("bundled_larva.py"),
    script:
        "../scripts/bundled_larva.py"


rule eel3d_inputs:
    input:
        input_file=f"{config['validation']['ibamr_eel3d']['run']}/input3d_small",
        vertex=f"{config['validation']['ibamr_eel3d']['run']}/eel3d.vertex",
        console=f"{config['validation']['ibamr_eel3d']['run']}/console.log",
        com=f"{config['validation']['ibamr_eel3d']['run']}/Eel3d/Eel3d_COM_coordinates_struct_no_0",
        rot=f"{config['validation']['ibamr_eel3d']['run']}/Eel3d/Eel3d_Rot_vel_struct_no_0",
        trans=f"{config['validation']['ibamr_eel3d']['run']}/Eel3d/Eel3d_Trans_vel_struct_no_0",
        dump=f"{config['validation']['ibamr_eel3d']['run']}/viz_eel3d/visit_dump.00000/summary.samrai",
    output:
        kinematics=_manifest.BUNDLED["eel3d"]["kinematics"],
        morphology=_manifest.BUNDLED["eel3d"]["morphology"],
    log:
        "logs/bundled/eel3d.log",
    benchmark:
        "logs/bundled/benchmarks/eel3d.tsv"
    conda:
        "../envs/fishbeam.yaml"
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        lib=lib_hash("eel3d_inputs.py"),
    script:
        "../scripts/eel3d_inputs.py"
