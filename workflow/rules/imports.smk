# Kinematics from a tracker's file (DeepLabCut, SLEAP, plain CSV or NumPy) for trials whose
# manifest row names a kinematics_format: the result is the trial's kinematics.nc.


import yaml

FLOAT = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)$")


def _yaml_numbers(node):
    """Numbers that YAML 1.1 reads as strings (``2e-5`` has no dot) become numbers again."""
    if isinstance(node, dict):
        return {k: _yaml_numbers(v) for k, v in node.items()}
    if isinstance(node, list):
        return [_yaml_numbers(v) for v in node]
    if isinstance(node, str) and FLOAT.match(node.strip()):
        return float(node)
    return node


def import_settings(w):
    """Import settings of a tracker trial: config import_kinematics, then the trial's own YAML file."""
    row = TRIALS[w.trial]
    out = dict(config["import_kinematics"])
    if row["kinematics_import"]:
        with open(row["kinematics_import"]) as fh:
            own = _yaml_numbers(yaml.safe_load(fh) or {})
        if not isinstance(own, dict):
            raise ValueError(f"{row['kinematics_import']}: not a mapping of import settings")
        out.update(own)
    return out


def import_inputs(w):
    row = TRIALS[w.trial]
    return {
        "tracks": row["kinematics_source"],
        **({"settings": row["kinematics_import"]} if row["kinematics_import"] else {}),
    }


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
