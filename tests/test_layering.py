"""Layers depend downward only: benzin.render -> benzin.scene -> benzin.gpu."""

import ast
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent / "benzin"


def imported_modules(path: Path) -> set[str]:
    """Absolute names of everything ``path`` imports (relative imports resolved against its package)."""
    package = ".".join(path.relative_to(ROOT.parent).with_suffix("").parts)
    if path.name != "__init__.py":
        package = package.rsplit(".", 1)[0]
    names = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
        if isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)] if node.level > 1 else base
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            names.add(mod)
            names.update(f"{mod}.{a.name}" for a in node.names)  # `from .. import scene`
    return names


def _violations(layer: str, forbidden: tuple) -> list:
    bad = []
    for path in sorted((ROOT / layer).rglob("*.py")):
        for name in imported_modules(path):
            if any(name == f or name.startswith(f + ".") for f in forbidden):
                bad.append(f"{path.relative_to(ROOT.parent)} imports {name}")
    return bad


def test_gpu_imports_neither_scene_nor_render():
    assert _violations("gpu", ("benzin.scene", "benzin.render")) == []


def test_scene_does_not_import_render():
    assert _violations("scene", ("benzin.render",)) == []


def test_nothing_below_the_batch_imports_it():
    """benzin.batch is an application layer (over render, scene, gpu), like the CLI."""
    for layer in ("gpu", "scene", "render"):
        assert _violations(layer, ("benzin.batch", "benzin.cli", "benzin.bench")) == []
    assert _violations("batch", ("benzin.cli", "benzin.bench", "benzin.sandbox")) == []


@pytest.mark.parametrize("source, bad", [
    ("from ..scene import model", True),
    ("from .. import render", True),
    ("import benzin.render.passes", True),
    ("from .texture import Texture", False),
])
def test_the_checker_sees_relative_imports(tmp_path, monkeypatch, source, bad):
    fake = tmp_path / "benzin" / "gpu"
    fake.mkdir(parents=True)
    (fake / "x.py").write_text(source + "\n")
    monkeypatch.setattr(sys.modules[__name__], "ROOT", tmp_path / "benzin")
    assert bool(_violations("gpu", ("benzin.scene", "benzin.render"))) == bad
