"""RenderGraph: culling, ordering, validation, usage flags, aliasing, pool reuse, describe/to_dict.

Pure-Python tests run on MockAllocator; the ``gpu`` ones compile on a real device (lavapipe).
"""

import json
import os

import numpy as np
import pytest
import wgpu

from benzin.errors import BenzinError
from benzin.render.graph import BufferDesc, GraphError, MockAllocator, RenderGraph, TextureDesc, TransientPool

T = wgpu.TextureUsage
SCREEN = (1920, 1080)


def add(g, name, ran, creates=(), reads=(), writes=(), kind="render", side_effect=False, shader=None):
    """Add a pass from lists; ``ran`` collects the names of passes whose execute ran."""
    def setup(b):
        for res, desc in creates:
            (b.create_buffer if isinstance(desc, BufferDesc) else b.create_texture)(res, desc)
        for res, use in reads:
            b.read(res, use)
        for res, use in writes:
            b.write(res, use)
        if shader:
            b.shader(*shader)
        if side_effect:
            b.side_effect()
        return name

    g.add_pass(name, setup, lambda ctx, data: ran.append(data), kind=kind)


def deferred(ran):
    """gbuffer -> lighting -> tonemap -> output, plus a debug pass nobody consumes."""
    g = RenderGraph()
    add(g, "gbuffer", ran, creates=[("gbuffer.albedo", TextureDesc("rgba8unorm-srgb")),
                                    ("gbuffer.normal", TextureDesc("rgba16float")),
                                    ("depth", TextureDesc("depth32float", clear=(0.0,)))],
        writes=[("gbuffer.albedo", "attachment"), ("gbuffer.normal", "attachment"), ("depth", "attachment")],
        shader=("gbuffer.wgsl", {"NORMAL_MAP": 1}))
    add(g, "lighting", ran, creates=[("hdr", TextureDesc("rgba16float"))],
        reads=[("gbuffer.albedo", "sampled"), ("gbuffer.normal", "sampled"), ("depth", "sampled")],
        writes=[("hdr", "attachment")], shader=("lighting.wgsl", {"SHADOWS": 1, "IBL": 0}))
    add(g, "debug_normals", ran, creates=[("debug", TextureDesc("rgba8unorm"))],
        reads=[("gbuffer.normal", "sampled")], writes=[("debug", "attachment")])
    add(g, "tonemap", ran, reads=[("hdr", "sampled")], writes=[("output", "attachment")],
        shader=("tonemap.wgsl", {"TONEMAP": "aces"}))
    g.import_texture("output", object(), format="rgba8unorm-srgb", size=SCREEN)
    g.mark_output("output")
    return g


# --- culling and order -----------------------------------------------------------------------
def test_culled_pass_never_runs():
    ran = []
    plan = deferred(ran).compile(None, SCREEN, MockAllocator())
    plan.execute(encoder="enc")
    assert ran == ["gbuffer", "lighting", "tonemap"]
    assert plan.culled_passes == ["debug_normals"]
    assert "debug" not in plan.resources
    assert "'debug'" in plan.culled_reason("debug_normals")


def test_transitive_culling():
    ran, g = [], RenderGraph()
    add(g, "a", ran, creates=[("x", TextureDesc("rgba8unorm"))], writes=[("x", "attachment")])
    add(g, "b", ran, creates=[("y", TextureDesc("rgba8unorm"))], reads=[("x", "sampled")], writes=[("y", "attachment")])
    add(g, "c", ran, creates=[("z", TextureDesc("rgba8unorm"))], reads=[("y", "sampled")], writes=[("z", "attachment")])
    add(g, "idle", ran)
    plan = g.compile(None, SCREEN, MockAllocator())
    plan.execute(None)
    assert ran == [] and plan.live_passes == [] and plan.culled_passes == ["a", "b", "c", "idle"]
    assert "only culled passes (b)" in plan.culled_reason("a")
    assert plan.culled_reason("idle") == "writes nothing and is not a side effect"


def test_side_effect_pass_and_its_inputs_survive():
    ran, g = [], RenderGraph()
    add(g, "a", ran, creates=[("x", TextureDesc("rgba8unorm"))], writes=[("x", "attachment")])
    add(g, "unused", ran, creates=[("u", TextureDesc("rgba8unorm"))], writes=[("u", "attachment")])
    add(g, "readback", ran, reads=[("x", "copy-src")], kind="copy", side_effect=True)
    plan = g.compile(None, SCREEN, MockAllocator())
    plan.execute(None)
    assert ran == ["a", "readback"] and plan.culled_passes == ["unused"]


