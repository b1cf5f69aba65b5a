# pre-commit hooks: `pip install pre-commit && pre-commit install`, then ruff runs on each commit
# (`pre-commit run --all-files` runs it on everything). The hooks are local, with ruff at the same
# pin as the lint extra in pyproject.toml (>=0.17,<0.18), so they agree with CI's ruff checks;
# pre-commit installs that ruff from PyPI into its own environment. (mypy is left to CI and
# `mypy sph1d`: it needs the package's dependencies installed.)
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: ruff check --force-exclude
        language: python
        additional_dependencies: ["ruff>=0.17,<0.18"]
        types_or: [python, pyi, jupyter]
        require_serial: true
      - id: ruff-format
        name: ruff format
        entry: ruff format --force-exclude
        language: python
        additional_dependencies: ["ruff>=0.17,<0.18"]
        types_or: [python, pyi, jupyter]
        require_serial: true
