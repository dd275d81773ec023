"""The shipped BRDF LUT (benzin/assets/brdf_lut.npy) is the table brdf_lut.py computes: rows recomputed in
float64 here equal the file's bit for bit (float32), so a change to the integrands without ``save_lut`` fails."""

import numpy as np

from benzin.render import brdf_lut


def test_shipped_lut_is_the_computed_one():
    shipped = np.load(brdf_lut._ASSET, allow_pickle=False)
    assert shipped.shape == (brdf_lut.SIZE, brdf_lut.SIZE, 4) and shipped.dtype == np.float32
    rows = [0, 1, brdf_lut.SIZE // 2, brdf_lut.SIZE - 1]  # smooth, near-smooth, middle, rough (~1 s)
    assert np.array_equal(brdf_lut.compute_rows(rows), shipped[rows])
    assert brdf_lut.lut_pixels() is brdf_lut.lut_pixels() and np.array_equal(brdf_lut.lut_pixels(), shipped)
