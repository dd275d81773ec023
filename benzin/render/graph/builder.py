"""RenderGraph: passes declare what they create, read and write; ``compile()`` turns that into a Plan.

The smallest graph that gives ordering, culling, transient lifetimes and a readable plan (see
docs/render-graph.md). Resources are named by strings, which passes hand each other as arguments and
return values (nothing in a pass names what another pass creates). A pass is
``add_pass(name, setup, execute, prepare=None)``: ``setup(builder)`` runs at once, declares resources
and returns the pass's data; ``prepare(ctx, data)`` runs once per compiled plan, before the pass first
executes, and again only when an imported object it used is rebound (pipelines and bind groups are
made there); ``execute(ctx, prepared)`` runs per frame and sees only the resources it declared.

The graph is retained: build it once, ``compile()`` when the scene's needs or the screen size change,
and call ``plan.execute(encoder)`` every frame (no allocation, no validation there).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .plan import Permutation, Plan
from .transient import MockAllocator, TransientPool
from .types import PASS_KINDS, READ_USAGES, WRITE_USAGES, BufferDesc, GraphError, TextureDesc


@dataclass
class PassNode:
    """What one pass declared. ``reads``/``writes`` are (resource, usage) in declaration order."""

    name: str
    kind: str
    index: int
    execute: object
    prepare: object = None
    creates: dict = field(default_factory=dict)  # name -> TextureDesc | BufferDesc
    reads: list = field(default_factory=list)
    writes: list = field(default_factory=list)
    shaders: list = field(default_factory=list)
    side_effect: bool = False
    data: object = None

    def touches(self) -> set[str]:
        return set(self.creates) | {r for r, _ in self.reads} | {w for w, _ in self.writes}


@dataclass
class Import:
    """An external resource: not pooled, never freed by the graph."""

    name: str
    kind: str  # "texture" | "buffer"
    obj: object
    format: str | None
    size: tuple | None
    nbytes: int
    read_only: bool


class PassBuilder:
    """Handed to a pass's ``setup``; every call records a declaration on that pass."""

    def __init__(self, node: PassNode):
        self._node = node

    def create_texture(self, name: str, desc: TextureDesc) -> str:
        """Declare a transient texture owned by this pass; returns ``name`` for chaining."""
        if not isinstance(desc, TextureDesc):
            raise GraphError(f"pass {self._node.name!r} creates texture {name!r} with {desc!r}, not a TextureDesc")
        return self._create(name, desc)

    def create_buffer(self, name: str, desc: BufferDesc) -> str:
        """Declare a transient buffer owned by this pass; returns ``name``."""
        if not isinstance(desc, BufferDesc):
            raise GraphError(f"pass {self._node.name!r} creates buffer {name!r} with {desc!r}, not a BufferDesc")
        return self._create(name, desc)

    def _create(self, name, desc):
        if name in self._node.creates:
            raise GraphError(f"pass {self._node.name!r} creates {name!r} twice")
        self._node.creates[name] = desc
        return name

    def read(self, name: str, usage: str = "sampled") -> str:
        """Declare that this pass reads ``name``; it will run after the last earlier pass writing it."""
        if usage not in READ_USAGES:
            raise GraphError(f"pass {self._node.name!r} reads {name!r} as "
                             f"{usage!r}; read usages are {sorted(READ_USAGES)}")
        self._node.reads.append((name, usage))
        return name

    def write(self, name: str, usage: str = "attachment") -> str:
        """Declare that this pass writes ``name`` (keeping what earlier writers left: attachments load)."""
        if usage not in WRITE_USAGES:
            raise GraphError(f"pass {self._node.name!r} writes {name!r} as "
                             f"{usage!r}; write usages are {sorted(WRITE_USAGES)}")
        if usage == "attachment" and self._node.kind != "render":
            raise GraphError(f"pass {self._node.name!r} is a {self._node.kind} "
                             f"pass and cannot write {name!r} as an attachment")
        self._node.writes.append((name, usage))
        return name

    def shader(self, file: str, defines: dict | None = None):
        """Record a shader permutation this pass uses (only for ``describe()`` and ``to_dict()``)."""
        self._node.shaders.append(Permutation(str(file), dict(defines or {})))

    def side_effect(self):
        """Never cull this pass (a readback, a timer query, a write to something outside the graph)."""
        self._node.side_effect = True


