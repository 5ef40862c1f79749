# pre-commit hooks: `pip install pre-commit && pre-commit install` (once per clone).
# The hooks run the ruff of the environment (`pip install -e ".[test]"`), the same one CI runs,
# so the hooks need no download and cannot drift from CI's version.
repos:
  - repo: local
    hooks:
      - id: ruff
        name: ruff check
        entry: ruff check --fix --exit-non-zero-on-fix
        language: system
        types_or: [python, pyi]
      - id: ruff-format
        name: ruff format
        entry: ruff format
        language: system
        types_or: [python, pyi]
