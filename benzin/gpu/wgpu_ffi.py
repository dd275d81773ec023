"""wgpu-py's C header parsed once per header version, not once per process (a CPU's first frame ~1 s sooner).

wgpu-py's native backend, when imported, runs ``cffi.FFI().cdef(<its combined header>)``: pycparser, in pure
Python, over ~5,000 lines (0.5-0.8 s of every process on the 2-core CI machine; a third of a first frame), and
cffi's in-line FFI then parses every type string again the first time wgpu-py spells it (cffi_types.py). cffi's
*out-of-line ABI mode* keeps what one ``cdef`` parsed as data (``make_py_source``, what ``FFI.emit_python_code``
writes: the type tables as literals), and its FFI object, ``_cffi_backend.FFI``, built from those tables, resolves
type strings in C.

``install()`` (called before wgpu's native backend is first imported) imports it while ``cffi.FFI`` is a factory
that hands wgpu-py's ``_ffi`` module -- and only it -- such an object, built from ``<cache>/wgpu-ffi`` (keyed by
the header's text and cffi's version; on a miss, an unreadable entry or no cache, parsed with cffi's own ``cdef``
first, and stored). The object's ``cdef`` checks it is given the very header it was built from and ``set_source``
accepts the ABI-mode call wgpu-py makes; everything else (``new``, ``cast``, ``dlopen``, ``callback``...) is
cffi's own C implementation. The cache entry is read with ``ast.literal_eval`` (never executed) and its values'
types checked; cffi's C code trusts the tables' contents, so an entry is trusted as the drivers' compiled-shader
caches beside it are (benzin/cache.py: its digest finds damage, not forgery). Any failure leaves wgpu-py's own
import, so this only ever changes how fast it starts (tests/gpu/test_wgpu_ffi.py: the same types, the same
layouts, the same first image). ``BENZIN_WGPU_FFI=off`` leaves wgpu-py's import alone.
"""
from __future__ import annotations

import ast
import io
import logging
import os
import sys
import threading
import time
from pathlib import Path

from ..cache import OFF_VALUES, DiskCache, digest, key_text

_log = logging.getLogger(__name__)
_FFI_MODULE = "wgpu.backends.wgpu_native._ffi"
_MODULE_NAME = "_benzin_wgpu_ffi"
_ARGS = ("_version", "_types", "_globals", "_struct_unions", "_enums", "_typenames", "_includes")
MAX_CACHE_BYTES = 4 << 20  # an entry is ~130 KB (one per header and cffi version); nothing larger is read
_install_lock = threading.Lock()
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
    from cffi.recompiler import make_py_source  # (emit_python_code's own call, without its "generating" print)

    make_py_source(ffi, _MODULE_NAME, out)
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
    types = kwargs["_types"]
    if not isinstance(types, bytes) or len(types) % 4 or not isinstance(kwargs.get("_version"), int):
        raise ValueError("the type table is not whole 32-bit words, or no version")
    if not all(isinstance(v, tuple) for k, v in kwargs.items() if k not in ("_types", "_version")):
        raise ValueError("a table that is not a tuple")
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
    header_digest = digest(header.encode())
    cache = cache if cache is not None else DiskCache("wgpu-ffi", max_bytes=MAX_CACHE_BYTES)
    key = key_text("wgpu-ffi", header_digest, cffi.__version__, _MODULE_NAME)
    cls = _parsed_ffi_class()
    raw = cache.get(key)
    ffi = None
    if raw is not None:
        try:
            ffi = cls(_MODULE_NAME, **_constructor_args(raw.decode()))
            stats["cache"] = "hit"
        except Exception as exc:  # noqa: BLE001  (any unreadable entry: parsed again and replaced)
            _log.warning("benzin cache: the parsed wgpu header %s is unreadable (%s: %s); parsing it again",
                         cache.path(key), type(exc).__name__, exc)
    if ffi is None:
        source = _emitted_source(header)
        ffi = cls(_MODULE_NAME, **_constructor_args(source))
        cache.put(key, source.encode())
        stats["cache"] = "miss"
    ffi.header_digest = header_digest
    return ffi


def install() -> bool:
    """Import wgpu's native backend with benzin's parsed header; False (and wgpu-py's own import, later) when it
    is imported already or anything fails. Once per process."""
    with _install_lock:  # (two threads' first Device.create: one installs, the other finds it done)
        if _FFI_MODULE in sys.modules or stats["reason"]:
            return False
        if os.environ.get("BENZIN_WGPU_FFI", "").strip().lower() in OFF_VALUES:
            stats["reason"] = "off (BENZIN_WGPU_FFI)"
            return False
        return _install()


def _install() -> bool:
    t0 = time.perf_counter()
    try:
        import cffi
        import cffi.api

        ready = parsed_ffi()
        real = cffi.api.FFI  # (the class itself, whatever cffi.FFI is bound to now)
        before = set(sys.modules)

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
            if cffi.FFI is ffi_factory:
                cffi.FFI = real
            for name in set(sys.modules) - before:  # leave no trace of the factory behind: what was imported
                module = sys.modules.get(name)      # meanwhile (wgpu-py's _ffi, another thread's) gets the class
                if module is not None and getattr(module, "FFI", None) is ffi_factory:
                    module.FFI = real
        stats["installed"] = ready is None
        stats["reason"] = "installed" if ready is None else "wgpu-py's _ffi did not call FFI()"
        return stats["installed"]
    except Exception as exc:  # noqa: BLE001  (an optimisation: wgpu-py imports itself as before)
        stats["reason"] = f"{type(exc).__name__}: {exc}"
        _log.debug("benzin's parsed wgpu header not used: %s", stats["reason"])
        return False
    finally:
        stats["seconds"] = time.perf_counter() - t0