class RenderGraph:
    """A retained list of passes and imports; ``compile()`` makes the per-frame Plan."""

    def __init__(self):
        self.passes: list[PassNode] = []
        self.imports: dict[str, Import] = {}
        self.outputs: list[str] = []

    def add_pass(self, name: str, setup, execute, kind: str = "render", prepare=None):
        """Run ``setup(builder)`` now; keep ``execute`` (and ``prepare``) for the plan. Returns setup's data.

        Without ``prepare`` the plan calls ``execute(ctx, data)``; with it, ``execute(ctx, prepare(ctx, data))``
        where ``prepare`` runs once per plan (and after a rebind of an imported object it looked at).
        """
        if kind not in PASS_KINDS:
            raise GraphError(f"pass {name!r} has kind {kind!r}; kinds are {', '.join(PASS_KINDS)}")
        if any(p.name == name for p in self.passes):
            raise GraphError(f"pass {name!r} is added twice")
        node = PassNode(name=name, kind=kind, index=len(self.passes), execute=execute, prepare=prepare)
        node.data = setup(PassBuilder(node)) if setup is not None else None
        self.passes.append(node)
        return node.data

    def import_texture(self, name: str, texture, format: str | None = None, size=None, read_only: bool = False):
        """Register an external texture (a benzin Texture, a GPUTexture or a GPUTextureView).

        ``format`` and ``size`` default to the object's own; a bare view has neither, so pass them.
        Re-importing a name replaces the object (the next ``compile()`` picks it up); to swap the
        object every frame without compiling, use ``plan.rebind(name, obj)``.
        """
        fmt = format or getattr(texture, "format", None)
        sz = size or getattr(texture, "size", None)
        if not isinstance(fmt, str) or sz is None:
            raise GraphError(f"imported texture {name!r} needs format= and size= (the object has none)")
        sz = (int(sz[0]), int(sz[1]))
        try:
            nbytes = TextureDesc(fmt, sz).nbytes(sz)
        except GraphError as exc:
            raise GraphError(f"imported texture {name!r}: {exc}") from None
        # A benzin Texture knows its real footprint (all mips and layers, e.g. a cube map).
        own = getattr(texture, "nbytes", None)
        nbytes = int(own) if isinstance(own, int) else nbytes
        self._import(Import(name, "texture", texture, fmt, sz, nbytes, read_only))

    def import_buffer(self, name: str, buffer, read_only: bool = False):
        """Register an external buffer (a benzin Buffer or a GPUBuffer)."""
        self._import(Import(name, "buffer", buffer, None, None, int(getattr(buffer, "size", 0)), read_only))

    def _import(self, imp: Import):
        old = self.imports.get(imp.name)
        if old is not None and old.kind != imp.kind:
            raise GraphError(f"{imp.name!r} is already imported as a {old.kind}")
        self.imports[imp.name] = imp

    def mark_output(self, name: str):
        """Declare something the frame must produce (present, readback): its writers are never culled."""
        if name not in self.outputs:
            self.outputs.append(name)

    def compile(self, device=None, screen_size=(1, 1), pool=None) -> Plan:
        """Validate, cull, order, derive usages, allocate transients; see ``graph.compile``.

        ``pool`` should live as long as the renderer (reuse across compiles); without one a fresh
        ``TransientPool(device)`` (or ``MockAllocator()`` when ``device`` is None) is made each time.
        """
        from .compile import compile_graph

        if pool is None:
            pool = TransientPool(device) if device is not None else MockAllocator()
        return compile_graph(self, screen_size, pool, device)
