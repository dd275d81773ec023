"""Which lighting variant an adapter gets by default ("auto"), decided by benchmarks.

Measured with ``benchmarks/lighting_modes.py`` (scene C; numbers in docs/benchmarks.md):
- NVIDIA H100 (Vulkan, 1920x1080, GPU timestamps): compute 1.81 / 1.82 / 2.42 / 3.71 / 12.7 ms against
  fragment 2.92 / 3.56 / 31.2 / 125 / 1021 ms for 0 / 6 / 192 / 1,000 / 10,000 lights: only 2 of its
  66 TPCs run pixel shaders, so the fullscreen-triangle loop is up to 80x slower.
- Mesa llvmpipe (lavapipe, 2 CPU cores, default scene, 192 lights, GPU timestamps): equal at 320x180
  (125.8 vs 125.9 ms), compute ahead at 960x540 (798 vs 990 ms). (A first, noisier run of
  benchmarks/lighting_modes.py at 320x180 with 12 frames had put fragment ahead; a longer run did not.)
Adapters not measured default to compute, which is never far behind where raster hardware is plentiful
and far ahead where it is not.
"""

from __future__ import annotations

def adapter_key(device) -> str:
    """"vendor device-name", lower case: what the MEASURED tables' substrings are matched against."""
    return f"{device.info.get('vendor', '')} {device.name}".lower()


# (substring of "vendor device-name", mode) — first match wins.
MEASURED = (
    ("nvidia", "compute"),
    ("llvmpipe", "compute"),
)


def default_lighting_mode(device) -> str:
    name = adapter_key(device)
    for key, mode in MEASURED:
        if key in name:
            return mode
    return "compute"


def default_geometry_mode(device) -> str:
    """The G-buffer path: visibility buffer where measured faster, raster G-buffer elsewhere.

    H100 (1080p, scene A): G-buffer stage 1.65 ms raster vs 0.92 + 0.06 ms visibility + resolve.
    lavapipe (960x540, default scene): 93 ms raster vs 29 + 189 ms (the resolve's per-pixel ray
    work is slow on a CPU), so raster stays.
    Geometry "compute" (benchmarks: ``benzin bench --scene geometry``, docs/benchmarks.md): on lavapipe
    (2 cores, shared; whole frames, since lavapipe bills a render pass partly to the next pass) the
    compute path beats raster on scene A (84 vs 131 ms at 160x90, 108 vs 192 ms at 320x180) and small
    instances, and loses from about 1M triangles (scene B: 2440 vs 1770 ms), so raster stays there; an
    adapter gets "compute" only where its numbers show it faster (the H100's are pending).
    Geometry "forward" (passes/forward.py: the opaque batches shaded in one pass, no G-buffer; frames that
    read a G-buffer fall back to raster, forward_mode.py): on llvmpipe every target write and read is a memory
    pass of its own, so forward saves the G-buffer's four target writes and the lighting pass's reads. The
    orbit job (``benzin bench --scene orbit``, DamagedHelmet, sun + ambient, read back each frame; lavapipe,
    2 shared cores, load 5.5-6.2, CPU ms per frame, 3 fresh processes interleaved, medians,
    docs/benchmarks.md fourth round): 256x256 raster 52.8 -> forward 46.2, 640x360 96.5 -> 76.2 (pygfx 49.7,
    105.9). With punctual lights forward loses: every overdrawn fragment walks
    its clusters' lights (the default scene at 320x180, same process, CPU ms per frame: 0 lights raster 93.2
    vs forward 92.4, 16 lights 192.9 vs 242.6, 192 lights 799 vs 1064), so "auto" runs forward for frames
    without punctual lights, and for frames with at most 16 lights in the uniform window
    (clusters.resolve_light_loop: a fragment shades every light from a uniform array, no cluster walk;
    forward_mode.AUTO_WINDOW_LIGHTS): scene A at 256x256, the
    light window on both paths, same process, wall / CPU ms a frame, 2 rounds: 1 light raster 40.2, 39.4 / 53.7,
    55.6 against forward 21.3, 28.8 / 32.8, 43.6; 6 lights 42.4, 42.4 / 58.9, 57.4 against 28.1, 31.3 / 45.3, 50.5;
    16 lights 50.9, 49.4 / 70.2, 67.1 against 39.5, 37.9 / 68.9, 64.9; the default scene, 6 lights, 256x256
    47.1, 47.4 against 46.4, 45.3 ms and 640x360 84.2, 88.0 against 73.9, 75.8 (docs/benchmarks.md, CPU adapters,
    ninth round; forward_mode.resolve_geometry). With more lights in the window the deferred path wins, most on
    the default scene's sub-pixel triangles, each a forward fragment block of its own (256x256, wall ms, 2 rounds,
    forward against raster): 16 lights 58.3, 52.7 against 45.7, 40.1; 32: 72.5, 73.2 / 51.3, 56.7; 64: 104.0,
    102.6 / 70.7, 69.6; 192: 270.1, 276.1 / 157.2, 154.1 (scene A, whose BoomBox has large triangles, kept forward
    ahead at 16). GL llvmpipe (orbit, 2 runs): 256x256
    55.3 / 53.4 -> 47.2 / 49.4, 640x360 102.8 / 96.3 -> 80.9 / 68.6. GPUs keep their G-buffer paths: their
    raster units are few and forward shades every overdrawn fragment (the H100's numbers are pending).
    """
    name = adapter_key(device)
    for key, mode in GEOMETRY_MEASURED:
        if key in name:
            return mode
    return "raster"


GEOMETRY_MEASURED = (("nvidia", "visibility"), ("llvmpipe", "forward"))


