"""benzin against the Khronos glTF Sample Renderer (the reference implementation of glTF PBR).

For every model: one render setup in glTF conventions (camera framing the model's bounds, a sun and a
point light, no environment, no tone map, exposure 1) written both as a benzin ``--setup`` file and
as the oracle's config (../shared/oracle/README.md), so either side can be rerun by hand. Both images
are compared in the oracle's output space, ``round(255 * clamp(linear)^(1/2.2))``: benzin's side comes
from its linear HDR buffer (not the 8-bit sRGB PNG, which would add a second quantisation).
PSNR is over every pixel of the image and, beside it, over the pixels both renderers cover away from
silhouettes (shading alone: silhouette pixels flip on sub-pixel rasterisation ties).

    python benchmarks/oracle_compare.py --oracle /tmp/oracle --out oracle-out [--size 256] [MODEL ...]
"""

from __future__ import annotations

import json
import math
import os
import socket
import subprocess
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ConfigError

YFOV = 0.7
SUN = {"type": "directional", "color": [1.0, 1.0, 1.0], "intensity": 2.0, "direction": [-0.3, -0.5, -1.0]}
POINT_COLOR = [1.0, 0.85, 0.7]
POINT_IRRADIANCE = 1.5  # lux the point light gives at the model's centre (intensity = this x d^2)
POINT_OFFSET = np.array([-0.8, 0.6, 1.2])  # in bounding radii from the centre: upper left, in front


@dataclass
class Case:
    name: str
    path: Path  # .gltf / .glb


def framing(path) -> dict:
    """The setup (benzin ``--setup`` keys) for one model: camera, lights, no environment, no tone map.

    Flat boards (test grids, depth under half their width) are seen straight from the front
    (+Z, as the sample models are laid out); other models from the front-right, slightly above.
    """
    from ..scene import PerspectiveCamera, load_model

    lo, hi = load_model(path).bounds()
    if not np.all(np.isfinite(lo)):
        lo, hi = -np.ones(3), np.ones(3)
    center, half = (lo + hi) / 2, np.maximum((hi - lo) / 2, 1e-6)
    radius = float(np.linalg.norm(half))
    flat = half[2] < 0.5 * max(half[0], half[1])
    direction = (0.0, 0.0, -1.0) if flat else (-0.5, -0.35, -1.0)
    cam = PerspectiveCamera(yfov=YFOV, aspect=1.0, znear=radius * 1e-3)
    cam.frame_bounds(lo, hi, direction=direction, margin=1.1)
    world_from_view = np.linalg.inv(np.asarray(cam.view_from_world))
    eye = world_from_view[:3, 3]
    dist = float(np.linalg.norm(eye - center))
    # Test boards are symmetric with round sizes, so centred framing puts edges exactly on pixel
    # centres, where the two rasterisers' tie rules differ (top-left in Vulkan's y-down window, in
    # GL's y-up one). A shift by an odd fraction of the view (0.33 x 0.23 pixels at 256^2) avoids it.
    view_h = 2 * dist * math.tan(YFOV / 2)
    shift = world_from_view[:3, :3] @ np.array([0.0013, 0.0009, 0.0]) * view_h
    eye, center = eye + shift, center + shift
    point = center + POINT_OFFSET * radius
    d2 = float(np.sum((point - center) ** 2))
    r6 = lambda v: [round(float(x), 6) for x in v]  # noqa: E731 (readable JSON)
    return {
        "camera": {"eye": r6(eye), "target": r6(center), "up": [0, 1, 0], "yfov": YFOV,
                   "znear": round(max(dist - 2 * radius, dist * 0.01), 6), "zfar": round(dist + 2 * radius, 6)},
        "lights": [dict(SUN), {"type": "point", "color": POINT_COLOR, "intensity": round(POINT_IRRADIANCE * d2, 6),
                               "position": r6(point)}],
        "ambient": 0.0, "env": None, "tonemap": "none", "exposure": 0.0, "background": [0, 0, 0],
    }


# Extensions whose shaders in the oracle sample its environment LUTs even without IBL (its README): such
# models are rendered with the neutral environment loaded (its radiance is multiplied by 0 without IBL).
ENV_LUT_EXTENSIONS = {"KHR_materials_sheen", "KHR_materials_transmission", "KHR_materials_volume"}
ENV_HDR = "assets/neutral_env.hdr"


def needs_env_luts(path) -> bool:
    from ..scene import load_model

    return bool(ENV_LUT_EXTENSIONS & set(load_model(path).extensions_used))


def oracle_config(setup: dict, model_url: str, size: int, env_luts: bool = False) -> dict:
    """The same setup in the oracle's keys (exposure linear, lights in KHR_lights_punctual form)."""
    lights = [{k: v for k, v in l.items() if k != "name"} for l in setup["lights"]]
    cfg = {"model": model_url, "width": size, "height": size, "camera": setup["camera"], "lights": lights,
           "toneMap": "NONE", "exposure": 2.0 ** setup["exposure"], "useIBL": False, "clearColor": [0, 0, 0, 255]}
    if env_luts:
        cfg["envHdr"] = ENV_HDR
    return cfg


