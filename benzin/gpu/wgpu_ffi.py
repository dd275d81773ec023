"""wgpu-py's C header parsed once per header version, not once per process (a CPU's first frame ~0.6 s sooner).

wgpu-py's native backend, when imported, runs ``cffi.FFI().cdef(<its combined header>)``: pycparser, in pure
Python, over ~5,000 lines (0.5-0.8 s of every process on the 2-core CI machine; a third of a first frame), and
cffi's in-line FFI then parses every type string again the first time wgpu-py spells it (cffi_types.py). cffi's
*out-of-line ABI mode* keeps what one ``cdef`` parsed as data (``FFI.emit_python_code``: the type tables as
literals), and its FFI object, ``_cffi_backend.FFI``, built from those tables, resolves type strings in C.

``install()`` (called before wgpu's native backend is first imported) imports it while ``cffi.FFI`` is a factory
that hands wgpu-py's ``_ffi`` module -- and only it -- such an object, built from ``<cache>/wgpu-ffi`` (keyed by
the header's text and cffi's version; on a miss parsed once with cffi's own ``cdef`` and stored). The object's
``cdef`` checks it is given the very header it was built from and ``set_source`` accepts the ABI-mode call
wgpu-py makes; everything else (``new``, ``cast``, ``dlopen``, ``callback``...) is cffi's own C implementation.
The cache entry is read with ``ast.literal_eval`` (never executed). Any failure -- another cffi, an entry of
another shape, no cache -- falls back to wgpu-py's own import, so this only ever changes how fast it starts
(tests/gpu/test_wgpu_ffi.py: the same types, the same layouts, the same first image). ``BENZIN_WGPU_FFI=off``
leaves wgpu-py's import alone.
"""

from __future__ import annotations

import ast
import contextlib
import io
import logging
import os
import sys
import time
from pathlib import Path

from ..cache import DiskCache, digest, key_text

_log = logging.getLogger(__name__)
_FFI_MODULE = "wgpu.backends.wgpu_native._ffi"
_MODULE_NAME = "_benzin_wgpu_ffi"
_OFF = ("0", "off", "none", "false", "no")
_ARGS = ("_version", "_types", "_globals", "_struct_unions", "_enums", "_typenames", "_includes")
MAX_CACHE_BYTES = 4 << 20  # an entry is ~130 KB (one per header and cffi version); nothing larger is read
stats = {"installed": False, "cache": None, "seconds": 0.0, "reason": ""}


def _header() -> str:
    from wgpu._coreutils import get_header_filename

    return Path(get_header_filename("combined_header.h")).read_text()  # what _ffi.get_wgpu_header() reads


def _emitted_source(header: str) -> str:
    """The out-of-line ABI module cffi writes for ``header`` (one full pycparser run)."""
    import cffi

    ffi = cffi.FFI()
    ffi.cdef(header)
    ffi.set_source(_MODULE_NAME, None)
    out = io.StringIO()
    with contextlib.redirect_stdout(io.StringIO()):  # (cffi prints "generating ...")
        ffi.emit_python_code(out)
    return out.getvalue()


def _constructor_args(source: str) -> dict:
    """The keyword arguments of the ``_cffi_backend.FFI(...)`` call in an emitted module, as literals; raises
    ValueError for a source of any other shape."""
    tree = ast.parse(source)
    calls = [n.value for n in tree.body if isinstance(n, ast.Assign) and isinstance(n.value, ast.Call)]
    if len(calls) != 1 or ast.unparse(calls[0].func) != "_cffi_backend.FFI":
        raise ValueError("not one _cffi_backend.FFI(...) call")
    call = calls[0]
    if [ast.literal_eval(a) for a in call.args] != [_MODULE_NAME]:
        raise ValueError("unexpected module name")
    kwargs = {k.arg: ast.literal_eval(k.value) for k in call.keywords}
    if not set(kwargs) <= set(_ARGS) or "_types" not in kwargs:
        raise ValueError(f"unexpected arguments {sorted(kwargs)}")
    return kwargs


def _parsed_ffi_class():
    import _cffi_backend

    class ParsedFFI(_cffi_backend.FFI):
        """cffi's C-level FFI made from cached type tables; accepts the two calls wgpu-py's ``_ffi`` makes on
        an in-line FFI before using it."""

        header_digest = ""

        def cdef(self, csource, override=False, packed=False, pack=None):
            if digest(csource.encode()) != self.header_digest:  # (another header: never use mismatched tables)
                raise RuntimeError("benzin's parsed wgpu header does not match the header wgpu-py declares")

        def set_source(self, module_name, source, **kwargs):
            if source is not None:
                raise RuntimeError("benzin's parsed wgpu header supports cffi's ABI mode only")

    return ParsedFFI


def parsed_ffi(cache: DiskCache | None = None):
    """A ``_cffi_backend.FFI`` for wgpu-py's header, from the cache or parsed now (and cached)."""
    import cffi

    header = _header()
    cache = cache if cache is not None else DiskCache("wgpu-ffi", max_bytes=MAX_CACHE_BYTES)
    key = key_text("wgpu-ffi", digest(header.encode()), cffi.__version__, _MODULE_NAME)
    raw = cache.get(key)
    kwargs = None
    if raw is not None:
        try:
            kwargs = _constructor_args(raw.decode())
            stats["cache"] = "hit"
        except (ValueError, SyntaxError, UnicodeDecodeError) as exc:
            _log.warning("benzin cache: the parsed wgpu header %s is unreadable (%s); parsing it again",
                         cache.path(key), exc)
    if kwargs is None:
        source = _emitted_source(header)
        kwargs = _constructor_args(source)
        cache.put(key, source.encode())
        stats["cache"] = "miss"
    cls = _parsed_ffi_class()
    ffi = cls(_MODULE_NAME, **kwargs)
    ffi.header_digest = digest(header.encode())
    return ffi


def install() -> bool:
    """Import wgpu's native backend with benzin's parsed header; False (and wgpu-py's own import, later) when it
    is imported already or anything fails. Once per process."""
    if _FFI_MODULE in sys.modules or stats["reason"]:
        return False
    if os.environ.get("BENZIN_WGPU_FFI", "").strip().lower() in _OFF:
        stats["reason"] = "off (BENZIN_WGPU_FFI)"
        return False
    t0 = time.perf_counter()
    try:
        import cffi

        ready = parsed_ffi()
        real = cffi.FFI

        def ffi_factory(*args, **kwargs):
            # wgpu-py's _ffi module gets the parsed FFI, once; any other caller meanwhile a real one
            nonlocal ready
            caller = sys._getframe(1).f_globals.get("__name__")
            if caller == _FFI_MODULE and ready is not None and not args and not kwargs:
                handed, ready = ready, None
                return handed
            return real(*args, **kwargs)

        cffi.FFI = ffi_factory
        try:
            import wgpu.backends.wgpu_native  # noqa: F401  (its _ffi module calls FFI() and cdef() now)
        finally:
            cffi.FFI = real
            module = sys.modules.get(_FFI_MODULE)
            if module is not None and getattr(module, "FFI", None) is ffi_factory:
                module.FFI = real  # (leave no trace of the factory behind)
        stats["installed"] = ready is None
        stats["reason"] = "installed" if ready is None else "wgpu-py's _ffi did not call FFI()"
        return stats["installed"]
    except Exception as exc:  # noqa: BLE001  (an optimisation: wgpu-py imports itself as before)
        stats["reason"] = f"{type(exc).__name__}: {exc}"
        _log.debug("benzin's parsed wgpu header not used: %s", stats["reason"])
        return False
    finally:
        stats["seconds"] = time.perf_counter() - t0
