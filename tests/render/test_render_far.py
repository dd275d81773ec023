"""Far from the origin: camera-relative rendering (benzin/render/camera_relative.py) on every geometry path.

One scene — a checker-textured sphere (UVs and texture derivatives), a point light, a BLEND quad in
front of it (the forward pass), an environment (the sky and IBL) — is rendered with everything (models,
light, camera) moved by offsets 1e3 .. 1e7 m. The truth is translation invariance: the image must not
change, and the G-buffer normals must stay on the analytic sphere's (ray-sphere intersection in float64).

Figures (64x64, each path: compute and fragment lighting over the raster G-buffer, compute lighting
over the visibility buffer + compute resolve):
  * 8-bit final image against the one at offset 0: every pixel within 1 level;
  * G-buffer normal against the analytic normal: max <= 0.1 degree at every offset (offset 0 included);
  * the debug "position" view (fract of the reconstructed world position) against float64 fract of the
    analytic hit: within 1/255 at 1e4 and 1e7 m (pixels whose fract is within 0.02 of a grid line masked);
  * two surfaces 1e-4 m apart 10 m in front of a camera 1e4 m out (1e-5 relative): the nearer one wins
    on every pixel.
Before camera-relative rendering the visibility path was off by 3/255 at 1 km and 34/255 at 10 km with
16 degree normal errors, the raster path broke down beyond ~100 km, the 0.1 mm gap tied.
"""

import numpy as np
import pytest

from benzin.render.api.setup_file import rotation_towards
from benzin.scene import Environment, ModelInstance, PointLight, Transform, World, quad, uv_sphere
from benzin.scene.model import Image, Material, Mesh, MeshInstance, Model, TextureRef
from benzin.scene.primitives import model_from_primitives

SIZE = (64, 64)
OFFSETS = (1e3, 1e4, 1e5, 1e6, 1e7)
DIRECTION = np.array([1.0, 0.5, -0.25])  # offsets along every axis; integer multiples keep fract(world) equal
PATHS = ["compute+raster", "fragment+raster", "compute+visibility"]
EYE = np.array([0.0, 0.35, 3.5])


