"""Plan: the compiled, per-frame form of a RenderGraph, and the PassContext its passes see.

A Plan is immutable apart from ``rebind`` (swap an imported object, e.g. this frame's swap-chain
view). ``execute`` is a plain loop over pre-built contexts: no validation, no allocation. A pass's
``prepare`` runs before its first execute and again only after a rebind changed an object that
prepare looked at (the context records which names it asked for).
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass
from typing import NamedTuple

from ...gpu.pass_templates import PassTemplates
from .types import GraphError, flag_names


class Permutation(NamedTuple):
    shader: str
    defines: dict

    def __str__(self):
        d = ", ".join(f"{k}={v}" for k, v in sorted(self.defines.items()))
        return f"{self.shader} {{{d}}}" if d else self.shader


@dataclass
class ResourceInfo:
    """One resource as the plan uses it. ``first``/``last`` index ``plan.live_passes``.

    ``slot`` numbers the physical pool objects: transients with the same slot alias one object.
    Imported resources have ``slot=None`` and cost no transient bytes.
    """

    name: str
    kind: str
    format: str | None
    size: tuple | None
    bytes: int
    usage: int
    first: int
    last: int
    imported: bool
    output: bool = False
    slot: int | None = None

    @property
    def usage_names(self) -> tuple[str, ...]:
        return flag_names(self.usage, self.kind)


class PassContext:
    """What ``execute(ctx, data)`` sees: the encoder, the declared resources, ``extra`` and timers."""

    __slots__ = ("pass_name", "encoder", "extra", "device", "_plan", "_declared", "_timers", "_seen", "templates")

    def __init__(self, plan, pass_name, declared):
        self.pass_name = pass_name
        self.encoder = None
        self.extra = None
        self.device = plan.device  # the device the plan was compiled for (None on the mock pool)
        # a proxy: the plan holds its contexts, and a strong link back made every compiled plan (with
        # its transient targets, timers and the renderer's scene) a cycle only the cyclic GC frees
        self._plan = weakref.proxy(plan)
        self._declared = frozenset(declared)
        self._timers = None
        self._seen = None  # while prepare runs: the names it asks for
        self.templates = PassTemplates()  # this pass's descriptors, built once (a static frame builds none)

    def _get(self, name, kind):
        if name not in self._declared:
            raise GraphError(f"pass {self.pass_name!r} asks for {name!r}, which its setup did not declare")
        have = self._plan.resources[name].kind
        if have != kind:
            raise GraphError(f"pass {self.pass_name!r} asks for {have} {name!r} as a {kind}")
        if self._seen is not None:
            self._seen.add(name)
        return self._plan._objects[name]

    def texture(self, name: str):
        """The benzin Texture (or the imported object) behind ``name``."""
        return self._get(name, "texture")

    def view(self, name: str):
        """A GPUTextureView of the whole texture (cached: the same object every frame)."""
        self._get(name, "texture")
        return self._plan.view(name)

    def buffer(self, name: str):
        """The benzin Buffer (or the imported object) behind ``name``."""
        return self._get(name, "buffer")

    def desc(self, name: str):
        """The TextureDesc / BufferDesc of a transient, None for an imported resource."""
        if name not in self._declared:
            raise GraphError(f"pass {self.pass_name!r} asks for {name!r}, which its setup did not declare")
        return None if self._plan.resources[name].imported else self._plan._kinds[name][1]

    def attachment(self, name: str, **overrides) -> dict:
        """A colour or depth attachment dict for ``begin_render_pass``.

        The first live writer of a texture whose desc has ``clear`` clears it; everyone else loads,
        so passes never need to know who ran before them. A pass that only reads a depth buffer
        (``attachment-read``) gets a read-only depth attachment. ``overrides`` replace keys.
        """
        self._get(name, "texture")
        view, fmt = self._plan.view(name), self._plan.resources[name].format
        clear = self._plan._clears.get((self.pass_name, name))
        if fmt.startswith("depth"):
            if name not in self._plan._writes[self.pass_name]:
                att = {"view": view, "depth_read_only": True}
            else:
                att = {"view": view, "depth_load_op": "clear" if clear else "load", "depth_store_op": "store",
                       "depth_clear_value": float(clear[0]) if clear else 0.0}
        else:
            att = {"view": view, "resolve_target": None, "load_op": "clear" if clear else "load",
                   "store_op": "store", "clear_value": clear or (0, 0, 0, 0)}
        att.update(overrides)
        return att

    def timestamp_writes(self, pass_name: str | None = None):
        """``timers.timestamp_writes(name)`` when the plan runs with timers that have it, else None."""
        fn = getattr(self._timers, "timestamp_writes", None)
        return fn(pass_name or self.pass_name) if fn is not None else None

    def begin_render_pass(self, color_attachments, depth_stencil_attachment=None):
        """``encoder.begin_render_pass`` labelled with the pass's name and timed with its timestamps
        (from a descriptor made once for these attachments: gpu/pass_templates.py)."""
        return self.templates.begin_render(self.encoder, self.pass_name, color_attachments, depth_stencil_attachment,
                                           self.timestamp_writes())

    def begin_compute_pass(self):
        """``encoder.begin_compute_pass`` labelled with the pass's name and timed with its timestamps."""
        return self.templates.begin_compute(self.encoder, self.pass_name, self.timestamp_writes())