def test_declaration_order_kept_among_survivors():
    ran, g = [], RenderGraph()
    for name in ["p3", "p1", "p2"]:  # independent passes, deliberately not alphabetical
        add(g, name, ran, side_effect=True, kind="compute")
    plan = g.compile(None, SCREEN, MockAllocator())
    plan.execute(None)
    assert plan.live_passes == ran == ["p3", "p1", "p2"]


def test_writes_depend_on_the_previous_writer():
    # the overlay draws on top of what lighting wrote (attachments load), so lighting must stay
    ran, g = [], RenderGraph()
    add(g, "lighting", ran, writes=[("output", "attachment")])
    add(g, "overlay", ran, writes=[("output", "attachment")])
    g.import_texture("output", object(), format="rgba8unorm", size=(4, 4))
    g.mark_output("output")
    assert g.compile(None, (4, 4), MockAllocator()).live_passes == ["lighting", "overlay"]


# --- validation ------------------------------------------------------------------------------
def test_read_of_unwritten_resource_names_pass_and_resource():
    g = RenderGraph()
    add(g, "lighting", [], reads=[("gbuffer.normal", "sampled")], side_effect=True)
    with pytest.raises(GraphError) as err:
        g.compile(None, SCREEN, MockAllocator())
    assert str(err.value) == "pass 'lighting' reads 'gbuffer.normal', which no pass writes and nothing imports"
    assert isinstance(err.value, BenzinError)


def test_read_of_a_later_writer_is_rejected():
    g = RenderGraph()
    add(g, "lighting", [], reads=[("shadow", "sampled")], side_effect=True)
    add(g, "shadows", [], creates=[("shadow", TextureDesc("depth32float", size=(1024, 1024)))],
        writes=[("shadow", "attachment")])
    with pytest.raises(GraphError, match="pass 'lighting' reads 'shadow', which only the later pass 'shadows' writes"):
        g.compile(None, SCREEN, MockAllocator())


@pytest.mark.parametrize("build, message", [
    (lambda g: (add(g, "a", [], creates=[("x", TextureDesc("r8unorm"))]),
                add(g, "b", [], creates=[("x", TextureDesc("r8unorm"))])),
     "pass 'b' creates 'x', which pass 'a' already creates"),
    (lambda g: (g.import_buffer("lights", object(), read_only=True),
                add(g, "cull", [], writes=[("lights", "storage")], kind="compute")),
     "pass 'cull' writes 'lights', which is imported read-only"),
    (lambda g: add(g, "a", [], writes=[("nowhere", "storage")], kind="compute"),
     "pass 'a' writes 'nowhere', which no pass creates and nothing imports"),
    (lambda g: (g.import_buffer("lights", object()), add(g, "a", [], reads=[("lights", "sampled")])),
     "pass 'a' reads buffer 'lights' as 'sampled', which a buffer cannot be"),
    (lambda g: g.mark_output("missing"), "output 'missing' is neither created by a pass nor imported"),
])
def test_validation_sentences(build, message):
    g = RenderGraph()
    build(g)
    with pytest.raises(GraphError) as err:
        g.compile(None, SCREEN, MockAllocator())
    assert str(err.value) == message


def test_declaration_errors_at_add_pass():
    g = RenderGraph()
    with pytest.raises(GraphError, match="pass 'blur' is a compute pass and cannot write 'x' as an attachment"):
        add(g, "blur", [], writes=[("x", "attachment")], kind="compute")
    with pytest.raises(GraphError, match="reads 'x' as 'sampeld'"):
        add(g, "typo", [], reads=[("x", "sampeld")])
    with pytest.raises(GraphError, match="kind 'raytrace'"):
        add(g, "rt", [], kind="raytrace")


def test_imported_texture_must_allow_its_uses():
    class Tex:
        format, size, usage = "rgba8unorm", (8, 8), int(T.RENDER_ATTACHMENT)

    ran, g = [], RenderGraph()
    g.import_texture("env", Tex())
    add(g, "sky", ran, reads=[("env", "sampled")], side_effect=True)
    with pytest.raises(GraphError,
                       match="pass 'sky' uses imported 'env' as 'sampled', but its usage lacks TEXTURE_BINDING"):
        g.compile(None, SCREEN, MockAllocator())


