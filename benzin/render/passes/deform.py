"""Skinning and morphing in compute: deformed vertices written into the geometry pool before any geometry pass.

The pass runs first in the frame. It writes each deformed draw's copy of its primitive (the
pool's deformed region, laid out by ``extraction/deform.py``); the G-buffer, visibility,
transparent (and any later shadow or compute-raster) passes then read those vertices through the
scene group like any other, so none of them changes. It dispatches one thread per vertex of the jobs
whose pose moved this frame (``Deformer.threads``; none: nothing is recorded). Its inputs are imported
graph resources (``DEFORM_INPUTS``), so ``describe()`` lists them; its output is the pool itself,
which the graph does not see the geometry passes read, so the pass is a side effect (never culled).
"""

from __future__ import annotations

from ...gpu.pipelines import ComputePipelineConfig
from ..bindings import DEFORM_GROUP, DEFORM_LAYOUT
from ..extraction.deform import dispatch_size

# DEFORM_GROUP slot -> the name the renderer imports its buffer under
DEFORM_INPUTS = {"deform_jobs": "deform.jobs", "deform_dirty": "deform.dirty",
                 "deform_influences": "deform.influences", "deform_deltas": "deform.deltas",
                 "deform_pose": "deform.pose"}


class DeformPass:
    """Rest vertices of the pool -> their deformed copies in ``vertices`` (the pool's buffer)."""

    name = "deform"

    def __init__(self, vertices: str, inputs: dict = DEFORM_INPUTS):
        self.vertices = vertices
        self.inputs = dict(inputs)

    def add_to(self, graph):
        graph.add_pass(self.name, self.setup, self.execute, kind="compute", prepare=self.prepare)
        return self

    def setup(self, b):
        for name in self.inputs.values():
            b.read(name, "storage-buffer")
        b.write(self.vertices, "storage")
        b.side_effect()  # the geometry passes read the pool through the scene group, outside the graph
        b.shader("deform.wgsl", {})

    def prepare(self, ctx, _):
        dev = ctx.device
        pipe = dev.pipelines.get(ComputePipelineConfig("deform.wgsl", "main", (), DEFORM_LAYOUT.groups(),
                                                       label="deform"))
        res = {"vertices": ctx.buffer(self.vertices), **{s: ctx.buffer(n) for s, n in self.inputs.items()}}
        return pipe, DEFORM_GROUP.bind(dev, res, label="deform")

    def execute(self, ctx, prepared):
        threads = ctx.extra.scene.deformer.threads
        if not threads:
            return
        pipe, group = prepared
        x, y = dispatch_size(threads)
        cp = ctx.begin_compute_pass()
        cp.set_pipeline(pipe)
        cp.set_bind_group(0, group)
        cp.dispatch_workgroups(x, y, 1)
        cp.end()
