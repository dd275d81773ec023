"""benzin.gpu.cffi_types: wgpu-py's C type strings resolved in one batch are the very types cffi's own
lazy lookup gives, and a frame needs no type string resolved lazily any more."""

import pytest

from benzin.gpu import cffi_types


def test_batch_resolved_types_are_the_lazily_resolved_ones():
    from wgpu.backends.wgpu_native._ffi import ffi

    cffi_types.prime()
    assert cffi_types.stats["primed"] > 50
    # A pointer to a struct, an array of handles, a plain struct and a callback signature.
    for cdecl in ("WGPURenderPassDescriptor *", "WGPUBindGroupLayout[]", "WGPUColor",
                  "void(WGPUMapAsyncStatus, WGPUStringView, void *, void *)"):
        primed = ffi._parsed_types[cdecl]
        del ffi._parsed_types[cdecl]
        with ffi._lock:
            lazy = ffi._typeof_locked(cdecl)  # cffi's own path: a pycparser run of its own
        assert lazy[0] is primed[0] and lazy[1] == primed[1], cdecl


@pytest.mark.gpu
def test_a_first_frame_resolves_no_type_string_lazily(device):
    from wgpu.backends.wgpu_native._ffi import ffi

    from benzin.render.api.default_scene import default_scene
    from benzin.render.renderer import Renderer

    before = set(ffi._parsed_types)
    world, cam = default_scene(6)
    r = Renderer(device, (32, 24), keep_gbuffer=True)
    r.render(world, cam).read()
    r.close()
    assert set(ffi._parsed_types) - before == set()
