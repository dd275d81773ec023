"""What passes share: the fullscreen draw, the 2D dispatch, the display passes' compute-or-fragment
pipeline and run (tonemap, FXAA), the G-buffer debug views' skeleton (``GBufferView``), and recording the
scene's opaque batches.

``SceneDraws`` is the one recorder of "every opaque batch of the scene" (composition, not a base
class): a pass gives it a pipeline-config function and a draw function, and gets back a render
bundle that is re-recorded only when the batches or the bound groups change. The G-buffer pass,
the visibility pass and (later) shadow passes drawing from a light's View all use it.
"""

from __future__ import annotations

import dataclasses
import inspect
import weakref

from ...gpu.commands import bundle_encoder
from ...gpu.formats import is_srgb
from ...gpu.pipelines import ColorTarget, ComputePipelineConfig, RenderPipelineConfig, defines_tuple
from ...gpu.texture_pins import pin_defines
from ...scene.model import FEATURE_DOUBLE_SIDED
from ..bindings import DEPTH_FORMAT, GBUFFER_GROUP, GEOMETRY_LAYOUT, TEXTURE_TABLES
from ..vertex_fetch import with_vertex_fetch
from .batch_material import MaterialBinder, with_material_window


def draw_fullscreen(ctx, pipeline, groups, color_attachment, depth_attachment=None):
    """One render pass drawing the fullscreen triangle (3 vertices from the vertex index)."""
    rp = ctx.begin_render_pass([color_attachment], depth_attachment)
    rp.set_pipeline(pipeline)
    for i, g in enumerate(groups):
        rp.set_bind_group(i, g)
    rp.draw(3)
    rp.end()


