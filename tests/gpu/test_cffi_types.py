"""benzin.gpu.cffi_types (the fallback where wgpu-py keeps its own in-line FFI): wgpu-py's C type strings resolved
in one batch are the very types cffi's own lazy lookup gives. That a frame then resolves none lazily is checked
in a process of wgpu-py's own FFI (tests/gpu/test_wgpu_ffi.py)."""

from benzin.gpu import cffi_types, wgpu_ffi


def test_batch_resolved_types_are_the_lazily_resolved_ones():
    import cffi

    ffi = cffi.FFI()  # an in-line FFI of wgpu-py's header, as wgpu-py's own import makes
    ffi.cdef(wgpu_ffi._header())
    assert cffi_types.resolve_all(ffi) > 50
    # A pointer to a struct, an array of handles, a plain struct and a callback signature.
    for cdecl in ("WGPURenderPassDescriptor *", "WGPUBindGroupLayout[]", "WGPUColor",
                  "void(WGPUMapAsyncStatus, WGPUStringView, void *, void *)"):
        primed = ffi._parsed_types[cdecl]
        del ffi._parsed_types[cdecl]
        with ffi._lock:
            lazy = ffi._typeof_locked(cdecl)  # cffi's own path: a pycparser run of its own
        assert lazy[0] is primed[0] and lazy[1] == primed[1], cdecl
