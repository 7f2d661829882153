"""Config values typed as the schema declares (workflow/scripts/_configtypes.py): nested
``--config`` overrides arrive as text and must pass the schema as the numbers they are."""

import sys

import yaml
from conftest import ROOT, copy_project, smk

sys.path.insert(0, str(ROOT / "workflow" / "scripts"))
import _configtypes  # noqa: E402

SCHEMA = yaml.safe_load((ROOT / "workflow/schemas/config.schema.yaml").read_text())


def test_text_becomes_the_type_the_schema_declares():
    cfg = {
        "fluid": {"offset": "3.0", "dumps_per_chunk": "4", "pressure_reference": "far_field", "offset_unit": "cells"},
        "inverse": {"fixed_ends": "true", "n_control": "12.0"},
        "checks": {"viscosity_range": ["2.5e-4", "2e-3"]},
        "validation": {"ibamr_eel3d": {"bars": {"2.0": "0.4"}}},
        "trials": "config/trials.tsv",
    }
    got = _configtypes.coerce(cfg, SCHEMA)
    fluid = {"offset": 3.0, "dumps_per_chunk": 4, "pressure_reference": "far_field", "offset_unit": "cells"}
    assert got["fluid"] == fluid
    assert got["inverse"] == {"fixed_ends": True, "n_control": 12}
    assert got["checks"]["viscosity_range"] == [2.5e-4, 2e-3]
    assert got["validation"]["ibamr_eel3d"]["bars"] == {"2.0": 0.4}
    assert got["trials"] == "config/trials.tsv"
    wrong = {"fluid": {"offset": "three"}}
    assert _configtypes.coerce(wrong, SCHEMA) == wrong  # left to the schema to name


def test_a_nested_override_on_the_command_line_is_accepted(tmp_path):
    """``--config fluid='{"offset": 2.5}'`` was always refused ("'2.5' is not of type 'number'")."""
    project = copy_project(tmp_path)
    r = smk(project, "-n", "--cores", "1", "--config", 'fluid={"offset": 2.5, "dumps_per_chunk": 10}')
    assert "is not of type" not in r.stdout + r.stderr
    r = smk(project, "-n", "--cores", "1", "--config", 'fluid={"offset": "thick"}', check=False)
    assert r.returncode != 0 and "'thick' is not of type 'number'" in r.stdout + r.stderr
