# Kinematics from a tracker's file (DeepLabCut, SLEAP, plain CSV or NumPy) for trials whose
# manifest row names a kinematics_format: the result is the trial's kinematics.nc.


rule import_kinematics:
    input:
        unpack(import_inputs),
    output:
        "results/imported/{trial}/kinematics.nc",
    log:
        "logs/{trial}/import_kinematics.log",
    benchmark:
        "logs/{trial}/benchmarks/import_kinematics.tsv"
    conda:
        "../envs/fishbeam.yaml"
    resources:
        mem_mb=2000,
        runtime=20,
    params:
        format=lambda w: TRIALS[w.trial]["kinematics_format"],
        settings=import_settings,
        lib=lib_hash("import_kinematics.py"),
    script:
        "../scripts/import_kinematics.py"