class _Step:
    """One live pass as the plan runs it: execute, its data or prepared object, and prepare's state."""

    __slots__ = ("execute", "prepare", "data", "ctx", "arg", "stale", "uses", "_prepared")

    def __init__(self, node, ctx):
        self.execute, self.prepare, self.data, self.ctx = node.execute, node.prepare, node.data, ctx
        self.arg = node.data  # what execute gets: setup's data, or prepare's result once it ran
        self.stale = node.prepare is not None
        self.uses = frozenset()
        self._prepared = 0

    @property
    def prepared(self) -> int:
        return self._prepared


class Plan:
    """Live passes in order, resources with lifetimes and flags, culled passes with reasons."""

    def __init__(self, order, infos, objects, reasons, clears, kinds, screen, pool, device=None):
        self.device = device
        self._order = order
        self.resources: dict[str, ResourceInfo] = infos
        self._objects = objects
        self._reasons = reasons
        self._clears = clears
        self._kinds = kinds
        self.screen_size = screen
        self._pool = pool
        self._generation = getattr(pool, "generation", None)
        self._views: dict = {}
        self._writes = {p.name: {w for w, _ in p.writes} for p in order}
        self._steps = [_Step(p, PassContext(self, p.name, p.touches())) for p in order]
        self.live_passes: list[str] = [p.name for p in order]
        self.culled_passes: list[str] = list(reasons)
        self.permutations: dict[str, list] = {p.name: list(p.shaders) for p in order}

    # --- per frame ---------------------------------------------------------------------------
    def execute(self, encoder, extra=None, timers=None):
        """Call each live pass's ``execute(ctx, data)`` in order."""
        if getattr(self._pool, "generation", None) != self._generation:
            raise GraphError("this plan's transients were handed to a later "
                             "compile() on the same pool; use the new plan")
        for step in self._steps:
            ctx = step.ctx
            ctx.encoder, ctx.extra, ctx._timers = encoder, extra, timers
            try:
                if step.prepare is not None and step.stale:
                    ctx._seen = set()
                    try:
                        step.arg = step.prepare(ctx, step.data)
                        step._prepared += 1
                    finally:
                        step.uses, ctx._seen, step.stale = frozenset(ctx._seen), None, False
                step.execute(ctx, step.arg)
            except Exception as exc:
                exc.add_note(f"in render graph pass {ctx.pass_name!r}")
                raise

    def rebind(self, name: str, obj):
        """Swap the object of an imported resource (same format and size) without compiling.

        Rebinding the object already bound is free; a different object re-runs the ``prepare`` of
        every pass whose prepare used this name (its bind groups pointed at the old object).
        """
        info = self.resources.get(name)
        if info is None or not info.imported:
            raise GraphError(f"rebind of {name!r}: only imported resources used by live passes can be rebound")
        if self._objects[name] is obj:
            return
        self._objects[name] = obj
        self._views.pop(name, None)
        for step in self._steps:
            if name in step.uses:
                step.stale = True
            if name in step.ctx._declared:
                step.ctx.templates.clear()  # descriptors holding the old view go (their keys never match again)

    @property
    def prepares(self) -> int:
        """How many times a pass's prepare has run on this plan (tests: prepare is not per frame)."""
        return sum(s.prepared for s in self._steps)

    # --- access after execute (readback) and from passes -------------------------------------
    def texture(self, name: str):
        return self._objects[self._known(name)]

    def buffer(self, name: str):
        return self._objects[self._known(name)]

    def view(self, name: str):
        v = self._views.get(name)
        if v is None:
            obj = self._objects[self._known(name)]
            if callable(getattr(obj, "view", None)):  # benzin Texture (its own view cache) or a pool fake
                v = obj.view()
            elif hasattr(obj, "create_view"):  # a raw GPUTexture
                v = obj.create_view()
            else:  # already a GPUTextureView
                v = obj
            self._views[name] = v
        return v

    def _known(self, name):
        if name not in self._objects:
            raise GraphError(f"{name!r} is not used by any live pass of this plan")
        return name

    # --- reporting ---------------------------------------------------------------------------
    @property
    def transient_bytes(self) -> int:
        """Bytes of the distinct pool objects this plan holds (aliased resources count once)."""
        per_slot = {r.slot: r.bytes for r in self.resources.values() if r.slot is not None}
        return sum(per_slot.values())

    @property
    def unaliased_bytes(self) -> int:
        return sum(r.bytes for r in self.resources.values() if r.slot is not None)

    def culled_reason(self, name: str) -> str:
        return self._reasons[name]

    def _sharing(self, info):
        return [r.name for r in self.resources.values() if r.slot == info.slot and r.name != info.name]

    def describe(self) -> str:
        """A human-readable plan: passes, resources with lifetimes and aliasing, culled passes, totals."""
        w, h = self.screen_size
        lines = [f"render plan: {len(self.live_passes)} live passes, {len(self.culled_passes)} culled, screen {w}x{h}",
                 "passes (in order):"]
        for i, p in enumerate(self._order):
            perms = "; ".join(str(s) for s in p.shaders)
            tag = "  [side effect]" if p.side_effect else ""
            lines.append(f"  {i:>2} {p.name:<20} {p.kind:<8}{perms}{tag}".rstrip())
        lines.append("resources:")
        width = max([len(n) for n in self.resources] + [4])
        spans = {r.name: f"{self._order[r.first].name}..{self._order[r.last].name}" for r in self.resources.values()}
        span_w = max([len(s) for s in spans.values()] + [4])
        for r in sorted(self.resources.values(), key=lambda r: (r.first, r.name)):
            size = f"{r.size[0]}x{r.size[1]}" if r.size else "-"
            span = f"{spans[r.name]:<{span_w}}"
            if r.imported:
                note = "imported"
            else:
                others = self._sharing(r)
                note = f"slot {r.slot}" + (f", aliases {', '.join(others)}" if others else "")
            if r.output:
                note += ", output"
            lines.append(f"  {r.name:<{width}}  {r.format or r.kind:<16} {size:>10} {r.bytes:>13,} B  "
                         f"{span}  [{note}]  {'|'.join(r.usage_names)}")
        if self.culled_passes:
            lines.append("culled:")
            lines += [f"  {n}: {self._reasons[n]}" for n in self.culled_passes]
        slots = len({r.slot for r in self.resources.values() if r.slot is not None})
        lines.append(f"transient: {self.transient_bytes:,} bytes in {slots} pool objects "
                     f"({self.unaliased_bytes:,} bytes without aliasing)")
        return "\n".join(lines)

    def to_dict(self) -> dict:
        """JSON-able form of the plan (for ``benzin render --explain --json`` and the sandbox UI)."""
        return {
            "screen_size": list(self.screen_size),
            "passes": [{"name": p.name, "kind": p.kind, "side_effect": p.side_effect,
                        "reads": [[n, u] for n, u in p.reads], "writes": [[n, u] for n, u in p.writes],
                        "creates": sorted(p.creates),
                        "permutations": [{"shader": s.shader, "defines": dict(s.defines)} for s in p.shaders]}
                       for p in self._order],
            "resources": {r.name: {"kind": r.kind, "format": r.format, "size": list(r.size) if r.size else None,
                                   "bytes": r.bytes, "usage": list(r.usage_names), "first": self.live_passes[r.first],
                                   "last": self.live_passes[r.last], "imported": r.imported, "output": r.output,
                                   "slot": r.slot, "aliases": self._sharing(r) if r.slot is not None else []}
                          for r in self.resources.values()},
            "culled": [{"name": n, "reason": self._reasons[n]} for n in self.culled_passes],
            "transient_bytes": self.transient_bytes,
            "unaliased_bytes": self.unaliased_bytes,
        }
