"""The compiled plan of a frame: ``frame_imports`` names every object the frame binds from outside the
graph; ``plan_for`` builds and compiles the graph for the frame's ``FrameFeatures`` (``Renderer.frame_features``)
when they changed, else rebinds the imports in the plan it has (``Renderer._frame`` calls them in that order)."""

from __future__ import annotations

from ..gpu.buffer import Buffer
from .brdf_lut import brdf_lut_texture
from .environment.sheen_cube import sheen_cube
from .frame_graph import (BRDF_LUT, ENV_CUBE, ENV_SHEEN, ENV_SPECULAR, LIGHTS, OUTPUT, SHADOW_IMPORTS, SPOTS,
                          VERTICES, build_frame_graph)
from .graph import RenderGraph
from .passes.deform import DEFORM_INPUTS


def frame_imports(renderer, env, out_obj, features=None):
    """name -> object of everything this frame may bind from outside the graph (unused ones cost nothing)."""
    objs = {OUTPUT: out_obj}
    if features is not None and features.needs_lut:
        objs[BRDF_LUT] = brdf_lut_texture(renderer.device)
    if renderer.lights.buffer is not None:
        objs[LIGHTS], objs[SPOTS] = renderer.lights.buffer, renderer.lights.spots
    if env is not None:
        objs[ENV_CUBE], objs[ENV_SPECULAR] = env.cube, env.specular
        if features is not None and features.sheen_env:
            objs[ENV_SHEEN] = sheen_cube(env).texture
    if renderer.scene.deformer.active:
        objs[VERTICES] = renderer.scene.geometry.vertices
        deform = renderer.scene.deformer.buffers()
        objs.update({name: deform[slot] for slot, name in DEFORM_INPUTS.items()})
    if renderer.shadows.features is not None:
        objs.update(zip(SHADOW_IMPORTS, (renderer.shadows.info, renderer.shadows.views)))
    return objs


def plan_for(renderer, features, imports, out_format):
    """Make ``renderer.plan`` the plan for ``features``: the one it has with ``imports`` rebound, or a new
    graph of them compiled (its passes in ``renderer.passes``)."""
    if features == renderer.features:
        for name, obj in imports.items():
            if name in renderer.plan.resources:
                renderer.plan.rebind(name, obj)
        return
    g = RenderGraph()
    for name, obj in imports.items():
        if name == OUTPUT:
            g.import_texture(name, obj, format=out_format, size=renderer.size)
        elif isinstance(obj, Buffer):
            g.import_buffer(name, obj, read_only=name != VERTICES)  # the deformation pass writes the pool
        else:
            g.import_texture(name, obj)
    renderer.passes = build_frame_graph(g, features)
    renderer.plan = g.compile(renderer.device, screen_size=features.size, pool=renderer.pool)
    renderer.features = features
