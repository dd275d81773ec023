"""Frames read back through the ring of staging buffers (gpu/readback.py ReadbackRing, Renderer.render_async /
render_many) give exactly what a blocking read of each frame gives, in order, with frames in flight."""

import copy

import numpy as np

from benzin.gpu.readback import read_texture
import pytest

from benzin.errors import ConfigError, GpuError

pytestmark = pytest.mark.gpu


def _scene(ref):
    from benzin.scene import cube, uv_sphere

    world = ref.world_of((cube(0.8), ref.material((0.8, 0.2, 0.1))),
                         (uv_sphere(0.4, 12, 24), ref.material((0.1, 0.7, 0.3))))
    base = ref.camera((0.0, 0.6, 3.0), (0.0, 0.0, 0.0), aspect=37 / 19)
    cams = []
    for i in range(6):  # a camera orbit: every frame differs
        c = copy.deepcopy(base)
        a = 0.35 * i
        c.look_at((3.0 * np.sin(a), 0.6, 3.0 * np.cos(a)), (0.0, 0.0, 0.0))
        cams.append(c)
    return world, cams


def _renderer(keep_gbuffer, depth=3):
    from benzin.render.renderer import Renderer
    from benzin.render.settings import RenderSettings

    return Renderer(None, (37, 19), RenderSettings(tonemap="none", ambient=0.5, cube_size=32), timers=False,
                    keep_gbuffer=keep_gbuffer, readback_depth=depth)  # odd width: padded staging rows


def _gl(r):
    return r.device.backend.lower() in ("gl", "opengl")


def test_render_many_equals_blocking_reads_in_order(ref):
    world, cams = _scene(ref)
    r = _renderer(keep_gbuffer=True)
    gl = _gl(r)  # GL copies no depth texture to a buffer: color alone there (and one clear error for depth)
    expected = []
    for c in cams:
        out = r.render(world, c)  # (read_texture: its own copy, not the read-ahead's ring under test here)
        expected.append((read_texture(out.device, out.wgpu), None if gl else r.plan.texture("depth").read()))
    got = list(r.render_many(world, cams, outputs=("color",) if gl else ("color", "depth")))
    assert len(got) == len(cams)
    for i, ((color, depth), frame) in enumerate(zip(expected, got)):
        assert frame["color"].shape == (19, 37, 4)
        assert np.array_equal(frame["color"], color), f"frame {i}"
        if not gl:
            assert frame["depth"].dtype == np.float32 and np.array_equal(frame["depth"], depth), f"frame {i}"
    assert len({f["color"].tobytes() for f in got}) == len(cams)  # really six different frames
    r.close()


def test_held_tickets_never_block_the_ring_and_read_back_in_any_order(ref):
    world, cams = _scene(ref)
    r = _renderer(keep_gbuffer=False, depth=2)
    expected = [(lambda t: read_texture(t.device, t.wgpu))(r.render(world, c)) for c in cams]
    tickets = [r.render_async(world, c, outputs="color") for c in cams]  # 6 frames through 2 staging buffers
    assert r.readback.depth == 2
    for i in reversed(range(len(cams))):
        assert np.array_equal(tickets[i].result()["color"], expected[i]), f"frame {i}"
    assert all(t.ready() for t in tickets)
    r.close()


def test_depth_alone_turns_on_keep_gbuffer_and_a_wrong_name_is_one_clear_error(ref):
    world, cams = _scene(ref)
    r = _renderer(keep_gbuffer=False)
    if _gl(r):
        with pytest.raises(GpuError, match="'depth': a depth texture cannot be read back on the GL backend"):
            r.render_async(world, cams[0], outputs=["depth"])
        assert r.keep_gbuffer
    else:
        depth = r.render_async(world, cams[0], outputs=["depth"]).result()["depth"]
        assert r.keep_gbuffer and depth.shape == (19, 37)
        assert depth.max() > 0.0 and depth.min() == 0.0  # geometry in front (reversed-Z), the far background at 0
    with pytest.raises(ConfigError, match="not a texture of this frame; choose from .*color.*depth"):
        r.render_async(world, cams[0], outputs=("color", "normals"))
    r.close()
