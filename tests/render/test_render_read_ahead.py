"""The read-ahead of ``render(...).read()`` loops (render/read_ahead.py): once a frame's output was read, the next
frames carry the copy in their own submission and ``Texture.read()`` takes it. The pixels are always the frame's:
checked against a fresh copy of the texture (``read_texture``) bit for bit, through a moving camera, a frame left
unread, a ``render_async``, a raw-texture target and a second renderer drawing into the same texture, an upload,
and a loop that stops reading."""

import numpy as np
import pytest

import benzin.gpu.texture as texture_module
from benzin.gpu.readback import read_texture

pytestmark = pytest.mark.gpu


@pytest.fixture
def counted(monkeypatch):
    """Counts the reads ``Texture.read`` makes itself (a separate copy and submit)."""
    calls = []

    def spy(device, tex, layer=0, mip=0):
        calls.append(1)
        return read_texture(device, tex, layer, mip)

    monkeypatch.setattr(texture_module, "read_texture", spy)
    return calls


def _scene(ref):
    from benzin.scene import uv_sphere

    world = ref.world_of((uv_sphere(0.5, 12, 24), ref.material()))
    r = ref.renderer((32, 24), keep_gbuffer=False, ambient=0.3)
    r.settings.sun.intensity = 4.0  # (lit from one side: the orbiting views differ)
    return world, r


def _fresh(tex):
    return read_texture(tex.device, tex.wgpu)


def test_read_loop_takes_the_frames_own_copy(ref, counted):
    world, r = _scene(ref)
    images = []
    for i in range(6):
        cam = ref.camera((np.sin(i) * 3.0, 0.5, np.cos(i) * 3.0), (0.0, 0.0, 0.0), aspect=32 / 24)
        out = r.render(world, cam)
        img = out.read()
        assert np.array_equal(img, _fresh(out)), i
        images.append(img)
    assert len(counted) == 1  # the first frame's read; the other five came with their frames
    assert not np.array_equal(images[0], images[3])  # (the views differ: a stale copy would show)
    r.close()


def test_unread_frames_async_frames_and_uploads_never_leave_stale_pixels(ref, counted):
    world, r = _scene(ref)
    cams = [ref.camera((x, 0.3, 3.0), (0.0, 0.0, 0.0), aspect=32 / 24) for x in (-1.5, 0.0, 1.5, 0.7)]
    r.render(world, cams[0]).read()
    out = r.render(world, cams[1])  # predicted: carries a copy
    assert out.pending_read is not None
    out = r.render(world, cams[2])  # redrawn before that copy was taken: dropped; not predicted (frame 2 unread)
    assert out.pending_read is None and np.array_equal(out.read(), _fresh(out)) and len(counted) == 2
    out = r.render(world, cams[3])  # read again since the last frame: predicted
    assert out.pending_read is not None
    r.render_async(world, cams[0]).result()  # draws into the same offscreen texture: the copy is stale
    assert np.array_equal(out.read(), _fresh(out)) and len(counted) == 3  # (a read of its own)
    out = r.render(world, cams[1])
    assert out.pending_read is not None
    assert np.array_equal(out.read(), _fresh(out)) and len(counted) == 3  # taken: no read of its own
    # a later frame drawing into the same texture through its raw GPUTexture, or from another renderer: the copy
    # no longer stands for it, read() copies afresh
    out = r.render(world, cams[2])
    assert out.pending_read is not None
    r.render(world, cams[0], target=out.wgpu)
    assert np.array_equal(out.read(), _fresh(out)) and len(counted) == 4
    other = ref.renderer((32, 24), keep_gbuffer=False, ambient=0.9)
    out = r.render(world, cams[1])
    assert out.pending_read is not None
    other.render(world, cams[3], target=out.wgpu)
    assert np.array_equal(out.read(), _fresh(out)) and len(counted) == 5
    other.close()
    # a loop that stops reading stops copying after one frame
    out = r.render(world, cams[2])
    assert out.pending_read is not None
    for cam in cams:
        out = r.render(world, cam)
        assert out.pending_read is None
    r.close()


def test_an_upload_drops_a_pending_copy(ref):
    """A texture written by an upload after the frame that copied it reads the upload."""
    from benzin.gpu.device import default_device
    from benzin.gpu.texture import COPY_DST, COPY_SRC, SAMPLED, Texture

    tex = Texture(default_device(), 4, 4, "rgba8unorm", SAMPLED | COPY_DST | COPY_SRC)
    tex.pending_read = lambda: np.full((4, 4, 4), 7, np.uint8)  # what a frame's copy would hand over
    tex.upload(np.full((4, 4, 4), 200, np.uint8))
    assert tex.pending_read is None and (tex.read() == 200).all()
    tex.pending_read = lambda: np.full((4, 4, 4), 7, np.uint8)
    assert (tex.read(0, 0) == 7).all() and tex.pending_read is None and (tex.read() == 200).all()
    tex.destroy()
