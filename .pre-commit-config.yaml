# Optional: `pre-commit install` runs the same checks as scripts/test.sh on each commit.
repos:
  - repo: local
    hooks:
      - id: ruff
        name: ruff check
        entry: ruff check
        language: system
        types: [python]
      - id: ruff-format
        name: ruff format
        entry: ruff format --check
        language: system
        types: [python]
      - id: clang-format
        name: clang-format
        entry: clang-format --dry-run -Werror
        language: system
        types_or: [c++]
