"""Sphinx configuration of fishbeam's API reference, built from the docstrings (numpy style).

Build: ``.venv/bin/sphinx-build -W -b html docs/api docs/api/_build`` (the test suite does, with
warnings as errors: tests/docs/test_api_docs.py). The page of modules is generated here from the
package itself, so it cannot miss a module."""

from pathlib import Path

import fishbeam

project = "fishbeam"
release = fishbeam.__version__
extensions = ["sphinx.ext.autodoc", "sphinx.ext.napoleon"]
napoleon_google_docstring = False
napoleon_numpy_docstring = True
autodoc_default_options = {"members": True, "ignore-module-all": True}
autodoc_mock_imports = ["movement"]  # the trackers extra, imported lazily anyway
html_theme = "alabaster"
exclude_patterns = ["_build", "_modules.rst"]  # included by index.rst

_root = Path(fishbeam.__file__).parent
_modules = []
for f in sorted(_root.rglob("*.py")):
    rel = f.relative_to(_root.parent).with_suffix("")
    _modules.append(".".join(rel.parts).removesuffix(".__init__"))
_lines = []
for m in _modules:
    _lines += [m, "-" * len(m), "", f".. automodule:: {m}", ""]
(Path(__file__).parent / "_modules.rst").write_text("\n".join(_lines))
