"""What the light clusters hold: heat maps of lights per pixel (a debug view) and image-wide statistics.

``ClusterHeatPass`` draws the "lights" view (how many lights reach each pixel) or the "clusters" view
(how many candidates its clusters list: what the shading loop tests) straight into the display target,
log scale from blue (1) to red (1024 and more), black for none. ``ClusterStatsPass`` (the benchmark's
lights-per-pixel statistics, ``Renderer(cluster_stats=True)``) sums the same numbers over the image into a
small buffer: ``read_cluster_stats`` turns it into a dict.
"""

from __future__ import annotations

import numpy as np

from ...gpu.pipelines import ComputePipelineConfig, defines_tuple
from ..bindings import CLUSTER_DEBUG_LAYOUT, CLUSTER_STATS_GROUP, GBUFFER_GROUP, LIGHTS_ENV_GROUP
from ..graph import BufferDesc
from .common import GBufferView, dispatch_2d
from .lighting import declare_lights_env, lights_env_resources

STATS = "clusters.stats"
STATS_WORDS = 72


def _defines(gbuffer, clusters) -> dict:
    d = dict(gbuffer.define_dict)
    if clusters is not None:
        d["LIGHTS"] = d["CLUSTERS"] = 1
    return d


class ClusterHeatPass:
    """``gbuffer`` depth + ``clusters`` -> ``target`` (the view comes from Frame.view_mode)."""

    name = "cluster_heat"

    def __init__(self, gbuffer, clusters, target: str, target_format: str):
        def lights(ctx, defines):
            return [LIGHTS_ENV_GROUP.bind(ctx.device, lights_env_resources(ctx, clusters, None), defines,
                                          label="cluster_heat lights")]

        self.view = GBufferView(self.name, "cluster_debug.wgsl", CLUSTER_DEBUG_LAYOUT, gbuffer, target,
                                target_format, _defines(gbuffer, clusters),
                                declare=lambda b: declare_lights_env(b, clusters, None), groups=lights)
        self.defines = self.view.defines

    def add_to(self, graph):
        self.view.add_to(graph)
        return self


class ClusterStatsPass:
    """``gbuffer`` depth + ``clusters`` -> the ``clusters.stats`` buffer (marked as an output)."""

    name = "cluster_stats"

    def __init__(self, gbuffer, clusters, output: str = STATS):
        self.gbuffer, self.clusters, self.output = gbuffer, clusters, output
        self.defines = {**_defines(gbuffer, clusters), "STATS": 1}

    def add_to(self, graph):
        graph.add_pass(self.name, self.setup, self.execute, kind="compute", prepare=self.prepare)
        graph.mark_output(self.output)
        return self

    def setup(self, b):
        for n in self.gbuffer.reads():
            b.read(n, "sampled")
        declare_lights_env(b, self.clusters, None)
        b.create_buffer(self.output, BufferDesc(4 * STATS_WORDS))
        b.write(self.output, "storage")
        b.shader("cluster_debug.wgsl", self.defines)

    def prepare(self, ctx, _):
        dev = ctx.device
        cfg = ComputePipelineConfig("cluster_debug.wgsl", "cluster_stats", defines_tuple(self.defines),
                                    CLUSTER_DEBUG_LAYOUT.groups(self.defines), label="cluster_stats")
        groups = [ctx.extra.frame_group,
                  GBUFFER_GROUP.bind(dev, self.gbuffer.resources(ctx), self.defines, label="cluster_stats gbuffer"),
                  LIGHTS_ENV_GROUP.bind(dev, lights_env_resources(ctx, self.clusters, None), self.defines,
                                        label="cluster_stats lights"),
                  CLUSTER_STATS_GROUP.bind(dev, {"stats": ctx.buffer(self.output)}, self.defines,
                                           label="cluster_stats out")]
        return dev.pipelines.get(cfg), groups, ctx.texture(self.gbuffer.depth).size

    def execute(self, ctx, prepared):
        pipe, groups, size = prepared
        stats = ctx.buffer(self.output)
        ctx.encoder.clear_buffer(stats.wgpu, 0, stats.size)
        dispatch_2d(ctx, pipe, groups, size, tile=8)


def read_cluster_stats(buffer) -> dict:
    """The statistics of the last frame from the ``clusters.stats`` buffer (blocking read)."""
    w = buffer.read(np.uint32)[:STATS_WORDS].astype(np.int64)
    pixels = int(w[0])
    cand = int(w[1] | (w[2] << 32))
    hits = int(w[3] | (w[4] << 32))
    bins = lambda h: {("0" if b == 0 else f"{1 << (b - 1)}-{(1 << b) - 1}"): int(h[b]) for b in range(32) if h[b]}
    return {"pixels": pixels, "candidates_mean": cand / pixels if pixels else 0.0,
            "lights_mean": hits / pixels if pixels else 0.0, "candidates_max": int(w[5]), "lights_max": int(w[6]),
            "lights_histogram": bins(w[8:40]), "candidates_histogram": bins(w[40:72])}
