"""The specular prefilter against the truth: a float64 quadrature of the split-sum GGX lobe (issue #10).

The reference (benzin/bench/env_reference.py) integrates D(h)/4 * n.l over every texel of the GPU's own
radiance mip 0 with exact texel solid angles, so what is measured is the prefilter's estimator alone
(filtered importance sampling, environment/prefilter.py), not the equirect's resampling. Venice (the
bundled 1k map, a small bright sun) on a 64 cube, the default 64 samples at mip 1 (x2 per mip).
"""

import numpy as np
import pytest

from benzin.bench.env_reference import prefilter_errors
from benzin.render.environment import EnvironmentMaps
from benzin.render.environment.prefilter import MAX_SAMPLES, TABLE_ROWS, hammersley, mip_sample_counts, sample_table
from benzin.render.settings import RenderSettings

from test_environment import BUNDLED

pytestmark = pytest.mark.gpu


@pytest.fixture(scope="module")
def venice_maps():
    from benzin.gpu.device import default_device
    from benzin.render.environment.prepare import prepare_equirect

    device = default_device()
    env = EnvironmentMaps(device, prepare_equirect(BUNDLED), cube_size=64,
                          prefilter_samples=RenderSettings().prefilter_samples).build()
    yield device, env
    env.destroy()


def test_prefilter_against_the_float64_quadrature(venice_maps):
    """Against the truth, per mip 1..5 (the print): RMS error over the mip's mean radiance and the worst texel over
    its peak. Measured at cube 64 (lavapipe): RMS 12, 2.4, 1.6, 1.1, 0.8 %, worst 9.2, 3.9, 3.4, 1.5, 0.8 %
    (32 samples: RMS 19, 4.1, 2.1, 1.2, 0.6 %, worst 20, 7.7, 3.1, 1.7, 0.7 %; 4096: RMS 1.9, 0.6, 0.4, 0.4,
    0.8 %). The estimator before (64 samples at every mip, a per-lane level between two mips, never finer than
    the destination texel, Hammersley on the lobe's peak): RMS 16, 5.9, 5.3, 6.8, 12 %, worst 15, 9.8, 6.4, 9.3,
    11 %: the bounds below fail it. Mip 1 (roughness 0.2) is the worst: the sun's reflection, 2 texels wide at
    this size."""
    device, env = venice_maps
    rms, worst = prefilter_errors(device, env)
    print("\nprefilter vs float64 quadrature, mips 1..: RMS / mean", np.round(rms, 4), "worst / peak",
          np.round(worst, 4))
    assert rms[0] < 0.14 and worst[0] < 0.12
    assert max(rms[1:]) < 0.035 and max(worst[1:]) < 0.05


def test_sample_tables():
    """Counts x2 per mip up to 4096 (the uniform window's rows); rows are unit directions above the horizon scaled by
    n.l; levels whole, within the source's mips, and finer for more samples (the footprint Omega_s = 1/(N pdf))."""
    assert MAX_SAMPLES <= TABLE_ROWS
    assert mip_sample_counts(16, 6) == [0, 16, 32, 64, 128, 256]
    assert mip_sample_counts(4096, 4) == [0, 4096, 4096, 4096]
    assert np.allclose(hammersley(4)[:, 1], [0, 0.5, 0.25, 0.75])
    for rough in (0.2, 1.0):
        rows, inv_w = sample_table(rough, 64, 256, 128, 9)
        w = np.linalg.norm(rows[:, :3], axis=1)
        assert np.allclose(rows[:, 2], w * w, atol=1e-6) and (rows[:, 2] > 0).all()  # (n.l) l, l.z = n.l
        assert abs(inv_w * w.sum() - 1) < 1e-5
        assert (rows[:, 3] == np.round(rows[:, 3])).all() and rows[:, 3].min() >= 1 and rows[:, 3].max() <= 8
        more, _ = sample_table(rough, 1024, 256, 128, 9)
        assert more[:, 3].mean() < rows[:, 3].mean()
