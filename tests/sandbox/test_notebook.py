"""The Jupyter view (sandbox/notebook.py) on rendercanvas' notebook canvas, driven without a kernel:
the widget's resize and pointer events are fed in as jupyter_rfb would send them."""

import numpy as np
import pytest

pytest.importorskip("jupyter_rfb", reason="the notebook view needs the notebook extra (jupyter_rfb)")


def _event(kind, x, y, **kw):
    return {"event_type": kind, "x": x, "y": y, "button": 1, "buttons": (1,), "modifiers": (), **kw}


@pytest.mark.gpu
def test_the_view_draws_and_orbits():
    import trimesh

    from benzin.render.settings import RenderSettings
    from benzin.sandbox.notebook import view

    v = view(trimesh.creation.box(), size=(48, 32), settings=RenderSettings(cube_size=32))
    v.canvas.handle_event({"event_type": "resize", "width": 48, "height": 32, "pixel_ratio": 1.0})
    v.canvas.get_frame()
    first = v.frame()
    assert first.shape == (32, 48, 4) and first[..., :3].mean() > 40  # lit by the default preset
    for e in (_event("pointer_down", 10, 10), _event("pointer_move", 40, 12), _event("pointer_up", 40, 12)):
        v.canvas.handle_event(e)
    v.canvas.get_frame()
    turned = v.frame()
    assert np.abs(turned.astype(int) - first).mean() > 2  # the drag turned the camera
    v.canvas.handle_event({"event_type": "wheel", "x": 20, "y": 20, "dx": 0.0, "dy": 3.0, "buttons": (),
                           "modifiers": ()})
    v.canvas.get_frame()
    assert v.orbit.distance > 0 and not np.array_equal(v.frame(), turned)


def test_without_jupyter_rfb_the_view_is_one_clear_error(monkeypatch):
    import sys

    from benzin.errors import ConfigError
    from benzin.sandbox.notebook import view

    monkeypatch.setitem(sys.modules, "rendercanvas.jupyter", None)
    with pytest.raises(ConfigError, match=r"pip install 'benzin\[notebook\]'"):
        view("any.glb")