# --- execute-time access ---------------------------------------------------------------------
def test_ctx_gives_declared_resources_and_refuses_others():
    seen, g = {}, RenderGraph()

    def setup(b):
        b.create_texture("hdr", TextureDesc("rgba16float", clear=(0, 0, 0, 1)))
        b.write("hdr")
        b.side_effect()

    def execute(ctx, data):
        seen["view"] = ctx.view("hdr")
        seen["att"] = ctx.attachment("hdr")
        seen["ts"] = ctx.timestamp_writes("lighting")
        seen["extra"] = ctx.extra
        ctx.texture("gbuffer.normal")

    g.add_pass("lighting", setup, execute)
    add(g, "other", [], creates=[("gbuffer.normal", TextureDesc("rgba16float"))],
        writes=[("gbuffer.normal", "attachment")], side_effect=True)
    plan = g.compile(None, SCREEN, MockAllocator())

    class Timers:
        def timestamp_writes(self, name):
            return {"pass": name}

    with pytest.raises(GraphError) as err:
        plan.execute("enc", extra=42, timers=Timers())
    assert str(err.value) == "pass 'lighting' asks for 'gbuffer.normal', which its setup did not declare"
    assert seen["view"] is plan.texture("hdr").view() and seen["extra"] == 42 and seen["ts"] == {"pass": "lighting"}
    assert seen["att"]["load_op"] == "clear" and seen["att"]["clear_value"] == (0, 0, 0, 1)
    with pytest.raises(GraphError):
        plan.execute("enc", timers=object())  # no timestamp_writes on the timers: None, then the same error
    assert seen["ts"] is None


def test_only_the_first_writer_clears():
    atts, g = [], RenderGraph()
    record = lambda ctx, data: atts.append(ctx.attachment("hdr")["load_op"])  # noqa: E731
    add(g, "sky", [], creates=[("hdr", TextureDesc("rgba16float", clear=(0, 0, 0, 0)))])  # creates, writes nothing
    g.add_pass("opaque", lambda b: (b.write("hdr"), b.side_effect()), record)
    g.add_pass("transparent", lambda b: (b.write("hdr"), b.side_effect()), record)
    g.compile(None, (8, 8), MockAllocator()).execute(None)
    assert atts == ["clear", "load"]


# --- usage flags, lifetimes, aliasing --------------------------------------------------------
def test_usage_flags_come_from_live_edges_only():
    ran, g = [], RenderGraph()
    add(g, "draw", ran, creates=[("x", TextureDesc("rgba8unorm")), ("s", TextureDesc("r32float"))],
        writes=[("x", "attachment"), ("output", "attachment")])
    add(g, "fill", ran, reads=[("x", "attachment-read")], writes=[("s", "storage")], kind="render")
    add(g, "peek", ran, creates=[("dbg", TextureDesc("rgba8unorm"))],
        reads=[("x", "sampled"), ("s", "sampled")], writes=[("dbg", "attachment")])  # culled
    add(g, "final", ran, reads=[("s", "storage-read")], writes=[("output", "storage")], kind="compute")
    g.import_texture("output", object(), format="rgba8unorm", size=SCREEN)
    g.mark_output("output")
    plan = g.compile(None, SCREEN, MockAllocator())
    assert plan.culled_passes == ["peek"]
    x, s = plan.resources["x"], plan.resources["s"]
    assert x.usage == T.RENDER_ATTACHMENT | T.COPY_SRC and not x.usage & T.TEXTURE_BINDING
    assert s.usage == T.STORAGE_BINDING | T.COPY_SRC
    assert plan.texture("x").usage == x.usage  # what the pool allocated
    assert (x.first, x.last, s.first, s.last) == (0, 1, 0, 2)


def chain(formats, overlap=False):
    """Passes p0..pn; pass i writes t_i (reading t_{i-1}); with ``overlap`` also reads t_{i-2}."""
    ran, g = [], RenderGraph()
    for i, fmt in enumerate(formats):
        reads = [(f"t{i - 1}", "sampled")] if i else []
        if overlap and i >= 2:
            reads.append((f"t{i - 2}", "sampled"))
        add(g, f"p{i}", ran, creates=[(f"t{i}", TextureDesc(fmt))], reads=reads, writes=[(f"t{i}", "attachment")])
    add(g, "final", ran, reads=[(f"t{len(formats) - 1}", "sampled")], writes=[("output", "attachment")])
    g.import_texture("output", object(), format="rgba8unorm", size=SCREEN)
    g.mark_output("output")
    return g


