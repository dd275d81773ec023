"""RenderGraph.compile(): a short list of named steps, each a small function.

validate -> dependencies -> cull -> order -> lifetimes -> usages -> allocate -> Plan.
Everything that can fail on a user's declaration fails here, with a sentence naming the pass and
the resource, so that ``Plan.execute`` can stay a plain loop.
"""

from __future__ import annotations

from .plan import Plan, ResourceInfo
from .types import (ALWAYS_BUFFER, ALWAYS_TEXTURE, READ_USAGES, WRITE_USAGES, BufferDesc, GraphError,
                          TextureDesc, flag_names)


def compile_graph(graph, screen_size, pool, device=None) -> Plan:
    screen = _check_screen(screen_size)
    kinds = _validate(graph)                                  # names resolve, kinds match usages, outputs exist
    deps, last_writer = _dependencies(graph)                  # each pass -> the earlier writers it needs
    live, reasons = _cull(graph, deps, last_writer)           # reachable from outputs and side effects
    order = [p for p in graph.passes if p.index in live]      # survivors keep declaration order
    spans = _lifetimes(order, set(graph.outputs))             # first/last live pass index per resource
    usage = _usages(order, kinds)                             # flags from surviving edges only
    _check_imports(graph, order, kinds)                       # imported objects must allow those uses
    infos = _infos(graph, kinds, spans, usage, screen)
    objects, slots = _allocate(graph, order, infos, pool)     # acquire before first use, release after last
    for name, slot in slots.items():
        infos[name].slot = slot
    clears = _clears(order, kinds)                            # first live writer of a cleared texture clears it
    return Plan(order, infos, objects, reasons, clears, kinds, screen, pool, device)


def _check_screen(size):
    try:
        w, h = int(size[0]), int(size[1])
    except (TypeError, ValueError, IndexError):
        raise GraphError(f"screen_size {size!r} must be (width, height)") from None
    if w < 1 or h < 1:
        raise GraphError(f"screen_size {w}x{h} must be at least 1x1")
    return w, h


def _validate(graph) -> dict:
    """Return name -> (kind, desc or Import, creator pass name or None); raise on the first mistake."""
    kinds = {name: (imp.kind, imp, None) for name, imp in graph.imports.items()}
    writers: dict[str, list] = {}
    for p in graph.passes:
        for name, desc in p.creates.items():
            if name in kinds:
                owner = kinds[name][2]
                why = "which is imported" if owner is None else f"which pass {owner!r} already creates"
                raise GraphError(f"pass {p.name!r} creates {name!r}, {why}")
            kinds[name] = ("texture" if isinstance(desc, TextureDesc) else "buffer", desc, p.name)
        for name, _ in p.writes:
            writers.setdefault(name, []).append(p)
    for p in graph.passes:
        for name, usage in p.writes:
            if name not in kinds:
                raise GraphError(f"pass {p.name!r} writes {name!r}, which no pass creates and nothing imports")
            imp = graph.imports.get(name)
            if imp is not None and imp.read_only:
                raise GraphError(f"pass {p.name!r} writes {name!r}, which is imported read-only")
            _check_usage(p, name, usage, kinds[name][0], "writes", WRITE_USAGES)
        for name, usage in p.reads:
            earlier = [w for w in writers.get(name, ()) if w.index < p.index]
            if name not in graph.imports and not earlier:
                later = [w.name for w in writers.get(name, ()) if w.index > p.index]
                if later:
                    raise GraphError(f"pass {p.name!r} reads {name!r}, which only the later pass {later[0]!r} writes; "
                                     f"add {later[0]!r} before {p.name!r}")
                raise GraphError(f"pass {p.name!r} reads {name!r}, which no pass writes and nothing imports")
            _check_usage(p, name, usage, kinds[name][0], "reads", READ_USAGES)
    for name in graph.outputs:
        if name not in kinds:
            raise GraphError(f"output {name!r} is neither created by a pass nor imported")
    return kinds


def _check_usage(p, name, usage, kind, verb, table):
    flag = table[usage][0 if kind == "texture" else 1]
    if flag is None:
        raise GraphError(f"pass {p.name!r} {verb} {kind} {name!r} as {usage!r}, which a {kind} cannot be")


def _dependencies(graph):
    """Each pass depends on the last earlier writer of everything it reads or writes.

    Writes depend too: an attachment write loads what the previous writer left (WebGPU's "load"),
    so dropping that writer would change the image. Returns (deps, final last writer per name).
    """
    deps, last = {}, {}
    for p in graph.passes:
        deps[p.index] = {last[n] for n in [r for r, _ in p.reads] + [w for w, _ in p.writes] if n in last}
        deps[p.index].discard(p.index)
        for name, _ in p.writes:
            last[name] = p.index
    return deps, last


