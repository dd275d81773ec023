"""The sheen cube's build pass: the environment's radiance cube -> its Charlie-prefiltered cube (compute).

Only in the plans of frames that have a sheen material and an environment whose sheen cube is not built yet
(FrameFeatures.sheen_env, sheen_built); it records the build once per environment (environment/sheen_cube.py).
"""

from __future__ import annotations

from ..environment.sheen_cube import SHEEN_PHI, SHEEN_THETA, sheen_cube


class SheenEnvPass:
    name = "env.sheen"

    def __init__(self, cube: str = "env.cube", sheen: str = "env.sheen"):
        self.cube, self.sheen = cube, sheen

    def add_to(self, graph):
        graph.add_pass(self.name, self.setup, self.execute, kind="compute")
        return self

    def setup(self, b):
        b.read(self.cube, "sampled")
        b.write(self.sheen, "storage")
        b.shader("env_prefilter_sheen.wgsl", {"SHEEN_THETA": SHEEN_THETA, "SHEEN_PHI": SHEEN_PHI})

    def execute(self, ctx, _):
        env = ctx.extra.env
        if env is not None and not sheen_cube(env).built:
            sheen_cube(env).record_build(ctx.encoder)