def test_disjoint_lifetimes_alias_one_texture():
    plan = chain(["rgba16float"] * 4).compile(None, SCREEN, MockAllocator())
    tex = [plan.texture(f"t{i}") for i in range(4)]
    # t0 lives p0..p1, t2 lives p2..p3: same key, disjoint -> same object; t1 and t3 likewise
    assert tex[0] is tex[2] and tex[1] is tex[3] and tex[0] is not tex[1]
    assert plan.resources["t0"].slot == plan.resources["t2"].slot
    assert plan.transient_bytes == 2 * 16_588_800 and plan.unaliased_bytes == 4 * 16_588_800


def test_overlapping_or_different_transients_do_not_alias():
    plan = chain(["rgba16float"] * 4, overlap=True).compile(None, SCREEN, MockAllocator())
    assert len({id(plan.texture(f"t{i}")) for i in range(4)}) == 3  # t0 is free again only after p2: t3 reuses it
    assert plan.texture("t0") is plan.texture("t3")
    plan = chain(["rgba16float", "rgba8unorm", "rg16float", "r32float"]).compile(None, SCREEN, MockAllocator())
    assert len({id(plan.texture(f"t{i}")) for i in range(4)}) == 4


def test_transient_output_is_kept_to_the_end():
    ran, g = [], RenderGraph()
    add(g, "a", ran, creates=[("shot", TextureDesc("rgba8unorm"))], writes=[("shot", "attachment")])
    add(g, "b", ran, creates=[("late", TextureDesc("rgba8unorm"))], writes=[("late", "attachment")], side_effect=True)
    g.mark_output("shot")
    plan = g.compile(None, (16, 16), MockAllocator())
    assert plan.resources["shot"].last == 1 and plan.texture("shot") is not plan.texture("late")


def test_transient_buffers_get_flags_and_alias():
    ran, g = [], RenderGraph()
    add(g, "bin", ran, creates=[("tiles", BufferDesc(4096, usage_hint="indirect"))], writes=[("tiles", "storage")],
        kind="compute")
    add(g, "shade", ran, creates=[("scratch", BufferDesc(4096, usage_hint="indirect"))],
        reads=[("tiles", "storage-buffer")], writes=[("scratch", "storage")], kind="compute")
    add(g, "resolve", ran, creates=[("more", BufferDesc(4096, usage_hint="indirect"))],
        reads=[("scratch", "storage-buffer")], writes=[("more", "storage")], kind="compute", side_effect=True)
    plan = g.compile(None, SCREEN, MockAllocator())
    tiles = plan.resources["tiles"]
    assert tiles.usage & wgpu.BufferUsage.STORAGE and tiles.usage & wgpu.BufferUsage.INDIRECT
    assert plan.buffer("tiles") is plan.buffer("more") and plan.buffer("tiles") is not plan.buffer("scratch")


# --- the pool across compiles ----------------------------------------------------------------
def test_pool_reuse_across_compiles_and_rebuild_on_resize():
    pool, g = MockAllocator(), deferred([])
    first = g.compile(None, SCREEN, pool)
    created = pool.textures_created
    objects = {n: first.texture(n) for n in first.resources}
    second = g.compile(None, SCREEN, pool)
    assert pool.textures_created == created and pool.destroyed == 0
    assert {n: second.texture(n) for n in second.resources} == objects  # same objects, same resources
    with pytest.raises(GraphError, match="later compile"):
        first.execute(None)
    third = g.compile(None, (1280, 720), pool)
    assert pool.textures_created == 2 * created and pool.destroyed == created
    assert all(o.destroyed for n, o in objects.items() if not second.resources[n].imported)
    assert third.resources["hdr"].size == (1280, 720)
    assert pool.bytes_in_use == third.transient_bytes