def to_oracle_space(linear) -> np.ndarray:
    """Linear HDR -> the oracle's 8-bit output: round(255 * clamp(x, 0, 1)^(1/2.2))."""
    x = np.clip(np.asarray(linear, np.float64)[..., :3], 0.0, 1.0)
    return np.round(255.0 * x ** (1 / 2.2)).astype(np.uint8)


def render_benzin(path, setup: dict, renderer) -> np.ndarray:
    """benzin's image of one model under ``setup``, in the oracle's space, (H, W, 3) uint8."""
    from ..render.api import world_from_file
    from ..render.api.setup_file import apply_lights, make_camera, parse_setup

    s = parse_setup(setup, f"setup of {path}")
    world, _ = world_from_file(path)
    apply_lights(world, s.lights)
    if s.env:  # an environment (the oracle's "useIBL" + "envHdr" with the same file)
        from ..scene.components import Environment

        world.create_entity(Environment(s.env))
    renderer.settings.transparent_background = bool(s.env)  # the oracle draws no sky (renderEnvironmentMap off)
    settings = renderer.settings
    settings.ambient, settings.tonemap, settings.exposure = s.ambient, s.tonemap, s.exposure
    settings.background = s.background
    settings.shadows = "none"  # the Sample Renderer draws no shadows: compare like with like
    w, h = renderer.size
    renderer.render(world, make_camera(s.camera, w / h, s.source), want_hdr=True)
    return to_oracle_space(renderer.read_hdr() * 2.0 ** s.exposure)


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def render_oracle(oracle_dir, jobs: list, log=print) -> dict:
    """Render ``jobs`` (oracle configs, each with "out" and "path": the model file) in one browser.

    The oracle serves files from its own folder, so each model's folder is linked into
    ``<oracle>/bz_models/``. Returns {out: meta} for the jobs that rendered.
    """
    oracle_dir = Path(oracle_dir).resolve()
    script = oracle_dir / "render.sh"
    if not script.exists() or not (oracle_dir / "node_modules").is_dir():
        raise ConfigError(f"oracle {oracle_dir}: no render.sh or node_modules (set it up per "
                          "../shared/oracle/README.md: copy it, apt chromium, npm ci)")
    links = oracle_dir / "bz_models"
    links.mkdir(exist_ok=True)
    batch = []
    for i, job in enumerate(jobs):
        src = Path(job["path"]).resolve()
        link = links / f"{i:03d}_{src.parent.name}"
        if link.is_symlink() or link.exists():
            link.unlink()
        link.symlink_to(src.parent, target_is_directory=True)
        cfg = {k: v for k, v in job.items() if k != "path"}
        cfg["model"] = f"bz_models/{link.name}/{src.name}"
        cfg["out"] = str(Path(job["out"]).resolve())
        batch.append(cfg)
    batch_file = links / "batch.json"
    batch_file.write_text(json.dumps(batch, indent=1))
    env = dict(os.environ, PORT=str(_free_port()))
    # render.mjs gives each job JOB_TIMEOUT_MS (300 s by default); an environment prefilter on 2 shared cores
    # can take longer, so the whole batch is allowed what its jobs are.
    job_s = max(120, int(env.get("JOB_TIMEOUT_MS", "300000")) // 1000 + 10)
    proc = subprocess.run([str(script), str(batch_file), "unused.png"], cwd=oracle_dir, env=env,
                          capture_output=True, text=True, timeout=60 + job_s * len(jobs))
    done = {}
    for line in proc.stdout.splitlines():
        try:
            rec = json.loads(line)
        except json.JSONDecodeError:
            continue
        if rec.get("ok", True) and "out" in rec:
            done[rec["out"]] = rec
    if not done and proc.returncode:
        raise ConfigError(f"oracle {script} failed (exit {proc.returncode}): {proc.stderr.strip()[-400:]}")
    return done


def psnr(a, b, mask=None) -> float | None:
    d = a.astype(np.float64) - b.astype(np.float64)
    if mask is not None:
        if not mask.any():
            return None
        d = d[mask]
    mse = float(np.mean(d * d))
    return None if mse == 0 else round(10 * math.log10(255.0 ** 2 / mse), 2)


def _erode(mask: np.ndarray) -> np.ndarray:
    """3x3 erosion (the image border counts as uncovered)."""
    m = np.pad(mask, 1)
    out = np.ones_like(mask)
    for dy in (0, 1, 2):
        for dx in (0, 1, 2):
            out &= m[dy:dy + mask.shape[0], dx:dx + mask.shape[1]]
    return out


def errors(ours: np.ndarray, ref: np.ndarray) -> dict:
    """PSNR over the whole image and over the "inner" pixels: lit in either image and more than a
    pixel from every edge of either image's lit area (silhouette pixels flip on sub-pixel
    rasterisation ties between the two rasterisers), so the second number measures shading alone.
    "Lit" is non-black: a surface one renderer shades black and the other lit counts, its edges not."""
    a, b = ours.max(-1) > 0, ref.max(-1) > 0
    steady = lambda m: _erode(m) | _erode(~m)  # noqa: E731 (no edge of m in the 3x3 neighbourhood)
    inner = (a | b) & steady(a) & steady(b)
    diff = np.abs(ours.astype(np.int32) - ref.astype(np.int32))
    return {"psnr_db": psnr(ours, ref), "psnr_inner_db": psnr(ours, ref, inner),
            "mean_abs": round(float(diff.mean()), 3), "max_abs": int(diff.max()),
            "lit_mismatch": round(float((a != b).mean()), 5)}


def side_by_side(ours, ref) -> np.ndarray:
    """benzin | oracle | 4 x |difference| (white where the difference reaches 64/255)."""
    diff = np.clip(np.abs(ours.astype(np.int32) - ref.astype(np.int32)) * 4, 0, 255).astype(np.uint8)
    gap = np.full((ours.shape[0], 4, 3), 64, np.uint8)
    return np.concatenate([ours, gap, ref, gap, diff], axis=1)


def _fmt(v):
    return "inf" if v is None else f"{v:.1f}"


def table(rows: list, before: dict | None = None) -> str:
    """Markdown, worst first; with ``before`` (name -> psnr_db) a before column and the change."""
    head = ["model", "PSNR dB", "inner PSNR dB", "mean |d|", "max |d|"]
    if before:
        head = ["model", "before dB", "after dB", "change dB", "inner PSNR dB", "mean |d|", "max |d|"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    key = lambda r: r["psnr_db"] if r["psnr_db"] is not None else 1e9  # noqa: E731
    for r in sorted(rows, key=key):
        cells = [r["model"], _fmt(r["psnr_db"])]
        if before:
            b = before.get(r["model"])
            change = None if b is None or r["psnr_db"] is None else r["psnr_db"] - b
            cells = [r["model"], _fmt(b), _fmt(r["psnr_db"]), "-" if change is None else f"{change:+.1f}"]
        cells += [_fmt(r["psnr_inner_db"]), f"{r['mean_abs']:.2f}", str(r["max_abs"])]
        lines.append("| " + " | ".join(cells) + " |")
    vals = [r["psnr_db"] for r in rows if r["psnr_db"] is not None]
    if vals:
        lines.append(f"\n{len(rows)} models, median {np.median(vals):.1f} dB, min {min(vals):.1f} dB")
    return "\n".join(lines) + "\n"


def compare(cases: list, out_dir, oracle_dir, size: int = 256, settings=None, reuse_oracle: bool = False,
            log=print) -> list:
    """Render every case with both renderers, write images + setups + results.json/.md; the rows."""
    import imageio.v3 as iio

    from ..render.renderer import Renderer
    from ..render.settings import RenderSettings

    out = Path(out_dir)
    for sub in ("setups", "oracle", "benzin", "side"):
        (out / sub).mkdir(parents=True, exist_ok=True)
    setups, jobs = {}, []
    for c in cases:
        setup = dict(framing(c.path), width=size, height=size)
        setups[c.name] = setup
        (out / "setups" / f"{c.name}.setup.json").write_text(json.dumps(setup, indent=1))
        cfg = oracle_config(setup, str(c.path), size, needs_env_luts(c.path))
        (out / "setups" / f"{c.name}.oracle.json").write_text(json.dumps(cfg, indent=1))
        ref_png = out / "oracle" / f"{c.name}.png"
        if not (reuse_oracle and ref_png.exists()):
            jobs.append(dict(cfg, path=str(c.path), out=str(ref_png)))
    if jobs:
        log(f"oracle: rendering {len(jobs)} models")
        render_oracle(oracle_dir, jobs, log)
    renderer = Renderer(None, (size, size), (settings or RenderSettings()).copy(), timers=False)
    rows = []
    for c in cases:
        ref_png = out / "oracle" / f"{c.name}.png"
        if not ref_png.exists():
            log(f"{c.name}: the oracle produced no image (see {ref_png.with_suffix('.meta.json')})")
            continue
        ref = iio.imread(ref_png)[..., :3]
        ours = render_benzin(c.path, setups[c.name], renderer)
        iio.imwrite(out / "benzin" / f"{c.name}.png", ours)
        iio.imwrite(out / "side" / f"{c.name}.png", side_by_side(ours, ref))
        row = dict(model=c.name, **errors(ours, ref))
        rows.append(row)
        log(f"{c.name:40s} {_fmt(row['psnr_db']):>6s} dB  (inner {_fmt(row['psnr_inner_db'])} dB)")
    (out / "results.json").write_text(json.dumps({"size": size, "rows": rows}, indent=1))
    return rows
