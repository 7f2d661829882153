"""The documentation lists every configuration key and manifest column the schemas accept."""

import re
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]


def _leaf_keys(node, path=""):
    props = node.get("properties")
    if not props:
        return [path]
    out = []
    for key, sub in props.items():
        out += _leaf_keys(sub, f"{path}.{key}" if path else key)
    return out


def test_config_readme_lists_every_schema_key():
    schema = yaml.safe_load((ROOT / "workflow/schemas/config.schema.yaml").read_text())
    readme = (ROOT / "config/README.md").read_text()
    documented = set(re.findall(r"`([a-z0-9_.*]+)`", readme))
    missing = []
    for key in _leaf_keys(schema):
        parts = key.split(".")
        wildcards = {".".join(parts[:i]) + ".*" for i in range(1, len(parts))}
        if key not in documented and not (wildcards & documented):
            missing.append(key)
    assert not missing, f"config/README.md does not document: {missing}"


def test_config_readme_lists_every_manifest_column():
    schema = yaml.safe_load((ROOT / "workflow/schemas/trials.schema.yaml").read_text())
    readme = (ROOT / "config/README.md").read_text()
    table = readme.split("## The trial manifest")[1]
    missing = [c for c in schema["properties"] if f"`{c}`" not in table]
    assert not missing, f"config/README.md's manifest table does not document: {missing}"


def test_every_schema_entry_describes_itself():
    for name in ("config", "trials"):
        schema = yaml.safe_load((ROOT / f"workflow/schemas/{name}.schema.yaml").read_text())
        assert "description" in schema
        undocumented = []

        def walk(node, path):
            for key, sub in node.get("properties", {}).items():
                q = f"{path}.{key}" if path else key
                if (
                    "description" not in sub
                    and not q.startswith("validation.swimmer.")
                    and not q.startswith("bundled.larva.")
                    and not q.startswith("validation.comparisons.")
                ):
                    undocumented.append(q)
                walk(sub, q)

        walk(schema, "")
        assert not undocumented, f"{name}.schema.yaml entries without a description: {undocumented}"


def test_report_captions_state_the_configs_values():
    """The report's captions are rendered (Jinja, as Snakemake does) from the config in force: the
    reconstruction's says the spline actually configured, not a hard-coded "12-point quintic"."""
    from types import SimpleNamespace

    import jinja2

    cfg = yaml.safe_load((ROOT / "config/config.yaml").read_text())
    cfg["inverse"].update(n_control=10, spline_degree=3)
    snakemake = SimpleNamespace(config=cfg, wildcards=SimpleNamespace(trial="larva"))
    for rst in sorted((ROOT / "workflow/report").glob("*.rst")):
        text = jinja2.Template(rst.read_text()).render(snakemake=snakemake)
        assert "12-point" not in text and "quintic" not in text, rst.name
        if rst.name == "reconstruction.rst":
            assert "degree 3 over 10 control points" in " ".join(text.split())