def _cull(graph, deps, last_writer):
    """Walk back from outputs and side-effect passes; what is not reached vanishes, transitively."""
    stack = [p.index for p in graph.passes if p.side_effect]
    stack += [last_writer[o] for o in graph.outputs if o in last_writer]
    live = set()
    while stack:
        i = stack.pop()
        if i not in live:
            live.add(i)
            stack.extend(deps[i])
    reasons = {}
    for p in graph.passes:
        if p.index in live:
            continue
        if not p.writes:
            reasons[p.name] = "writes nothing and is not a side effect"
            continue
        users = [q.name for q in graph.passes if p.index in deps[q.index]]
        written = ", ".join(repr(n) for n in dict.fromkeys(w for w, _ in p.writes))
        if users:
            reasons[p.name] = f"only culled passes ({', '.join(users)}) use what it writes ({written})"
        else:
            reasons[p.name] = f"nothing reads what it writes ({written}) and none of it is an output"
    return live, reasons


def _lifetimes(order, outputs):
    """name -> [first, last] index into the live order; outputs live to the end of the frame."""
    spans = {}
    for i, p in enumerate(order):
        for name in p.touches():
            span = spans.setdefault(name, [i, i])
            span[1] = i
    for name in outputs:
        if name in spans:
            spans[name][1] = len(order) - 1
    return spans


def _usages(order, kinds):
    """Usage flags per resource, OR-ed from the live passes' reads and writes only."""
    usage = {}
    for p in order:
        for table, edges in ((READ_USAGES, p.reads), (WRITE_USAGES, p.writes)):
            for name, use in edges:
                col = 0 if kinds[name][0] == "texture" else 1
                usage[name] = usage.get(name, 0) | int(table[use][col])
    return usage


def _check_imports(graph, order, kinds):
    """An imported object that reports its usage must allow every live use (or wgpu fails mid-frame)."""
    for p in order:
        for table, edges in ((READ_USAGES, p.reads), (WRITE_USAGES, p.writes)):
            for name, use in edges:
                imp = graph.imports.get(name)
                have = getattr(imp.obj, "usage", None) if imp is not None else None
                if not isinstance(have, int):
                    continue
                need = int(table[use][0 if imp.kind == "texture" else 1])
                if need & ~have:
                    missing = ", ".join(flag_names(need & ~have, imp.kind))
                    raise GraphError(f"pass {p.name!r} uses imported {name!r} as "
                                     f"{use!r}, but its usage lacks {missing}")


def _infos(graph, kinds, spans, usage, screen):
    infos = {}
    for name, (first, last) in spans.items():
        kind, desc, _ = kinds[name]
        imp = graph.imports.get(name)
        flags = usage.get(name, 0)
        if imp is not None:
            fmt, size, nbytes = imp.format, imp.size, imp.nbytes
        elif kind == "texture":
            size = desc.resolve_size(screen)
            fmt, nbytes, flags = desc.format, desc.nbytes(size), flags | int(ALWAYS_TEXTURE)
        else:
            fmt, size, nbytes = None, None, desc.nbytes
            flags |= int(ALWAYS_BUFFER) | desc.hint_flags()
        infos[name] = ResourceInfo(name=name, kind=kind, format=fmt, size=size, bytes=nbytes, usage=flags,
                                   first=first, last=last, imported=imp is not None, output=name in graph.outputs)
    return infos


def _allocate(graph, order, infos, pool):
    """Simulate the frame: acquire a transient just before its first pass, release it after its last.

    Equal keys with disjoint lifetimes get the same pool object (aliasing). The plan keeps every
    object until the next ``compile()`` on the same pool, so ``execute()`` allocates nothing.
    """
    objects = {name: graph.imports[name].obj for name, info in infos.items() if info.imported}
    slots, ids = {}, {}
    starts: dict[int, list] = {}
    ends: dict[int, list] = {}
    for name, info in infos.items():
        if not info.imported:
            starts.setdefault(info.first, []).append(name)
            ends.setdefault(info.last, []).append(name)
    pool.begin_compile()
    try:
        for i in range(len(order)):
            for name in sorted(starts.get(i, ())):  # sorted: the same graph aliases the same way every compile
                info = infos[name]
                desc = next(p.creates[name] for p in graph.passes if name in p.creates)
                if isinstance(desc, BufferDesc):
                    obj = pool.acquire_buffer(desc, info.usage, label=name)
                else:
                    obj = pool.acquire(desc, info.usage, info.size, label=name)
                objects[name] = obj
                slots[name] = ids.setdefault(id(obj), len(ids))
            for name in sorted(ends.get(i, ())):
                pool.release(objects[name])
    finally:
        pool.end_compile()
    return objects, slots


def _clears(order, kinds):
    """(pass, texture) -> clear value, for the first live attachment write of a texture with ``clear``."""
    clears, seen = {}, set()
    for p in order:
        for name, use in p.writes:
            if name in seen:
                continue
            seen.add(name)
            desc = kinds[name][1]
            if use == "attachment" and isinstance(desc, TextureDesc) and desc.clear is not None:
                clears[(p.name, name)] = tuple(desc.clear)
    return clears
