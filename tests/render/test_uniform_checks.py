"""``finite_in_float32`` (render/uniforms.py), the last check before a View or Frame record is uploaded: one
isfinite over the record's float words. Every float field's NaN or Inf is refused by name; integer fields are
never read as floats (a u32 whose bits spell a float NaN is a valid value)."""

import numpy as np
import pytest

from benzin.errors import ConfigError
from benzin.render.gpu_structs import FRAME, VIEW
from benzin.render.uniforms import finite_in_float32


@pytest.mark.parametrize("struct", [VIEW, FRAME], ids=["view", "frame"])
def test_each_float_field_is_checked_and_no_integer_field(struct):
    dtype = struct.dtype
    floats = [n for n in dtype.names if dtype[n].base.kind == "f"]
    ints = [n for n in dtype.names if dtype[n].base.kind in "ui"]
    assert floats and ints
    rec = struct.zeros()
    for name in ints:  # all ones: a float NaN's bit pattern
        rec[name] = np.iinfo(dtype[name].base).max
    assert finite_in_float32(rec, "test") is rec
    for name in floats:
        for bad in (np.nan, np.inf, -np.inf):
            r = rec.copy()
            flat = r[name].reshape(-1)
            flat[-1] = bad  # the field's last element: the mask covers the whole field
            r[name] = flat.reshape(r[name].shape)
            with pytest.raises(ConfigError, match=f"the test uniform's {name} is not finite"):
                finite_in_float32(r, "test")