def dispatch_2d(ctx, pipeline, groups, size, tile: int = 16):
    """One compute pass covering ``size`` (w, h) with ``tile`` x ``tile`` workgroups."""
    cp = ctx.begin_compute_pass()
    cp.set_pipeline(pipeline)
    for i, g in enumerate(groups):
        cp.set_bind_group(i, g)
    cp.dispatch_workgroups((size[0] + tile - 1) // tile, (size[1] + tile - 1) // tile, 1)
    cp.end()


def add_image_pass(graph, p):
    """Add ``p``, a pass writing a whole image (its ``compute`` picks the variant), to ``graph``; returns ``p``."""
    graph.add_pass(p.name, p.setup, p.execute, kind="compute" if p.compute else "render", prepare=p.prepare)
    return p


def image_pass_config(shader: str, layout, defines: dict, compute: bool, target_format: str, label: str):
    """The pipeline of a pass writing a whole image (the tonemap, FXAA): the compute entry ``main`` (into a
    storage target) or a fullscreen fragment pass into ``target_format``."""
    groups, d = layout.groups(defines), defines_tuple(defines)
    if compute:
        return ComputePipelineConfig(shader, "main", d, groups, label=label)
    return RenderPipelineConfig(shader, (ColorTarget(target_format),), defines=d, groups=groups, label=label)


def run_image_pass(ctx, prepared, target: str, compute: bool):
    """Run an ``image_pass_config`` pipeline: 16 x 16 workgroups over ``target``, or one fullscreen draw
    into it (cleared first)."""
    pipe, groups = prepared
    if compute:
        dispatch_2d(ctx, pipe, groups, ctx.texture(target).size)
    else:
        draw_fullscreen(ctx, pipe, groups, ctx.attachment(target, load_op="clear"))


class GBufferView:
    """What the debug views (debug_view.py, cluster_debug.py, shadow_debug.py) share: one fullscreen draw
    of ``shader`` reading the G-buffer straight into the display ``target`` (cleared first; sRGB encoded
    by hand where the target's format does not), bound as Frame, G-buffer, then the owning pass's groups.

    ``declare(builder)`` declares what the pass reads besides the G-buffer; ``groups(ctx, defines)`` binds
    its groups after the G-buffer's. Plain functions, not the pass's methods: no pass <-> view cycle."""

    def __init__(self, name: str, shader: str, layout, gbuffer, target: str, target_format: str, defines: dict,
                 declare=None, groups=None):
        self.name, self.shader, self.layout = name, shader, layout
        self.gbuffer, self.target, self.target_format = gbuffer, target, target_format
        self.defines = dict(defines)
        if not is_srgb(target_format):
            self.defines["MANUAL_SRGB"] = 1
        self._declare, self._groups = declare, groups

    def add_to(self, graph):
        graph.add_pass(self.name, self.setup, self.execute, kind="render", prepare=self.prepare)

    def setup(self, b):
        for n in self.gbuffer.reads():
            b.read(n, "sampled")
        if self._declare is not None:
            self._declare(b)
        b.write(self.target, "attachment")
        b.shader(self.shader, self.defines)

    def prepare(self, ctx, _):
        dev = ctx.device
        cfg = RenderPipelineConfig(self.shader, (ColorTarget(self.target_format),),
                                   defines=defines_tuple(self.defines), groups=self.layout.groups(self.defines),
                                   label=self.name)
        groups = [ctx.extra.frame_group,
                  GBUFFER_GROUP.bind(dev, self.gbuffer.resources(ctx), self.defines, label=f"{self.name} gbuffer")]
        if self._groups is not None:
            groups += self._groups(ctx, self.defines)
        return dev.pipelines.get(cfg), groups

    def execute(self, ctx, prepared):
        pipe, groups = prepared
        draw_fullscreen(ctx, pipe, groups, ctx.attachment(self.target, load_op="clear"))


def scene_draw_config(batch, texture_layout, shader: str, color_formats, defines=(), label: str = "",
                      layout=GEOMETRY_LAYOUT, **kw) -> RenderPipelineConfig:
    """The pipeline of one opaque batch drawn with reversed-Z depth (test "greater", write): culling
    from the material (double-sided draws both faces), winding from the instance (mirrored: clockwise).
    ``defines`` are sorted (name, value) pairs; ``kw`` overrides any other field (entry points...)."""
    fields = dict(
        shader=shader, targets=tuple(ColorTarget(f) for f in color_formats), defines=tuple(defines),
        groups=layout.groups(dict(defines), {TEXTURE_TABLES.name: texture_layout}),
        cull_mode="none" if FEATURE_DOUBLE_SIDED in batch.features else "back",
        front_face="cw" if batch.mirrored else "ccw",
        depth_format=DEPTH_FORMAT, depth_write=True, depth_compare="greater", label=label or shader)
    fields.update(kw)
    return RenderPipelineConfig(**fields)


def texture_defines(state) -> dict:
    """The texture-pool switch cases that exist now (TEXTURE_CASES, see DescriptorManager.cases) and, where the
    renderer pins, each core slot's call site against the one pool its textures live in (gpu/texture_pins.py)."""
    materials = state.scene.materials
    defines = {"TEXTURE_CASES": str(materials.descriptors.cases)}
    if materials.descriptors.pin_pools:
        defines.update(pin_defines(materials.slot_pools()))
    return defines


def with_texture_cases(config, state, defines=None):
    """``config`` compiled with ``texture_defines(state)`` (made once per recording by callers with many
    batches: ``slot_pools`` walks every material). A new pool rebuilds the textures bind group, so the bundle
    is re-recorded and its pipelines get the larger count (and the pins of the textures then)."""
    merged = dict(config.defines, **(texture_defines(state) if defines is None else defines))
    return dataclasses.replace(config, defines=tuple(sorted(merged.items())))


class MaterialComputePipeline:
    """A compute pipeline running the scene's material code (the visibility resolves): its texture defines (the
    pool switch's cases, the pins: ``texture_defines``) follow the descriptor tables, so it is looked up again
    when their bind group or the scene's batches change (a new pool, a slot's pools split), never per frame.
    Without them every sample ran the switch over all of the tables' pools: on llvmpipe, which executes every
    case, that was most of the resolve (DamagedHelmet at 256x256: 141 -> 78 CPU ms per frame)."""

    def __init__(self, shader: str, defines: dict, layout, label: str):
        self.shader, self.defines, self.layout, self.label = shader, dict(defines), layout, label
        self._key = self._pipe = None

    def get(self, ctx, state):
        key = (state.textures_group, state.scene.structure_version)  # the group itself: an id could be reused
        if self._key is None or key[0] is not self._key[0] or key[1] != self._key[1]:
            defines = {**self.defines, **texture_defines(state)}
            layout = self.layout.groups(defines, {TEXTURE_TABLES.name: state.textures_layout})
            self._pipe = ctx.device.pipelines.get(ComputePipelineConfig(self.shader, "main", defines_tuple(defines),
                                                                        layout, label=self.label))
            self._key = key
        return self._pipe


def draw_indexed(encoder, batch):
    """An instanced indexed draw of one batch (``first_instance`` selects its draw records)."""
    encoder.draw_indexed(batch.index_count, batch.count, batch.first_index, batch.base_vertex, batch.first_draw)


class SceneDraws:
    """The scene's opaque batches recorded into one render bundle.

    ``config(batch, texture_layout)`` returns the batch's RenderPipelineConfig, ``draw(encoder, batch)``
    records its draw. ``bundle(state, groups)`` re-records only when the scene's structure or one of
    ``groups`` changed; transforms and material edits are buffer writes the bundle sees as they are.
    """

    def __init__(self, label: str, color_formats, depth_format: str, config, draw=draw_indexed, select=None,
                 fetch: bool = False, material_window: bool = False):
        self.label = label
        # batches of one material read it through the scene group's window (passes/batch_material.py)
        self.material_window = material_window
        # geometry_vertex.wgsl's pipelines: fed by vertex buffers where the scene asks (SceneGPU.vertex_fetch)
        self.fetch = fetch
        self.fetching = False  # whether the bundle recorded last binds the vertex buffers (describe() says it)
        self.select = select  # None: every opaque batch; else a predicate (the compute path's masked batches)
        self.color_formats = list(color_formats)
        self.depth_format = depth_format
        # The owning pass's bound method, held weakly: pass <-> recorder was a reference cycle that kept
        # the last render bundle (and the buffers it binds) alive after a renderer closed, until a full GC.
        self._config = weakref.WeakMethod(config) if inspect.ismethod(config) else (lambda: config)
        self.draw = draw
        self.recordings = 0
        self._bundle = None
        self._key = None

    def bundle(self, state, groups):
        scene = state.scene
        fetch = self.fetch and scene.vertex_fetch
        key = (scene.structure_version, *map(id, groups), id(scene.geometry.indices), fetch)
        if self.material_window:  # (offsets into it are recorded in the bundle)
            key += (id(state.scene_window_group),)
        if fetch:  # the bundle binds these two buffers itself
            key += (id(scene.geometry.vertices), id(scene.draw_buffer))
        if key == self._key:
            return self._bundle
        device = state.device
        enc = bundle_encoder(device, f"{self.label} bundle", self.color_formats, self.depth_format)
        for i, g in enumerate(groups):
            enc.set_bind_group(i, g)
        enc.set_index_buffer(scene.geometry.indices.wgpu, "uint32")
        if fetch:
            enc.set_vertex_buffer(0, scene.geometry.vertices.wgpu)
            enc.set_vertex_buffer(1, scene.draw_buffer.wgpu)
        layout, current = state.textures_layout, None
        batches = [b for b in scene.opaque_batches() if self.select is None or self.select(b)]
        make_config = self._config()  # (the pass's method, held weakly)
        textures = texture_defines(state)
        configs = [with_texture_cases(make_config(batch, layout), state, textures) for batch in batches]
        if fetch:
            configs = [with_vertex_fetch(c) for c in configs]
        if self.material_window:
            configs = [with_material_window(c, b) for c, b in zip(configs, batches)]
        device.pipelines.prefetch(configs)  # every permutation compiled at once, in parallel
        binder = MaterialBinder(enc, state)
        for batch, config in zip(batches, configs):
            pipe = device.pipelines.get(config)
            if pipe is not current:
                enc.set_pipeline(pipe)
                current = pipe
            if self.material_window:
                binder.bind(batch)
            self.draw(enc, batch)
        with device.guard(f"record {self.label} bundle"):
            self._bundle = enc.finish()
        self._key = key
        self.fetching = fetch
        self.recordings += 1
        return self._bundle

    def execute(self, ctx, state, groups, attachments, depth_attachment, after=None):
        """A render pass replaying the bundle into ``attachments`` (+ depth); ``after(rp)`` records more draws in
        the same pass (the bundle leaves no pipeline or group bound)."""
        bundle = self.bundle(state, groups)
        rp = ctx.begin_render_pass(attachments, depth_attachment)
        rp.execute_bundles([bundle])
        if after is not None:
            after(rp)
        rp.end()
