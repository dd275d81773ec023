"""The environment build pass: equirect -> cubemap with mips -> GGX-prefiltered cube (compute).

Present in the plan only on the frame where the environment is first used (or its cube size
changes); later plans import the built cubes as they are.
"""

from __future__ import annotations


class EnvBuildPass:
    def __init__(self, env):
        self.env = env

    def add_to(self, graph):
        def setup(b):
            b.write("env.cube", "storage")
            b.write("env.specular", "storage")
            b.shader("env_equirect_to_cube.wgsl", {})
            b.shader("env_prefilter.wgsl", {})

        graph.add_pass("env.cubemap", setup, self.execute, kind="compute")

    def execute(self, ctx, _):
        if not self.env.built:
            self.env.record_build(ctx.encoder)
