"""Regression images: small (160x90) renders of the default scene and four shared glTF samples
compared with reviewed references in tests/render/reference/ (made by make_references.py, which also
defines the scenes, so a reviewer regenerates them with one command and looks at them).

Tolerance, per image over all 3 channels of the 8-bit sRGB output: mean |diff| <= 1.5/255 and the
99th percentile of |diff| <= 8/255 (an isolated edge pixel may move; a shading change may not).
The references were made on lavapipe (Vulkan); other adapters are compared against the same files.
"""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

HERE = Path(__file__).resolve().parent
_spec = importlib.util.spec_from_file_location("benzin_make_references", HERE / "make_references.py")
refs = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(refs)

MEAN_TOL, P99_TOL = 1.5, 8.0  # in 1/255 steps


@pytest.fixture(scope="module")
def renderer(device):
    return refs.shared_renderer()


@pytest.mark.gpu
@pytest.mark.parametrize("name", refs.SCENES)
def test_regression_image(renderer, name):
    """The render of ``name`` matches its reference within the module's tolerance."""
    import imageio.v3 as iio

    if name != "default_scene" and refs.model_path(name) is None:
        pytest.skip(f"{name}: shared glTF samples not found at {refs.SHARED_GLTF} (../shared beside the repo)")
    ref_path = refs.REFERENCE_DIR / f"{name}.png"
    assert ref_path.exists(), f"missing reference {ref_path}: run tests/render/make_references.py and review it"
    want = iio.imread(ref_path)[..., :3].astype(np.float64)
    got = refs.render(name, renderer).astype(np.float64)
    assert got.shape == want.shape
    assert np.isfinite(got).all()
    diff = np.abs(got - want)
    mean, p99 = diff.mean(), np.percentile(diff, 99)
    print(f"\n{name}: mean {mean:.3f}/255 p99 {p99:.1f}/255 max {diff.max():.0f}/255")
    if mean > MEAN_TOL or p99 > P99_TOL:
        out = Path("/tmp") / f"benzin_regression_{name}.png"
        iio.imwrite(out, got.astype(np.uint8))
        pytest.fail(f"{name}: mean {mean:.3f}/255 (<= {MEAN_TOL}), p99 "
                    f"{p99:.1f}/255 (<= {P99_TOL}); got image in {out}")