def checker_sphere() -> Model:
    prim = uv_sphere(1.0, 128, 256)
    prim.material = 0
    # 128x128: a texture shape other tests use too (OpenGL has room for only 8 pool shapes per device)
    tex = np.zeros((128, 128, 4), np.uint8)
    cells = (np.arange(128)[:, None] // 16 + np.arange(128)[None, :] // 16) % 2 == 0
    tex[cells] = (230, 200, 60, 255)
    tex[~cells] = (40, 90, 200, 255)
    mat = Material(base_color_texture=TextureRef(image=0), metallic_factor=0.0, roughness_factor=0.5)
    return Model(path="checker sphere", meshes=[Mesh("s", [prim])], materials=[mat], images=[Image("c", tex)],
                 instances=[MeshInstance(0, np.eye(4))])


def far_world(ref, offset):
    o = DIRECTION * offset
    w = World()
    w.create_entity(Transform(translation=o.copy()), ModelInstance(checker_sphere()))
    glass = quad(0.9, plane="xy")
    glass.material = 0
    glass_mat = ref.material((0.2, 0.5, 0.9), 0.0, 0.3, alpha_mode="BLEND")
    glass_mat.base_color_factor = (0.2, 0.5, 0.9, 0.5)
    w.create_entity(Transform(translation=o + np.array([0.55, -0.5, 1.3])),
                    ModelInstance(model_from_primitives([glass], [glass_mat])))
    w.create_entity(Transform(translation=o + np.array([1.4, 1.1, 2.0])), PointLight((1.0, 0.9, 0.8), 6.0, 10.0))
    sky = np.ones((16, 32, 3), np.float32) * np.linspace(1.5, 0.2, 16, dtype=np.float32)[:, None, None]
    w.create_entity(Environment(sky))
    cam = ref.camera(tuple(o + EYE), tuple(o), znear=1e-3)
    return w, cam


def render(ref, r, world, cam):
    out = r.render(world, cam, want_hdr=True)
    return out.read()[..., :3].astype(int)


def sphere_normal_error(ref, r, cam, offset):
    """Max angle (degrees) of the G-buffer normal against the analytic sphere's, silhouettes masked."""
    origins, dirs = ref.camera_rays(cam, *SIZE)
    _, n, hit = ref.ray_sphere(origins, dirs, DIRECTION * offset, 1.0)
    mask = ref.erode(hit & (-np.sum(n * dirs, -1) > 0.2), 1)
    got = ref.gbuffer_normals(r)
    return float(ref.angle_deg(got[mask], n[mask]).max())


@pytest.mark.gpu
@pytest.mark.parametrize("path", PATHS)
def test_translation_invariance(ref, path):
    lighting, geometry = path.split("+")
    r = ref.renderer(SIZE, lighting=lighting, geometry=geometry, tonemap="neutral", ambient=0.0)
    world, cam = far_world(ref, 0.0)
    base = render(ref, r, world, cam)
    assert r.plan.live_passes.count("transparent") == 1
    assert base.std() > 20, "the scene must show texture, light and sky"
    errors = {0.0: (0, sphere_normal_error(ref, r, cam, 0.0))}
    for offset in OFFSETS:
        world, cam = far_world(ref, offset)
        img = render(ref, r, world, cam)
        errors[offset] = (int(np.abs(img - base).max()), sphere_normal_error(ref, r, cam, offset))
    print(f"\n{path}: offset -> (max 8-bit difference from offset 0, max normal error deg): "
          + ", ".join(f"{o:g}: ({d}, {a:.4f})" for o, (d, a) in errors.items()))
    for offset, (diff, angle) in errors.items():
        assert diff <= 1, f"{path} at {offset:g} m: {diff}/255 from the image at the origin"
        assert angle <= 0.1, f"{path} at {offset:g} m: normal {angle:.3f} deg off the analytic sphere"


@pytest.mark.gpu
@pytest.mark.parametrize("geometry", ["raster", "visibility"])
def test_debug_position_view_far(ref, geometry):
    """fract(world position) of the debug view equals float64 fract of the analytic hit, 1e7 m out."""
    r = ref.renderer(SIZE, geometry=geometry, view="position")
    for offset in (0.0, 1e4, 1e7):
        world, cam = far_world(ref, offset)
        img = r.render(world, cam).read()[..., :3].astype(np.float64) / 255.0
        origins, dirs = ref.camera_rays(cam, *SIZE)
        p, n, hit = ref.ray_sphere(origins, dirs, DIRECTION * offset, 1.0)
        want = np.mod(p, 1.0)
        mask = ref.erode(hit & (-np.sum(n * dirs, -1) > 0.3), 1)
        mask &= np.all((want > 0.02) & (want < 0.98), -1)
        err = np.abs(img[mask] - want[mask]).max() * 255
        print(f"\n{geometry} position view at {offset:g} m: max error {err:.2f}/255 on {mask.sum()} px")
        assert mask.sum() > 300
        assert err <= 1.0, f"{geometry} at {offset:g} m: fract(world) off by {err:.2f}/255"


@pytest.mark.gpu
@pytest.mark.parametrize("geometry", ["raster", "visibility"])
def test_no_z_fighting_far_out(ref, geometry):
    """Two parallel quads 1e-4 m apart, 10 m in front of a camera 1e4 m from the origin: the nearer
    (red) one covers every pixel, though the farther (green) one is drawn first. Near plane 1 m: the
    OpenGL backend maps depth to [-1, 1] before storing it, which leaves reversed-Z 1e-4 of float32's
    precision at depth near / 10 m = 1e-4; at 0.1 both backends resolve the 1e-5 gap (16 ulps on GL)."""
    eye = np.array([1e4, 0.5e4, -0.25e4])
    forward = np.array([0.3, -0.2, -1.0]) / np.linalg.norm([0.3, -0.2, -1.0])
    w = World()
    for gap, colour in ((1e-4, (0.0, 1.0, 0.0)), (0.0, (1.0, 0.0, 0.0))):
        q = quad(20.0, plane="xy")
        q.material = 0
        centre = eye + forward * (10.0 + gap)
        w.create_entity(Transform(translation=centre, rotation=rotation_towards(forward)),
                        ModelInstance(model_from_primitives([q], [ref.material(colour, 0.0, 1.0,
                                                                               double_sided=True)])))
    cam = ref.camera(tuple(eye), tuple(eye + forward), znear=1.0)
    r = ref.renderer(SIZE, geometry=geometry, view="albedo")
    img = r.render(w, cam).read()[..., :3].astype(int)
    red = (img[..., 0] > 200) & (img[..., 1] < 50)
    print(f"\n{geometry}: nearer surface on {red.mean() * 100:.2f} % of the pixels")
    assert red.all(), f"{geometry}: the farther surface shows through on {(~red).sum()} pixels"
