"""KHR_lights_punctual lights and glTF cameras -> model.Light / model.CameraDef."""

from __future__ import annotations

import math
import warnings

from ..limits import FLOAT32_MAX, MAX_ASPECT, MAX_COORDINATE, MIN_ASPECT, MIN_FOV, MIN_ZNEAR
from ..model import CameraDef, Light
from .document import Document


def parse_lights(doc: Document) -> list:
    ext = doc.extensions(doc.gltf, "").get("KHR_lights_punctual")
    if not isinstance(ext, dict):
        return []
    base = "/extensions/KHR_lights_punctual"
    lights = doc.get(ext, "lights", base, "list", [])
    out = []
    for i, li in enumerate(lights):
        w = f"{base}/lights/{i}"
        if not isinstance(li, dict):
            doc.fail(w, "expected an object")
        typ = doc.get(li, "type", w, "str")
        if typ not in ("directional", "point", "spot"):
            doc.fail(w + "/type", f"unknown light type {typ!r}")
        color = doc.numbers(li, "color", w, 3, (1.0, 1.0, 1.0))
        light = Light(
            type=typ,
            color=tuple(doc.clamped(c, 0.0, 1.0, f"{w}/color/{k}") for k, c in enumerate(color)),
            intensity=doc.clamped(float(doc.get(li, "intensity", w, "num", 1.0)), 0.0, FLOAT32_MAX, w + "/intensity"),
            range=doc.get(li, "range", w, "num", None),
            name=doc.get(li, "name", w, "str", ""),
        )
        if light.range is not None and light.range <= 0:
            doc.fail(w + "/range", "range must be > 0")
        if typ == "spot":
            spot = doc.get(li, "spot", w, "dict", {})
            light.inner_cone_angle = float(doc.get(spot, "innerConeAngle", w + "/spot", "num", 0.0))
            light.outer_cone_angle = float(doc.get(spot, "outerConeAngle", w + "/spot", "num", math.pi / 4))
            if not (0 <= light.inner_cone_angle < light.outer_cone_angle <= math.pi / 2 + 1e-9):
                doc.fail(w + "/spot", "need 0 <= innerConeAngle < outerConeAngle <= pi/2")
        out.append(light)
    return out


def parse_cameras(doc: Document) -> list:
    """model.CameraDef per /cameras entry; one with unusable values is None (ignored, one warning:
    the validator only reports it, and the rest of the file renders without that camera)."""
    out = []
    for i, cam in enumerate(doc.array("cameras")):
        w = f"/cameras/{i}"
        typ = doc.get(cam, "type", w, "str")
        name = doc.get(cam, "name", w, "str", "")
        if typ == "perspective":
            p = doc.get(cam, "perspective", w, "dict")
            pw = w + "/perspective"
            c = CameraDef(type=typ, name=name, yfov=float(doc.get(p, "yfov", pw, "num")),
                          aspect=doc.get(p, "aspectRatio", pw, "num", None),
                          znear=float(doc.get(p, "znear", pw, "num")), zfar=doc.get(p, "zfar", pw, "num", None))
            if c.aspect is not None and not (MIN_ASPECT <= c.aspect <= MAX_ASPECT):
                warnings.warn(f"{doc.path}: {pw}/aspectRatio = {c.aspect:g} is not a positive aspect; "
                              "the viewport's is used", stacklevel=3)
                c.aspect = None
            problem = None
            if not (MIN_FOV <= c.yfov <= math.pi - MIN_FOV):
                problem = f"yfov {c.yfov:g} is not inside (0, pi)"
            elif not (MIN_ZNEAR <= c.znear <= MAX_COORDINATE) or (
                    c.zfar is not None and not c.znear < c.zfar <= MAX_COORDINATE):
                problem = f"znear {c.znear:g} / zfar {c.zfar} are not 0 < znear < zfar"
        elif typ == "orthographic":
            o = doc.get(cam, "orthographic", w, "dict")
            ow = w + "/orthographic"
            c = CameraDef(type=typ, name=name, xmag=float(doc.get(o, "xmag", ow, "num")),
                          ymag=float(doc.get(o, "ymag", ow, "num")),
                          znear=float(doc.get(o, "znear", ow, "num")), zfar=float(doc.get(o, "zfar", ow, "num")))
            problem = None
            if abs(c.xmag) < 1e-30 or abs(c.ymag) < 1e-30 or c.znear < 0 or not c.znear < c.zfar <= MAX_COORDINATE:
                problem = (f"needs xmag, ymag != 0 and 0 <= znear < zfar "
                           f"(xmag={c.xmag:g} ymag={c.ymag:g} znear={c.znear:g} zfar={c.zfar:g})")
        else:
            doc.fail(w + "/type", f"unknown camera type {typ!r}")
        if problem:
            warnings.warn(f"{doc.path}: {w}: {problem}; camera ignored", stacklevel=3)
            c = None
        out.append(c)
    return out
