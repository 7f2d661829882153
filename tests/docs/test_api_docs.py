"""The API reference (docs/api, Sphinx autodoc of every module's docstrings) builds with
warnings as errors: a docstring that does not render, or a module left out, fails here."""

import subprocess
import sys
from pathlib import Path

from conftest import ROOT


def test_the_api_reference_builds_without_a_warning(tmp_path):
    sphinx = Path(sys.executable).parent / "sphinx-build"
    r = subprocess.run(
        [str(sphinx), "-W", "--keep-going", "-q", "-b", "html", str(ROOT / "docs" / "api"), str(tmp_path)],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr[-4000:]
    modules = sorted(p for p in (ROOT / "src" / "fishbeam").rglob("*.py"))
    html = (tmp_path / "index.html").read_text()
    for p in modules:
        name = ".".join(p.relative_to(ROOT / "src").with_suffix("").parts).removesuffix(".__init__")
        assert f'id="module-{name}"' in html, f"{name} is not in the API reference"
