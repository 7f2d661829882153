# Config validation, manifest helpers and the library hash shared by all rules.

import hashlib
from pathlib import Path

from snakemake.utils import validate

validate(config, schema="../schemas/config.schema.yaml")

LIB = Path(workflow.basedir) / "src" / "fishbeam"
SCRIPTS = Path(workflow.basedir) / "workflow" / "scripts"


def lib_hash(*modules):
    """Hash of the named library modules (paths relative to src/fishbeam), passed as a param so
    that editing the library re-runs exactly the rules whose code it changes."""
    h = hashlib.sha256()
    for m in sorted(set(modules) | {"io.py", "__init__.py"}):
        h.update(m.encode())
        h.update((LIB / m).read_bytes())
    return h.hexdigest()[:16]


def validation_targets():
    return [
        "results/validation/cantilever.json",
        "results/validation/cantilever.png",
        "results/validation/reconstruction.json",
        "results/validation/reconstruction.png",
    ]
