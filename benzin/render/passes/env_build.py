"""The environment build pass: equirect -> cubemap with mips -> GGX-prefiltered cube (compute).

Present in the plan only on the frames where the frame's environment is not built yet; later plans
import the built cubes as they are. The EnvironmentMaps to build is the frame's (``ctx.extra.env``);
``cube`` and ``specular`` are the graph names of its two cubes, which the build writes.
"""

from __future__ import annotations


class EnvBuildPass:
    name = "env.cubemap"

    def __init__(self, cube: str = "env.cube", specular: str = "env.specular"):
        self.cube, self.specular = cube, specular

    def add_to(self, graph):
        graph.add_pass(self.name, self.setup, self.execute, kind="compute")
        return self

    def setup(self, b):
        b.write(self.cube, "storage")
        b.write(self.specular, "storage")
        b.shader("env_equirect_to_cube.wgsl", {})
        b.shader("env_prefilter.wgsl", {})

    def execute(self, ctx, _):
        env = ctx.extra.env
        if env is not None and not env.built:
            env.record_build(ctx.encoder)
