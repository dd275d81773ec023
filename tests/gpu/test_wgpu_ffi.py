"""benzin.gpu.wgpu_ffi: the FFI built from the cached parse of wgpu-py's header declares what cffi's own ``cdef``
declares (every typedef's kind, size, alignment and fields with their offsets, every enum's values, every
function's signature); a cache entry is data, never run; a fresh process with an empty cache parses once and the
next reads the entry (a damaged one is parsed again); and a frame is the same image, bit for bit, with wgpu-py's
own in-line FFI (``BENZIN_WGPU_FFI=off``), where cffi_types.py's batch leaves no type to resolve lazily."""

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from benzin.cache import DiskCache
from benzin.gpu import wgpu_ffi


@pytest.fixture(scope="module")
def both(tmp_path_factory):
    import cffi

    inline = cffi.FFI()
    inline.cdef(wgpu_ffi._header())
    parsed = wgpu_ffi.parsed_ffi(DiskCache("wgpu-ffi", root=tmp_path_factory.mktemp("cache")))
    return inline, parsed


def _cname(ctype):
    # The out-of-line FFI names a typedef'd struct by its tag ("struct WGPUColor"), the in-line one by the typedef
    # ("WGPUColor"): the header declares both names for one type (typedef struct WGPUColor {...} WGPUColor).
    return re.sub(r"\b(struct|union|enum) ", "", ctype.cname)


def _describe(ffi, ctype):
    out = {"kind": ctype.kind, "cname": _cname(ctype)}
    if ctype.kind in ("struct", "union"):
        out["size"], out["align"] = ffi.sizeof(ctype), ffi.alignof(ctype)
        out["fields"] = [(name, _cname(f.type), f.offset, f.bitsize) for name, f in ctype.fields]
    elif ctype.kind == "enum":
        out["values"] = sorted(ctype.elements.items())
    elif ctype.kind == "primitive":
        out["size"] = ffi.sizeof(ctype)
    return out


def test_every_declaration_is_the_one_cffi_parses(both):
    inline, parsed = both
    declared = inline._parser._declarations
    typedefs = sorted(k.split(" ", 1)[1] for k in declared if k.startswith("typedef "))
    functions = sorted(k.split(" ", 1)[1] for k in declared if k.startswith("function "))
    assert len(typedefs) > 400 and len(functions) > 150  # (the whole header, not a part of it)
    for name in typedefs:  # (the in-line side from its parsed model: typeof would run pycparser once per name)
        with inline._lock:
            reference = inline._get_cached_btype(declared[f"typedef {name}"][0])
        assert _describe(parsed, parsed.typeof(name)) == _describe(inline, reference), name
    lib_path = __import__("wgpu.backends.wgpu_native._ffi", fromlist=["lib_path"]).lib_path
    lib_inline, lib_parsed = inline.dlopen(lib_path), parsed.dlopen(lib_path)
    missing = []
    for name in functions:
        try:
            fn = getattr(lib_inline, name)
        except (AttributeError, NotImplementedError):
            missing.append(name)  # (declared, absent from this build of the library: absent from both)
            continue
        assert _cname(parsed.typeof(getattr(lib_parsed, name))) == _cname(inline.typeof(fn)), name
    assert len(missing) < len(functions) // 4
    for name in ("WGPUTextureFormat_RGBA8Unorm", "WGPUBufferUsage_MapRead", "WGPULogLevel_Error"):
        assert getattr(lib_parsed, name) == getattr(lib_inline, name), name


def test_a_cache_entry_is_read_as_literals_only():
    source = wgpu_ffi._emitted_source(wgpu_ffi._header())
    assert wgpu_ffi._constructor_args(source)["_types"]
    evil = source.replace("_types = b'", "_types = __import__('os').getcwd() or b'", 1)
    assert evil != source
    with pytest.raises(ValueError):
        wgpu_ffi._constructor_args(evil)
    with pytest.raises(ValueError):
        wgpu_ffi._constructor_args(source.replace("_cffi_backend.FFI(", "print(", 1))
    with pytest.raises(ValueError):  # literals of the wrong types: refused before cffi's C code sees them
        wgpu_ffi._constructor_args(re.sub(r"_version = (0x[0-9a-fA-F]+)", r"_version = '\1'", source, count=1))
    with pytest.raises(ValueError):
        wgpu_ffi._constructor_args(source.replace("_types = b'", "_types = b'\\x00", 1))  # not whole words


SCRIPT = """
import json, sys
import numpy as np
from benzin.gpu import wgpu_ffi
from benzin.render.api.default_scene import default_scene
from benzin.render.renderer import Renderer
world, cam = default_scene(6)
r = Renderer(None, (48, 32), timers=False)
from wgpu.backends.wgpu_native._ffi import ffi
before = set(getattr(ffi, "_parsed_types", ()))
img = r.render(world, cam).read()
np.save(sys.argv[1], img)
lazy = sorted(set(getattr(ffi, "_parsed_types", ())) - before)
r.close()
print(json.dumps(dict(wgpu_ffi.stats, ffi=type(ffi).__name__, lazily_resolved=lazy)))
"""


def _run(tmp_path, name, **env_extra):
    env = dict(os.environ, BENZIN_CACHE=str(tmp_path / "cache"), PYTHONPATH=str(Path(__file__).resolve().parents[2]),
               **env_extra)
    out = tmp_path / f"{name}.npy"
    run = subprocess.run([sys.executable, "-c", SCRIPT, str(out)], env=env, capture_output=True, text=True,
                         timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    return np.load(out), json.loads(run.stdout.strip().splitlines()[-1]), run.stderr


@pytest.mark.gpu
def test_fresh_processes_parse_once_and_draw_the_same_image(tmp_path):
    cold, s_cold, _ = _run(tmp_path, "cold")
    assert (s_cold["installed"], s_cold["cache"], s_cold["ffi"]) == (True, "miss", "ParsedFFI")
    entries = list((tmp_path / "cache" / "wgpu-ffi").rglob("*.bzc"))
    assert len(entries) == 1
    warm, s_warm, _ = _run(tmp_path, "warm")
    assert (s_warm["installed"], s_warm["cache"]) == (True, "hit") and s_warm["seconds"] < s_cold["seconds"]
    raw = bytearray(entries[0].read_bytes())
    raw[len(raw) // 2] ^= 0x5A  # a damaged entry: parsed again, the same image
    entries[0].write_bytes(bytes(raw))
    again, s_again, err = _run(tmp_path, "damaged")
    assert (s_again["installed"], s_again["cache"]) == (True, "miss") and "damaged or foreign" in err
    own, s_own, _ = _run(tmp_path, "inline", BENZIN_WGPU_FFI="off")  # wgpu-py's own in-line FFI
    assert (s_own["installed"], s_own["ffi"]) == (False, "FFI") and s_own["reason"].startswith("off")
    assert s_own["lazily_resolved"] == []  # cffi_types.py's batch still covers every type of a frame
    assert cold.std() > 0
    for img in (warm, again, own):
        assert np.array_equal(cold, img)
