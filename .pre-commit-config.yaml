# Contributors: pipx install pre-commit && pre-commit install (the same checks run in CI through
# tests/test_lint.py, with the versions pinned in environment.txt).
repos:
  - repo: https://github.com/astral-sh/ruff-pre-commit
    rev: v0.17.5
    hooks:
      - id: ruff
      - id: ruff-format
  - repo: https://github.com/snakemake/snakefmt
    rev: v2.1.0
    hooks:
      - id: snakefmt
        files: ^(Snakefile|workflow/.*\.smk)$