# --- reporting -------------------------------------------------------------------------------
def test_describe_lists_passes_resources_bytes_and_permutations():
    plan = deferred([]).compile(None, SCREEN, MockAllocator())
    text = plan.describe()
    lines = text.splitlines()
    order = [next(i for i, line in enumerate(lines) if f" {p} " in line) for p in ["gbuffer", "lighting", "tonemap"]]
    assert order == sorted(order)
    assert "gbuffer.wgsl {NORMAL_MAP=1}" in text and "lighting.wgsl {IBL=0, SHADOWS=1}" in text
    normal = next(line for line in lines if line.strip().startswith("gbuffer.normal"))
    assert "rgba16float" in normal and "1920x1080" in normal and "16,588,800" in normal
    assert "debug_normals: nothing reads what it writes ('debug')" in text
    assert "imported" in next(line for line in lines if line.strip().startswith("output"))
    assert f"transient: {plan.transient_bytes:,} bytes" in text
    assert plan.permutations["tonemap"][0].defines == {"TONEMAP": "aces"}


def test_to_dict_is_json():
    plan = chain(["rgba16float"] * 4).compile(None, SCREEN, MockAllocator())
    d = json.loads(json.dumps(plan.to_dict()))
    assert [p["name"] for p in d["passes"]] == plan.live_passes
    assert d["resources"]["t0"]["aliases"] == ["t2"] and d["resources"]["t0"]["bytes"] == 16_588_800
    assert "TEXTURE_BINDING" in d["resources"]["t0"]["usage"]


# --- on a real device ------------------------------------------------------------------------
@pytest.fixture(scope="module")
def device():
    os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp/xdg")
    os.makedirs(os.environ["XDG_RUNTIME_DIR"], exist_ok=True)
    from benzin.gpu.device import default_device

    try:
        return default_device()  # one device per process (GL backend: see tests/gpu/conftest.py)
    except BenzinError as exc:
        pytest.skip(f"no wgpu adapter: {exc}")


def clear_and_copy_graph(out):
    """'clear' clears a transient to a colour; 'copy' copies it into the imported ``out``."""
    g = RenderGraph()

    def clear_setup(b):
        b.create_texture("color", TextureDesc("rgba16float", clear=(0.25, 0.5, 0.75, 1.0)))
        b.write("color")

    def clear_exec(ctx, data):
        ctx.encoder.begin_render_pass(color_attachments=[ctx.attachment("color")]).end()

    def copy_exec(ctx, data):
        src, dst = ctx.texture("color"), ctx.texture("out")
        ctx.encoder.copy_texture_to_texture({"texture": src.wgpu}, {"texture": dst.wgpu}, (*dst.size, 1))

    g.add_pass("clear", clear_setup, clear_exec)
    g.add_pass("copy", lambda b: (b.read("color", "copy-src"), b.write("out", "copy-dst")), copy_exec, kind="copy")
    g.import_texture("out", out)
    g.mark_output("out")
    return g


@pytest.mark.gpu
def test_real_device_executes_and_reuses_pool(device):
    from benzin.gpu.texture import COPY_DST, COPY_SRC, Texture

    out = Texture(device, 32, 16, "rgba16float", usage=COPY_DST | COPY_SRC, label="out")
    pool = TransientPool(device)
    g = clear_and_copy_graph(out)
    plan = g.compile(device, (32, 16), pool)
    enc = device.wgpu.create_command_encoder()
    plan.execute(enc)
    device.wgpu.queue.submit([enc.finish()])
    np.testing.assert_allclose(out.read().astype(np.float32), np.broadcast_to([0.25, 0.5, 0.75, 1.0], (16, 32, 4)))
    assert pool.textures_created == 1 and plan.texture("color").usage == T.RENDER_ATTACHMENT | T.COPY_SRC

    g.compile(device, (32, 16), pool)  # same needs: nothing new
    assert pool.textures_created == 1 and pool.destroyed == 0
    resized = g.compile(device, (64, 32), pool)  # resize: a new texture, the old one destroyed
    assert pool.textures_created == 2 and pool.destroyed == 1
    assert resized.texture("color").size == (64, 32) and pool.bytes_in_use == 64 * 32 * 8


@pytest.mark.gpu
def test_real_device_aliasing_shares_one_gpu_texture(device):
    pool = TransientPool(device)
    plan = chain(["rgba8unorm"] * 4).compile(device, (8, 8), pool)
    assert plan.texture("t0") is plan.texture("t2") and pool.textures_created == 2
    assert plan.texture("t0").usage == T.RENDER_ATTACHMENT | T.TEXTURE_BINDING | T.COPY_SRC
