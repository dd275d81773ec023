"""Lines of Python are at most 120 columns (the project's standard), everywhere in the repository."""

from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
LIMIT = 120


def python_files():
    for folder in ("benzin", "tests", "benchmarks"):
        yield from sorted((ROOT / folder).rglob("*.py"))
    yield from sorted(ROOT.glob("*.py"))


def test_python_lines_are_at_most_120_columns():
    long = [f"{path.relative_to(ROOT)}:{i}: {len(line)} columns"
            for path in python_files()
            for i, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1) if len(line) > LIMIT]
    assert long == [], "\n".join(long)


def test_the_check_reads_the_tree():
    files = list(python_files())
    assert ROOT / "benzin" / "render" / "renderer.py" in files and Path(__file__) in files
