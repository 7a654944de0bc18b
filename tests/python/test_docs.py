"""The documentation the product cites is in the repository."""

import pathlib
import re

ROOT = pathlib.Path(__file__).resolve().parents[2]
MISSING_DESIGN_NOTE = "DESIGN" + ".md"  # split, so this file does not cite it itself


def product_files():
    yield ROOT / "README.md"
    yield from sorted((ROOT / "python" / "taylorik").glob("**/*.py"))
    yield from sorted((ROOT / "tests" / "python").glob("*.py"))
    yield from sorted((ROOT / "docs").glob("*.md"))


def test_no_file_cites_the_design_note_that_is_not_in_the_repository():
    citing = [str(p.relative_to(ROOT)) for p in product_files() if MISSING_DESIGN_NOTE in p.read_text()]
    assert citing == []


def test_every_cited_docs_file_exists():
    cited = {m for p in product_files() for m in re.findall(r"docs/[\w.-]+\.md", p.read_text())}
    assert {"docs/method.md", "docs/experiments.md"} <= cited
    assert [c for c in sorted(cited) if not (ROOT / c).is_file()] == []
