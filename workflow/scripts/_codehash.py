"""The workflow's code hash: which library modules a rule's script uses, and what their code is.

Every rule passes ``lib=lib_hash(base, "<its script>.py")`` as a param, so Snakemake re-runs a
job when the code it runs changes, and only then:

- the modules are found from the import statements (absolute and relative, at any depth of the
  file), followed transitively through ``src/fishbeam`` and through the helper modules of
  ``workflow/scripts`` a script imports (``_common``), so the list cannot drift from the code;
- those helper modules' own code counts too (an edit of ``_common``'s unit handling re-runs every
  job whose script imports it), the script itself being Snakemake's to track;
- a module's code is its syntax tree without docstrings (:func:`code_fingerprint`): editing a
  comment, a docstring or the layout re-runs nothing.

Imported by ``workflow/rules/common.smk`` and by the tests; it needs only the standard library.
"""

from __future__ import annotations

import ast
import functools
import hashlib
from pathlib import Path


def _module_file(lib: Path, name: str) -> Path:
    """File of a dotted module name under ``fishbeam`` (a package's ``__init__.py``)."""
    pkg = lib.joinpath(*name.split(".")[1:])
    return pkg / "__init__.py" if pkg.is_dir() else pkg.with_suffix(".py")


def _statements(body):
    """Every statement of a body, nested ones included (imports and definitions are statements,
    so this finds them all without walking the expressions)."""
    for node in body:
        yield node
        for field in ("body", "orelse", "finalbody", "handlers", "cases"):
            inner = getattr(node, field, None)
            if isinstance(inner, list):
                yield from _statements(inner)


@functools.lru_cache(maxsize=None)
def _tree(path: str, stamp: tuple) -> ast.Module:
    """The syntax tree of a file without its docstrings, parsed once per version of it
    (``stamp``: its modification time and size) however many rules' scripts import it."""
    return _without_docstrings(ast.parse(Path(path).read_text()))


def _parsed(path) -> ast.Module:
    st = Path(path).stat()
    return _tree(str(path), (st.st_mtime_ns, st.st_size))


def _imports(lib: Path, path: Path, package: str) -> frozenset:
    """fishbeam modules a Python file imports (absolute and relative), as dotted names."""
    found = set()
    for node in _statements(_parsed(path).body):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.split(".")[0] == "fishbeam"}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = package.split(".")
                base = parts[: len(parts) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if mod.split(".")[0] != "fishbeam":
                continue
            found.add(mod)
            for a in node.names:  # "from fishbeam import plots" names a module
                if _module_file(lib, f"{mod}.{a.name}").exists():
                    found.add(f"{mod}.{a.name}")
    return frozenset(found)


def _local_modules(path: Path) -> set:
    """The ``workflow/scripts`` modules (such as ``_common``) a script imports, as files."""
    here = Path(path).parent
    names = set()
    for node in _statements(_parsed(path).body):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and not node.level and node.module:
            names.add(node.module)
    return {here / f"{n}.py" for n in names if (here / f"{n}.py").exists()}


def _script_files(base: Path, script: str) -> set:
    """The script and the ``workflow/scripts`` helper modules it imports, transitively."""
    files, todo = set(), [Path(base) / "workflow" / "scripts" / script]
    while todo:
        f = todo.pop()
        if f not in files:
            files.add(f)
            todo.extend(_local_modules(f))
    return files


def helper_modules(base: Path, script: str) -> list:
    """The ``workflow/scripts`` helper modules (``_common.py``, ...) the script ``script`` imports,
    transitively, as file names (the script itself not among them)."""
    own = Path(base) / "workflow" / "scripts" / script
    return sorted(f.name for f in _script_files(base, script) if f != own)


def library_modules(base: Path, script: str) -> list:
    """Every fishbeam module the workflow script ``script`` imports, transitively, as paths
    relative to ``base/src/fishbeam`` (with the ``__init__.py`` of every package on the way)."""
    lib = Path(base) / "src" / "fishbeam"
    files = _script_files(base, script)
    todo = set().union(*(_imports(lib, f, "") for f in files))
    seen = {"fishbeam"}
    while todo:
        mod = todo.pop()
        if mod in seen:
            continue
        seen.add(mod)
        f = _module_file(lib, mod)
        if f.exists():
            pkg = mod if f.name == "__init__.py" else mod.rsplit(".", 1)[0]
            todo |= set(_imports(lib, f, pkg)) - seen
    found = {_module_file(lib, m) for m in seen}
    for f in list(found):  # a submodule's package __init__ runs first
        for parent in f.relative_to(lib).parents:
            found.add(lib / parent / "__init__.py")
    return sorted(str(f.relative_to(lib)) for f in found if f.exists())


def _without_docstrings(tree: ast.Module) -> ast.Module:
    """``tree`` with every module, class and function docstring removed (in place)."""
    for node in [tree, *_statements(tree.body)]:
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                if isinstance(body[0].value.value, str):
                    node.body = body[1:] or [ast.Pass()]
    return tree


def code_fingerprint(source: str) -> str:
    """What Python source computes, without its comments, docstrings or layout: the dump of its
    syntax tree (no line numbers) with every module, class and function docstring removed."""
    return ast.dump(_without_docstrings(ast.parse(source)))


@functools.lru_cache(maxsize=None)
def _file_fingerprint(path: str, stamp: tuple) -> str:
    """:func:`code_fingerprint` of a file, computed once per version of it."""
    return ast.dump(_tree(path, stamp))


def lib_hash(base: Path, script: str) -> str:
    """Hash (16 hex digits) of the names and code fingerprints of the library modules and the
    workflow helper modules the workflow script ``script`` imports."""
    lib = Path(base) / "src" / "fishbeam"
    scripts = Path(base) / "workflow" / "scripts"
    h = hashlib.sha256()
    for folder, names in ((lib, library_modules(base, script)), (scripts, helper_modules(base, script))):
        for m in names:
            h.update(m.encode())
            st = (folder / m).stat()
            h.update(_file_fingerprint(str(folder / m), (st.st_mtime_ns, st.st_size)).encode())
    return h.hexdigest()[:16]
