"""Bind groups declared once in Python: the layout, the WGSL ``@group/@binding`` lines and the bind group.

A ``Group`` is an ordered list of ``Slot`` s (one per binding; the binding number is the slot's
position, so it never depends on which optional slots a permutation has). A slot may exist only
when a shader define is set (``when="ENV"``): the layout of a permutation leaves it out, and the
generated WGSL wraps its declaration in ``#ifdef ENV``. A ``ShaderLayout`` is the groups of one
shader in order; its WGSL is served as the virtual include ``gen_layout_<name>.wgsl`` (see
``generated_source``), so a shader says ``#include "gen_layout_lighting.wgsl"`` and can never
disagree with the pipeline layout the Python side builds.

``bind_group(device, layout, {binding: resource})`` is the one place outside ``benzin.gpu`` that would
otherwise call ``create_bind_group``: resources may be benzin Buffers/Textures, raw views, samplers,
or buffer-binding dicts.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import GpuError
from .pipelines import ALL_STAGES, Binding

# name -> function returning WGSL text: virtual include files generated from Python declarations,
# found by every ShaderManager (gen_structs.wgsl, gen_layout_*.wgsl).
_GENERATED: dict = {}


def register_generated(name: str, source) -> None:
    """Serve ``source()`` (or the text ``source``) as the include file ``name`` on every device."""
    _GENERATED[name] = source if callable(source) else (lambda text=str(source): text)


def generated_source(name: str) -> str | None:
    fn = _GENERATED.get(name)
    return fn() if fn is not None else None


_TEXTURE_KINDS = {"texture": "f32", "unfilterable-texture": "f32", "uint-texture": "u32"}
_DIMS = {"2d": "2d", "2d-array": "2d_array", "cube": "cube", "3d": "3d"}
_ACCESS = {"write-only": "write", "read-only": "read", "read-write": "read_write"}


@dataclass(frozen=True)
class Slot:
    """One binding: its WGSL variable ``name``, its ``kind`` (as ``pipelines.Binding``) and its WGSL type.

    ``type`` is the WGSL type of a buffer variable (``"Frame"``, ``"array<Light>"``); storage textures
    give ``format``; ``when`` names the define without which the slot does not exist. ``format_define``
    names a define whose value, when set, replaces ``format`` (a storage format chosen per permutation:
    the HDR target's); the WGSL then spells the define, which the preprocessor substitutes.
    """

    name: str
    kind: str
    type: str = ""
    view_dimension: str = "2d"
    format: str = ""
    access: str = "write-only"
    when: str = ""
    visibility: int = ALL_STAGES
    format_define: str = ""
    dynamic: bool = False  # a buffer bound with a dynamic offset (set_bind_group's offsets, in slot order)

    def format_for(self, defines=()) -> str:
        if self.format_define and isinstance(defines, dict) and defines.get(self.format_define):
            return str(defines[self.format_define])
        return self.format

    def binding(self, index: int, defines=()) -> Binding:
        return Binding(index, self.kind, self.visibility, view_dimension=self.view_dimension,
                       format=self.format_for(defines), access=self.access, dynamic=self.dynamic)

    def wgsl(self, group: int, index: int) -> str:
        k, dim = self.kind, _DIMS[self.view_dimension]
        if k == "uniform":
            var = f"var<uniform> {self.name}: {self.type}"
        elif k == "read-only-storage":
            var = f"var<storage, read> {self.name}: {self.type}"
        elif k == "storage":
            var = f"var<storage, read_write> {self.name}: {self.type}"
        elif k in _TEXTURE_KINDS:
            var = f"var {self.name}: texture_{dim}<{_TEXTURE_KINDS[k]}>"
        elif k == "depth-texture":
            var = f"var {self.name}: texture_depth_{dim}"
        elif k == "storage-texture":
            fmt = self.format_define or self.format
            var = f"var {self.name}: texture_storage_{dim}<{fmt}, {_ACCESS[self.access]}>"
        elif k in ("sampler", "nonfiltering-sampler"):
            var = f"var {self.name}: sampler"
        elif k == "comparison-sampler":
            var = f"var {self.name}: sampler_comparison"
        else:
            raise GpuError(f"slot {self.name!r}: unknown binding kind {k!r}")
        return f"@group({group}) @binding({index}) {var};"


class Group:
    """A bind group layout by name: ``Group("lights_env", Slot(...), ...)``."""

    def __init__(self, name: str, *slots: Slot):
        names = [s.name for s in slots]
        if len(set(names)) != len(names):
            raise GpuError(f"group {name!r} names a slot twice: {names}")
        self.name = name
        self.slots = tuple(slots)

    def present(self, defines=()) -> list:
        """(binding, slot) pairs that exist under ``defines`` (a dict or a set of define names)."""
        return [(i, s) for i, s in enumerate(self.slots) if not s.when or s.when in defines]

    def layout(self, defines=()) -> tuple:
        """The ``Binding`` tuple of one permutation (what pipeline configs and the layout cache take)."""
        return tuple(s.binding(i, defines) for i, s in self.present(defines))

    def wgsl(self, group: int) -> str:
        lines = []
        for d, fmt in dict((s.format_define, s.format) for s in self.slots if s.format_define).items():
            lines += [f"#ifndef {d}", f"#define {d} {fmt}", "#endif"]  # the default format without the define
        for i, s in enumerate(self.slots):
            if s.when:
                lines += [f"#ifdef {s.when}", s.wgsl(group, i), "#endif"]
            else:
                lines.append(s.wgsl(group, i))
        return "\n".join(lines)

    def bind(self, device, resources: dict, defines=(), label: str = ""):
        """The bind group of one permutation from ``{slot name: resource}`` (every present slot needed)."""
        present = self.present(defines)
        missing = [s.name for _, s in present if s.name not in resources]
        if missing:
            raise GpuError(f"bind group {label or self.name!r}: no resource for {', '.join(missing)}")
        return bind_group(device, self.layout(defines), {i: resources[s.name] for i, s in present}, label or self.name)

    def __repr__(self):
        return f"<Group {self.name} {[s.name for s in self.slots]}>"


class ExternalGroup:
    """A group whose layout and WGSL another object owns (the descriptor tables): only its include."""

    def __init__(self, name: str, include: str):
        self.name = name
        self.include = include


class ShaderLayout:
    """The bind groups of one shader, in group order; served as ``gen_layout_<name>.wgsl``.

    ``groups(defines, external)`` gives a pipeline config's ``groups``: each ``Group``'s Binding
    tuple for those defines, and for an ``ExternalGroup`` the layout object in ``external[name]``.
    """

    def __init__(self, name: str, *groups, includes=("gen_structs.wgsl",)):
        self.name = name
        self.entries = tuple(groups)
        self.includes = tuple(includes)
        self.include = f"gen_layout_{name}.wgsl"
        register_generated(self.include, self.wgsl)

    def index(self, group_name: str) -> int:
        for i, g in enumerate(self.entries):
            if g.name == group_name:
                return i
        raise GpuError(f"shader layout {self.name!r} has no group {group_name!r}")

    def groups(self, defines=(), external=None) -> tuple:
        out = []
        for g in self.entries:
            if isinstance(g, ExternalGroup):
                if not external or g.name not in external:
                    raise GpuError(f"shader layout {self.name!r}: the layout of group {g.name!r} was not given")
                out.append(external[g.name])
            else:
                out.append(g.layout(defines))
        return tuple(out)

    def wgsl(self) -> str:
        lines = [f"// Generated from the ShaderLayout {self.name!r} (benzin/render/bindings.py): edit there, not here."]
        lines += [f'#include "{inc}"' for inc in self.includes]
        for i, g in enumerate(self.entries):
            lines.append(f'#include "{g.include}"' if isinstance(g, ExternalGroup) else g.wgsl(i))
        return "\n".join(lines) + "\n"


def _resource(value):
    """A bind group entry resource from a benzin Buffer/Texture, a view, a sampler or a ready dict."""
    if callable(getattr(value, "binding", None)) and hasattr(value, "size"):  # benzin Buffer
        return value.binding()
    if callable(getattr(value, "view", None)):  # benzin Texture (its default view)
        return value.view()
    return value


def bind_group(device, layout, resources: dict, label: str = ""):
    """``create_bind_group`` with a ``Binding`` tuple (or a ready GPUBindGroupLayout) and
    ``{binding number: resource}``; a validation error names ``label``."""
    bgl = device.pipelines.bind_group_layout(layout) if isinstance(layout, tuple) else layout
    entries = [{"binding": int(b), "resource": _resource(r)} for b, r in sorted(resources.items())]
    with device.guard(f"bind group {label!r}"):
        return device.wgpu.create_bind_group(label=label, layout=bgl, entries=entries)
