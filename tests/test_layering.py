"""Layers depend downward only, and no module imports itself in a circle.

benzin.gpu -> (nothing of benzin but errors/color); benzin.scene -> gpu; benzin.render -> scene, gpu;
the applications (benzin.cli, benzin.bench, benzin.sandbox, benzin.batch) -> render and below, never the other
way. Function-level (lazy) imports count: a cycle through one is still a cycle.
"""

import ast
import re
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent / "benzin"
APPS = ("benzin.cli", "benzin.bench", "benzin.sandbox", "benzin.batch")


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
    assert _violations("gpu", ("benzin.scene", "benzin.render") + APPS) == []


def test_scene_does_not_import_render():
    assert _violations("scene", ("benzin.render",) + APPS) == []


def test_render_does_not_import_the_applications():
    assert _violations("render", APPS) == []


def test_sandbox_and_bench_do_not_import_the_cli_or_each_other():
    assert _violations("sandbox", ("benzin.cli", "benzin.bench")) == []
    assert _violations("bench", ("benzin.cli", "benzin.sandbox")) == []


def _module_graph() -> dict:
    """module -> the benzin modules it imports (a name that is not a module resolves to its package)."""
    modules = {}
    for path in ROOT.rglob("*.py"):
        parts = path.relative_to(ROOT.parent).with_suffix("").parts
        modules[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    graph = {}
    for mod, path in modules.items():
        edges = set()
        for name in imported_modules(path):
            while name and name not in modules:
                name = name.rpartition(".")[0]
            if name and name != mod:
                edges.add(name)
        graph[mod] = edges
    return graph


def _cycles(graph) -> list:
    """Strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_no_import_cycles():
    assert _cycles(_module_graph()) == []


def test_the_cycle_finder_finds_one():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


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


# wgpu objects are made in benzin/gpu (ARCHITECTURE.md); the layers above call its helpers.
_CREATE = re.compile(r"\.create_(bind_group|bind_group_layout|buffer|texture|sampler|shader_module|command_encoder|"
                     r"render_bundle_encoder|query_set|pipeline_layout|render_pipeline|compute_pipeline)\(")


def test_only_the_gpu_layer_makes_wgpu_objects():
    bad = []
    for layer in ("scene", "render", "cli", "sandbox", "batch"):
        for path in sorted((ROOT / layer).rglob("*.py")):
            for i, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
                if _CREATE.search(line) and "b.create_" not in line:  # b.create_texture: a graph declaration
                    bad.append(f"{path.relative_to(ROOT.parent)}:{i}: {line.strip()}")
    assert bad == []


def test_every_package_is_installed_and_none_is_top_level_sandbox():
    config = tomllib.loads((ROOT.parent / "pyproject.toml").read_text())
    listed = set(config["tool"]["setuptools"]["packages"])
    found = {".".join(p.parent.relative_to(ROOT.parent).parts) for p in ROOT.rglob("__init__.py")}
    assert found - listed == set(), "packages missing from pyproject.toml"
    assert all(name == "benzin" or name.startswith("benzin.") for name in listed)
