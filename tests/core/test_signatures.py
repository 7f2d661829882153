"""Library functions take at most 6 positional parameters (``self``/``cls`` not counted): longer
argument lists go by keyword or into one parameter object per concern (issue 23)."""

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[2] / "src"


def test_no_function_takes_more_than_six_positional_parameters():
    long = []
    for path in sorted(SRC.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                args = [*node.args.posonlyargs, *node.args.args]
                if args and args[0].arg in ("self", "cls"):
                    args = args[1:]
                if len(args) > 6:
                    long.append(f"{path.relative_to(SRC)}:{node.lineno} {node.name} ({len(args)})")
    assert not long, "functions with more than 6 positional parameters: " + ", ".join(long)
