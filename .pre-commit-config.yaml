# The same checks as tests/test_tooling.py, with the tools the test extra installs:
# pip install -e ".[test]" && pre-commit install
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: ruff check --force-exclude
        language: system
        types_or: [python, pyi]
      - id: ruff-format
        name: ruff format
        entry: ruff format --force-exclude
        language: system
        types_or: [python, pyi]
      - id: mypy
        name: mypy
        # the whole configured tree, not the staged files: types cross module boundaries
        entry: mypy
        language: system
        pass_filenames: false
        types: [python]