def default_mip_filter(device) -> str:
    """The material textures' filter between mips: trilinear, except where measured too slow for it.

    lavapipe (llvmpipe 15, 2 shared cores, load ~11; the orbit job of ``benzin bench --scene orbit``,
    DamagedHelmet 256x256, GPU timestamps, 2 interleaved runs each): gbuffer 306 / 303 ms with the nearest
    mip against 509 / 423 ms trilinear (1.5x; per-pixel trilinear reads two mips); CPU ms per frame, the
    load-robust figure, 134.0 / 134.7 -> 101.9 / 101.6. Error against a 4x4 supersampled trilinear
    reference (benchmarks/mip_filter_error.py, 128x128, 3 views, sRGB in 1/255): RMSE 15.80 trilinear vs
    16.02 nearest mip, p99 68.2 vs 68.8 (1 spp edge and specular aliasing dominate both). GPUs keep
    trilinear (texture units filter for free there).
    """
    name = adapter_key(device)
    for key, mode in MIP_FILTER_MEASURED:
        if key in name:
            return mode
    return "linear"


MIP_FILTER_MEASURED = (("llvmpipe", "nearest"),)


def default_texture_pins(device) -> bool:
    """Whether scene shaders compile each core material sample against the one pool its textures live in
    (gpu/texture_pins.py; the image is the same, only the switch cases that cannot be taken are left out).

    lavapipe (llvmpipe 15, 2 shared cores, load 3-4; the orbit job of ``benzin bench --scene orbit``,
    DamagedHelmet, whose textures are in two pools, sRGB and linear): llvmpipe runs every case of the pool
    switch for every pixel, so five samples cost ten filters. CPU ms per frame, 3 interleaved fresh processes:
    256x256 unpinned (main) 100.9 / 72.9 / 81.9 -> pinned 63.2 / 60.3 / 66.1; 640x360 144.6 / 138.7 / 152.7 ->
    149.0 / 110.3 / 123.0 (pygfx 67.3 and 139.9 medians). Same-process A/B at 256²: 99.6 / 95.1 unpinned vs
    72.5 / 81.5. Error: none (8-bit images equal bit for bit; docs/benchmarks.md, third round). GPUs take one
    case of a uniform switch, so nothing is pinned there until measured (each change of a slot's pools would
    only recompile pipelines).
    Pinned sites of a material-window draw without sampler state also take implicit derivatives (IMPLICIT_LOD,
    passes/batch_material.py): the orbit job at 256², 3 interleaved rounds, CPU ms per frame 40.5 -> 36.5
    (frames/s 23.2 -> 29.0; pygfx 83.9 ms, 12.6), 640x360 60.6 -> 56.8; error against the 4x4 supersampled
    trilinear reference (benchmarks/mip_filter_error.py, 256², 4 views, sRGB /255): RMSE 11.442 from the given
    gradients, 11.436 implicit (nearest mip; trilinear 11.230 / 11.229), p99 55.25 both.
    """
    name = adapter_key(device)
    return any(key in name for key in PIN_MEASURED)


PIN_MEASURED = ("llvmpipe",)


def default_vertex_fetch(device) -> bool:
    """Whether the G-buffer, forward and shadow passes take their vertices as vertex buffers
    (render/vertex_fetch.py) instead of pulling them from the pool in the shader.

    lavapipe (llvmpipe 15, 2 shared cores; the orbit job, DamagedHelmet 15k triangles, 256x256, fresh processes,
    CPU ms per frame, medians of 3): with every triangle clipped away in the vertex shader the frame still cost
    13.6 ms, 7.0 without the pool and draw-record loads (4.3 of them the draw record, read per vertex lane).
    Whole frames with the forward view direction change beside it (docs/benchmarks.md, CPU adapters, fifth
    round): 256x256 46.2 -> 37.6, 640x360 73.0 -> 65.2 (pygfx 46.5, 101.8); GL llvmpipe 45.7 -> 38.6 and
    78.1 -> 68.2; the default scene's gbuffer pass at 320x180 91-120 -> 34-35 ms. The shadow pass too (the orbit
    job with the sun's shadows, 256x256, 3 runs): shadow 29 -> 17.5 ms, 119.6 -> 106 CPU ms per frame, 74.9 ->
    63 ms wall. Same image bit for bit.
    GPUs keep pulling until measured.
    """
    name = adapter_key(device)
    return any(key in name for key in FETCH_MEASURED)


FETCH_MEASURED = ("llvmpipe",)


def default_compute_tonemap(device) -> bool:
    """Whether an offscreen frame of compute lighting tonemaps into its output in compute (an rgba8unorm storage
    texture, sRGB encoded by hand) rather than in a fullscreen fragment pass (into rgba8unorm-srgb, which
    encodes). (With FXAA the tonemap into FXAA's transient input stays compute: not measured.)

    H100: a fullscreen fragment pass alone costs 0.59 ms (2 of its 66 TPCs run pixel work), so compute.
    lavapipe (llvmpipe 15, 2 cores, quiet; the orbit job, 3 interleaved fresh processes each, CPU ms per frame
    and wall frames/s, medians): 640x360 compute 66.8 -> fragment 63.8 ms (26.5 -> 28.4 frames/s), 256x256
    39.4 -> 38.8 ms (41.4 -> 44.4 frames/s): llvmpipe's sRGB store is cheaper than three pow() a pixel, and its
    fullscreen raster costs nothing special. GL llvmpipe, 640x360: 67.6 -> 65.0 ms (25.3 -> 27.2 frames/s).
    The 8-bit images differ only by the two encodes' rounding (1 level in 3.9 % of DamagedHelmet's pixels).
    """
    name = adapter_key(device)
    return not any(key in name for key in FRAGMENT_TONEMAP_MEASURED)


FRAGMENT_TONEMAP_MEASURED = ("llvmpipe",)
