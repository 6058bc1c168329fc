# pre-commit install  (then every commit runs the checks .ci/run runs)
repos:
  - repo: https://github.com/astral-sh/ruff-pre-commit
    rev: v0.17.8
    hooks:
      - id: ruff-check
      - id: ruff-format
  - repo: https://github.com/pre-commit/pre-commit-hooks
    rev: v6.0.0
    hooks:
      - id: end-of-file-fixer
      - id: trailing-whitespace
      - id: check-yaml
      - id: check-toml
  - repo: local
    hooks:
      - id: mypy
        name: mypy (configuration in pyproject.toml)
        entry: python -m mypy
        language: system
        types: [python]
        pass_filenames: false
