"""The workflow's code hash (workflow/scripts/_codehash.py) on the project's own source."""

import ast
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "workflow" / "scripts"))
import _codehash  # noqa: E402
from conftest import imported_modules  # noqa: E402

MODULES = sorted((ROOT / "src" / "fishbeam").rglob("*.py"))


def _decorate(source):
    """The same code with a comment on every statement's line, docstrings reworded and blank
    lines added (what a comment-only edit does)."""
    tree = ast.parse(source)
    lines = source.splitlines()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                doc = body[0]
                if isinstance(doc.value.value, str) and doc.lineno == doc.end_lineno:
                    line = lines[doc.lineno - 1]
                    lines[doc.lineno - 1] = line.replace('"""', '"""Reworded: ', 1)
    out = []
    for line in lines:
        out.append(line)
        if line.strip() and not line.rstrip().endswith(("\\", ",", "(", "[", "{")) and '"""' not in line:
            out.append("")
    return "\n".join(out) + "\n# a trailing comment\n"


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(ROOT / "src")))
def test_comments_docstrings_and_layout_do_not_change_the_fingerprint(path):
    source = path.read_text()
    decorated = _decorate(source)
    assert decorated != source
    assert _codehash.code_fingerprint(decorated) == _codehash.code_fingerprint(source)


def test_a_code_edit_changes_the_fingerprint():
    source = (ROOT / "src/fishbeam/mechanics/power.py").read_text()
    for edited in (source + "\nX = 1\n", source.replace(" * ", " / ", 1), source.replace("axis=", "axis=-1 + ", 1)):
        assert edited != source
        assert _codehash.code_fingerprint(edited) != _codehash.code_fingerprint(source)


def test_a_string_that_is_not_a_docstring_is_code():
    a = 'def f():\n    x = 1\n    "not a docstring"\n    return x\n'
    b = 'def f():\n    x = 1\n    "changed"\n    return x\n'
    assert _codehash.code_fingerprint(a) != _codehash.code_fingerprint(b)
    c = 'def f():\n    return "a"\n'
    d = 'def f():\n    return "b"\n'
    assert _codehash.code_fingerprint(c) != _codehash.code_fingerprint(d)


def test_modules_follow_imports_through_the_scripts_helpers():
    """The head-frame stage uses neither the AMR reader nor the surface; the chunk stage uses
    both, and the units that only ``_common`` imports reach every script that imports it."""
    frames = _codehash.library_modules(ROOT, "fictitious_forces.py")
    chunk = _codehash.library_modules(ROOT, "fluid_forces_chunk.py")
    ibamr = {f"fluid/ibamr/{m}.py" for m in ("sampler", "reader", "surface", "extraction", "_kernels")}
    assert {"body/frames.py", "stages/frames.py", "units.py", "__init__.py", "stages/__init__.py"} <= set(frames)
    assert {"body/__init__.py"} <= set(frames)  # a submodule's package runs first
    assert not ibamr & set(frames)
    assert not any(f.startswith("fluid/") for f in frames)
    assert ibamr | {"stages/ibamr.py", "fluid/__init__.py", "fluid/ibamr/__init__.py"} <= set(chunk)


def test_every_rule_script_hashes_and_the_hash_follows_the_code(tmp_path):
    """A copy of the project: editing one module's code changes exactly the hashes of the
    scripts that import it."""
    import shutil

    for sub in ("src", "workflow/scripts"):
        shutil.copytree(ROOT / sub, tmp_path / sub, ignore=shutil.ignore_patterns("__pycache__"))
    scripts = sorted(p.name for p in (tmp_path / "workflow/scripts").glob("[!_]*.py"))
    before = {s: _codehash.lib_hash(tmp_path, s) for s in scripts}
    # what each job really imports (its imports executed in a subprocess), not what the code hash
    # derives: the hash must cover at least that (modules imported inside functions it covers too)
    imported = imported_modules(tmp_path, scripts)
    for s in scripts:
        missed = imported[s] - set(_codehash.library_modules(tmp_path, s))
        assert not missed, f"{s}: the code hash misses {sorted(missed)}"
    users = {s for s in scripts if "fluid/ibamr/sampler.py" in imported[s]}
    assert users and users != set(scripts)
    amr = tmp_path / "src/fishbeam/fluid/ibamr/sampler.py"
    amr.write_text(amr.read_text() + "\n_EDIT = 1\n")
    after = {s: _codehash.lib_hash(tmp_path, s) for s in scripts}
    assert {s for s in scripts if after[s] != before[s]} == users


def test_a_helper_modules_code_is_hashed_too(tmp_path):
    """workflow/scripts/_common.py's own code (the CFD units, the logging) reaches every job whose
    script imports it: a functional edit re-runs them, a comment does not, and the revert gives
    the hash back (issue 34: the length unit doubled there re-ran nothing, and M moved 49 %)."""
    import shutil

    for sub in ("src", "workflow/scripts"):
        shutil.copytree(ROOT / sub, tmp_path / sub, ignore=shutil.ignore_patterns("__pycache__"))
    scripts = sorted(p.name for p in (tmp_path / "workflow/scripts").glob("[!_]*.py"))
    users = {s for s in scripts if "_common.py" in _codehash.helper_modules(tmp_path, s)}
    assert {"fluid_forces_chunk.py", "internal_forces.py", "power.py"} <= users
    before = {s: _codehash.lib_hash(tmp_path, s) for s in scripts}
    common = tmp_path / "workflow/scripts/_common.py"
    source = common.read_text()
    common.write_text(source + "\n# a comment\n")
    assert {s: _codehash.lib_hash(tmp_path, s) for s in scripts} == before
    edited = source.replace('u["length"], u["time"]', '2 * u["length"], u["time"]')
    assert edited != source
    common.write_text(edited)
    after = {s: _codehash.lib_hash(tmp_path, s) for s in scripts}
    assert {s for s in scripts if after[s] != before[s]} == users
    common.write_text(source)
    assert {s: _codehash.lib_hash(tmp_path, s) for s in scripts} == before
