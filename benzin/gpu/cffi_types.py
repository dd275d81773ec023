"""Resolve wgpu-py's C type strings in one batch before the first wgpu call (a first frame 2-10x faster).

The fallback of wgpu_ffi.py: where wgpu-py's native backend was imported with its own in-line FFI (imported
before benzin's first adapter enumeration, or ``BENZIN_WGPU_FFI=off``).

wgpu-py builds every descriptor with ``ffi.new("WGPUFoo *")``. cffi resolves a type string the first
time it sees it by running pycparser over a small source that re-declares every typedef it knows
(~430 for wgpu's header), so each new type costs ~0.05-0.15 s of pure Python; a first frame meets
~75 of them (measured: 11 of the 15 s of a first DamagedHelmet frame on lavapipe, and most of
``Device.create``). ``prime()`` collects the type strings wgpu-py's own source spells (string
literals like ``"WGPURenderPassDescriptor *"``, ``"WGPUBindGroupEntry[]"``, the callback
signatures, and ``new_struct("WGPUFoo")``'s ``"WGPUFoo *"``) and resolves them all with ONE parse,
through the same cffi functions ``FFI.typeof`` uses, so the cached results are the objects a lazy
lookup would have produced (tests/gpu/test_cffi_types.py checks that).

It uses cffi internals (``_parser``, ``_parsed_types``, ``_get_cached_btype``, ``_lock``): any
failure (another cffi version) leaves the cache as it was, and wgpu-py resolves lazily as before.
"""

from __future__ import annotations

import logging
import re
from pathlib import Path

_log = logging.getLogger(__name__)
_TYPE = re.compile(r"^(?:(?:WGPU\w+|u?int\d+_t|char|u?intptr_t|void)\s*(?:\*|\[\])?\s*|void\s*\(.*\))$")
_NAME = re.compile(r"^WGPU\w+$")
_LITERAL = re.compile(r'"([^"\n]{1,160})"')
_done = False
stats = {"primed": 0, "seconds": 0.0}


def wgpu_type_strings(ffi) -> list[str]:
    """The C type strings found in wgpu-py's native backend source that cffi has not resolved yet."""
    import wgpu.backends.wgpu_native as native

    declared = ffi._parser._declarations
    found = set()
    for path in Path(native.__file__).parent.glob("*.py"):
        for lit in _LITERAL.findall(path.read_text(encoding="utf-8")):
            if _TYPE.match(lit):
                found.add(lit)
            if _NAME.match(lit) and f"typedef {lit}" in declared:
                found.add(f"{lit} *")  # new_struct("WGPUFoo", ...) asks for "WGPUFoo *"

    def known(cdecl):  # every WGPU name in it is declared (a literal may be a message, not a type)
        return all(f"typedef {n}" in declared for n in re.findall(r"WGPU\w+", cdecl))

    return sorted(c for c in found if c not in ffi._parsed_types and known(c))


def resolve_all(ffi) -> int:
    """Resolve, in one parse, the type strings wgpu-py spells that cffi's in-line ``ffi`` has not resolved yet;
    returns how many were added. Raises on another cffi's internals (``prime`` catches it)."""
    cdecls = wgpu_type_strings(ffi)
    if not cdecls:
        return 0
    parser = ffi._parser
    # What Parser.parse_type does for one string, for all of them in one source.
    source = "".join(f"void __benzin_prime{i}(\n{c}\n);" for i, c in enumerate(cdecls))
    with ffi._lock:
        ast = parser._parse(source)[0]
        resolved = {}
        for cdecl, node in zip(cdecls, ast.ext[-len(cdecls):]):
            tp, _quals = parser._get_type_and_quals(node.type.args.params[0].type)
            raw = tp.is_raw_function  # as FFI._typeof_locked: function types become pointers
            if raw:
                tp = tp.as_function_pointer()
            resolved[cdecl] = (ffi._get_cached_btype(tp), raw)
        for cdecl, value in resolved.items():
            ffi._parsed_types.setdefault(cdecl, value)
    return len(resolved)


def prime() -> int:
    """Resolve wgpu-py's type strings now (once per process); returns how many were added."""
    global _done
    if _done:
        return 0
    _done = True
    import time

    t0 = time.perf_counter()
    try:
        from wgpu.backends.wgpu_native._ffi import ffi

        if not hasattr(ffi, "_parser"):
            return 0  # cffi's C-level FFI (wgpu_ffi.py): it resolves type strings in C, nothing to prime
        stats["primed"] = resolve_all(ffi)
        return stats["primed"]
    except Exception as exc:  # noqa: BLE001  (an optimisation: never fatal)
        _log.debug("cffi type priming skipped: %s: %s", type(exc).__name__, exc)
        return 0
    finally:
        stats["seconds"] = time.perf_counter() - t0
