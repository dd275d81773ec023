"""Frames read back to numpy without stalls: the names a frame can give and the ``render_many`` loop.

``Renderer.render_async(world, camera, outputs)`` draws a frame and records the copies of the
requested textures into the frame's own command encoder (``gpu.readback.ReadbackRing``); the
returned ``FrameReadback`` gives the arrays on ``result()``. ``Renderer.render_many(world, cameras,
outputs, in_flight)`` keeps ``in_flight`` frames on the GPU while the caller consumes the oldest, in
order. Output names:

- ``"color"``: the display image (the offscreen output, RGBA8, sRGB-encoded);
- ``"hdr"``: the linear HDR image (the target's ``hdr_format``; float32 arrays), which the frame then keeps;
- ``"depth"`` and any other G-buffer name (``"gb.albedo"``, ``"gb.normal"``, ...): the G-buffer as
  stored (depth is reversed-Z NDC depth, 1 at the near plane); asking for one turns on
  ``keep_gbuffer`` (the G-buffer is then never aliased, so it is intact after the frame);
- any other resource of the frame's plan by its graph name (what output passes add).
"""

from __future__ import annotations

from ..errors import ConfigError, GpuError
from ..gpu.formats import is_depth
from ..gpu.readback import ReadbackRing
from .frame_graph import HDR, OUTPUT

COLOR = "color"


def plan_names(names, keep_gbuffer_names=("depth",)) -> tuple:
    """(graph names, needs HDR, needs the G-buffer kept) for the requested output names."""
    if isinstance(names, str):
        names = (names,)
    names = tuple(names)
    if not names:
        raise ConfigError("outputs: give at least one of 'color', 'hdr', 'depth' or a graph resource name")
    graph = tuple(OUTPUT if n == COLOR else n for n in names)
    gbuffer = any(n in keep_gbuffer_names or n.startswith("gb.") for n in names)
    return names, graph, HDR in graph, gbuffer


def textures(plan, names, graph_names) -> dict:
    """{output name: texture} from the compiled plan; a name it lacks is a ConfigError listing the choices."""
    out = {}
    for name, g in zip(names, graph_names):
        info = plan.resources.get(g)
        if info is None or info.kind != "texture":
            have = sorted([COLOR] + [n for n, r in plan.resources.items() if r.kind == "texture" and n != OUTPUT])
            raise ConfigError(f"output {name!r} is not a texture of this frame; choose from {', '.join(have)}")
        tex = plan.texture(g)
        if is_depth(tex.format) and tex.device.backend.lower() in ("gl", "opengl"):
            # wgpu's GL backend lacks the DEPTH_TEXTURE_AND_BUFFER_COPIES downlevel flag: no copy to fail later
            raise GpuError(f"output {name!r}: a depth texture cannot be read back on the GL backend "
                           "(no depth-to-buffer copies); use Vulkan, or an output pass that writes it as color")
        out[name] = tex
    return out


def ring(renderer) -> ReadbackRing:
    """The renderer's read-back ring (``readback_depth`` staging buffers), made on first use (render_async,
    render_many, the read-ahead of render().read() loops)."""
    if renderer.readback is None:
        renderer.readback = ReadbackRing(renderer.device, renderer.readback_depth, "frame readback")
    return renderer.readback


class FrameReadback:
    """A frame whose outputs are on their way to the CPU: ``result()`` -> {name: array}, ``ready()``."""

    __slots__ = ("ticket", "frame_index")

    def __init__(self, ticket, frame_index: int):
        self.ticket, self.frame_index = ticket, frame_index

    def ready(self) -> bool:
        return self.ticket.ready()

    def result(self) -> dict:
        return self.ticket.result()


def render_many(renderer, world, cameras, outputs=(COLOR,), in_flight: int = 3):
    """Yield ``{name: array}`` per camera, in order, with up to ``in_flight`` frames on the GPU.

    ``cameras`` may be any iterable (a generator may change the world between frames: frames already
    submitted keep what they were drawn with).
    """
    if in_flight < 1:
        raise ConfigError(f"in_flight must be >= 1, got {in_flight}")
    pending = []
    for cam in cameras:
        pending.append(renderer.render_async(world, cam, outputs))
        if len(pending) >= in_flight:
            yield pending.pop(0).result()
    while pending:
        yield pending.pop(0).result()
