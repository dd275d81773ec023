"""The scenes of the orbit jobs (orbit_job.py), built alike in benzin and in pygfx 0.17.

``job`` "helmet" (issue 21's orbit job): DamagedHelmet fitted into 2 m at the origin, one sun + constant ambient,
no environment. ``job`` "default": benzin's default scene (render/api/default_scene.py: DamagedHelmet, the 5x5
material-sphere grid, the floor, the thesis's light grid at 0.35 cd with its marker spheres, the bundled sky as
background and image light) with ``lights`` of its grid (pygfx 0.17 renders the default 192 on no adapter here:
its uniform space; 6 is the brief's light count it does render); pygfx's side is peer_pygfx.build_scene with the
sphere grid, the same light records and the same HDR.
"""

from __future__ import annotations

SUN = (1.0, 0.96, 0.9)
SUN_INTENSITY = 3.0  # lux in benzin, pygfx's own unit: cost, not looks, is compared
AMBIENT = 0.03
JOBS = ("helmet", "default")
DEFAULT_JOB_LIGHTS = 6


def job_of(cfg) -> str:
    job = cfg.get("job", "helmet")
    if job not in JOBS:
        raise ValueError(f"job must be one of {', '.join(JOBS)}, got {job!r}")
    return job


def orbit_view(cfg) -> tuple:
    """(vertical field of view in degrees, orbit radius, eye height, the point looked at)."""
    if job_of(cfg) == "default":  # the default scene's own camera (default_scene.py), carried around the y axis
        return 45.0, 4.5, 1.55, (0.0, 0.95, 0.0)
    return 40.0, 3.2, 0.6, (0.0, 0.0, 0.0)


def benzin_world(cfg):
    from benzin.render.api.default_scene import asset_path, default_scene
    from benzin.scene import DirectionalLight, ModelInstance, World, load_model
    from benzin.scene.diagnostics import quiet

    from .scenes import fit_transform

    with quiet():
        if job_of(cfg) == "default":
            return default_scene(int(cfg.get("lights", DEFAULT_JOB_LIGHTS)))[0]
        model = load_model(asset_path("DamagedHelmet.glb"))
    world = World()
    world.create_entity(fit_transform(model, (0.0, 0.0, 0.0), 2.0), ModelInstance(model))
    world.create_entity(DirectionalLight(SUN, SUN_INTENSITY, (-0.4, -0.8, -0.45), shadow=False))
    return world


def pygfx_scene(gfx, cfg):
    from benzin.render.api.default_scene import asset_path

    from .peer_pygfx import build_scene, fit, load_model
    from .scenes import IMAGE_INTENSITY, THESIS_RANGE

    if job_of(cfg) == "default":
        scene, _ = build_scene(gfx, {"helmet": str(asset_path("DamagedHelmet.glb")), "box": None,
                                     "hdr": str(asset_path("venice_sunset_1k.hdr")),
                                     "lights": int(cfg.get("lights", DEFAULT_JOB_LIGHTS)),
                                     "intensity": IMAGE_INTENSITY, "range": THESIS_RANGE})
        return scene
    scene = gfx.Scene()
    helmet, _ = load_model(gfx, str(asset_path("DamagedHelmet.glb")))
    scene.add(helmet)
    fit(helmet, (0.0, 0.0, 0.0), 2.0)
    sun = gfx.DirectionalLight(color=SUN, intensity=SUN_INTENSITY)
    sun.local.position = (0.4, 0.8, 0.45)
    scene.add(sun)
    scene.add(gfx.AmbientLight(intensity=AMBIENT))
    return scene
