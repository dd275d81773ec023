"""A still frame repacks and uploads no shadow record (issue #13): the shadow system's buffers are
written only when what they are made of changes (the camera, a light, a shadow setting), and then
only the buffers whose bytes changed. Counted with a spy on ``Buffer.write`` (labels and bytes)."""

from __future__ import annotations

import numpy as np
import pytest

from benzin.bench import shadow_scenes as S
from benzin.bench.callcount import count_calls
from benzin.gpu.buffer import Buffer
from benzin.render.api.setup_file import rotation_towards
from benzin.scene import PointLight, SpotLight, Transform, World, quad, uv_sphere

pytestmark = pytest.mark.gpu


def scene():
    w = World()
    S.add(w, quad(8.0, plane="xz"), S.grey())
    S.add(w, uv_sphere(0.4, 16, 32), S.grey(), (0.0, 0.8, 0.0))
    w.create_entity(Transform(translation=np.array([0.5, 2.0, 0.3])), PointLight(intensity=5.0, shadow=True))
    spot = w.create_entity(Transform(translation=np.array([-1.0, 3.0, 0.0]), rotation=rotation_towards((0, -1, 0))),
                           SpotLight(intensity=40.0, range=8.0, outer_cone_angle=0.5, shadow=True))
    return w, spot


def writes(monkeypatch, render) -> dict:
    """label -> bytes written by ``render()``."""
    out = {}
    plain = Buffer.write

    def spy(self, array, offset=0):
        out[self.label] = out.get(self.label, 0) + np.asarray(array).nbytes
        return plain(self, array, offset)

    monkeypatch.setattr(Buffer, "write", spy)
    try:
        render()
    finally:
        monkeypatch.setattr(Buffer, "write", plain)
    return out


def shadow_writes(w: dict) -> dict:
    return {k: v for k, v in w.items() if k.startswith("shadow") or k in ("lights", "spots")}


@pytest.mark.parametrize("sun", [0.0, 2.0])
def test_a_still_frame_writes_no_shadow_buffer(ref, monkeypatch, sun):
    w, spot = scene()
    r = ref.renderer((48, 48))
    r.settings.sun.intensity = sun
    cam = ref.camera((0, 3, 4), (0, 0, 0))
    for _ in range(3):
        r.render(w, cam)
    assert r.features.shadows is not None and len(r.shadows.local_lights) == 2
    assert (r.shadows.cascades == 0) == (sun == 0)
    before = r.shadows.summary()
    assert shadow_writes(writes(monkeypatch, lambda: r.render(w, cam))) == {}  # (before: all four, every frame)
    assert r.shadows.summary() == before
    # ... and nothing is planned again: no cascade fit, no light choice, no culling, no packing
    calls = count_calls(lambda: r.render(w, cam)).by_function
    planned = {name for (f, name) in calls if f in ("cascades.py", "local.py", "culling.py", "atlas.py")
               or (f == "system.py" and name not in ("update", "_inputs_key", "_sun"))}
    assert not planned, planned  # (measured: 4,524 -> 1,705 Python calls a still frame, sun and a point light)

    # A shadow setting: the ShadowInfo record only (the views, their tiles and casters stay).
    r.settings.shadow.bias = 0.75
    assert set(shadow_writes(writes(monkeypatch, lambda: r.render(w, cam)))) == {"shadow info"}

    # The camera moves: the camera-relative views (and with a sun its view-space direction and the
    # cascades); without a sun the tiles, casters and ShadowInfo stay.
    cam2 = ref.camera((0.5, 3, 4), (0, 0, 0))
    moved = set(shadow_writes(writes(monkeypatch, lambda: r.render(w, cam2))))
    assert moved == {"shadow views"} if sun == 0 else {"shadow info", "shadow views"} <= moved
    assert shadow_writes(writes(monkeypatch, lambda: r.render(w, cam2))) == {}

    # A light moves: its record, its views and its tile's casters.
    w.component_for_entity(spot, Transform).translation = np.array([-1.5, 3.0, 0.0])
    moved = shadow_writes(writes(monkeypatch, lambda: r.render(w, cam2)))
    assert "lights" in moved and "shadow views" in moved and "shadow views (render)" in moved
    assert shadow_writes(writes(monkeypatch, lambda: r.render(w, cam2))) == {}


def test_an_upload_that_keeps_shadow_words_still_clears_the_old_assignment():
    """A light shadowed last frame and not now must get NO_SHADOW back even when the frame's upload did not
    rewrite its record (the GPU position split and a clean entity segment keep the shadow words): otherwise
    it samples an atlas tile that another light owns. CPU only: the light buffer is a recorder."""
    from types import SimpleNamespace

    from benzin.render.gpu_structs import LIGHT, NO_SHADOW
    from benzin.render.shadows.system import SHADOW, ShadowSystem

    writes = {}
    buffer = SimpleNamespace(write=lambda data, offset: writes.__setitem__(offset, int(data[0])))
    lights = SimpleNamespace(buffer=buffer, version=1, count=8)
    system = ShadowSystem(device=None)
    system._patch_lights(lights, {3: 0, 5: 6})
    assert writes == {3 * LIGHT.size + SHADOW * 4: 0, 5 * LIGHT.size + SHADOW * 4: 6}
    writes.clear()
    lights.version = 2  # an upload happened; light 3 is no longer shadowed, light 5 keeps its views
    system._patch_lights(lights, {5: 6})
    assert writes[3 * LIGHT.size + SHADOW * 4] == NO_SHADOW
    assert writes[5 * LIGHT.size + SHADOW * 4] == 6
    writes.clear()
    lights.count = 4  # fewer lights: light 5's record is past the buffer's end and is never written
    lights.version = 3
    system._patch_lights(lights, {1: 2})
    assert writes == {1 * LIGHT.size + SHADOW * 4: 2}
