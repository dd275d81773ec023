"""Every Python block of README.md runs as written and makes a well-exposed picture.

The blocks use the bundled DamagedHelmet and sky under the names the README gives them (copied
into a scratch folder that becomes the working directory). A picture is every PNG a block writes
and every (H, W, 4) uint8 array it leaves in its namespace (or in a dict there): its mean sRGB
value must be between 40/255 and 230/255 -- not black, not blown out (the issue measured 4/255).
"""

import re
import shutil
from pathlib import Path

import numpy as np
import pytest

README = Path(__file__).resolve().parents[2] / "README.md"
BLOCKS = re.findall(r"```python\n(.*?)```", README.read_text(), re.S)


def _pictures(namespace, folder):
    import imageio.v3 as iio

    for p in sorted(Path(folder).rglob("*.png")):
        yield str(p.name), iio.imread(p)
    for name, v in namespace.items():
        for key, a in (v.items() if isinstance(v, dict) else [(None, v)]):
            if isinstance(a, np.ndarray) and a.dtype == np.uint8 and a.ndim == 3 and a.shape[2] == 4:
                yield f"{name}[{key!r}]" if key else name, a


def test_the_readme_has_python_blocks():
    assert len(BLOCKS) >= 2


@pytest.mark.gpu
@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_readme_block_makes_a_well_exposed_picture(index, tmp_path, monkeypatch):
    from benzin.render.api.default_scene import asset_path

    shutil.copy(asset_path("DamagedHelmet.glb"), tmp_path / "DamagedHelmet.glb")
    shutil.copy(asset_path("venice_sunset_1k.hdr"), tmp_path / "sky.hdr")
    monkeypatch.chdir(tmp_path)
    namespace = {}
    exec(compile(BLOCKS[index], f"README.md python block {index}", "exec"), namespace)
    pictures = [(n, a) for n, a in _pictures(namespace, tmp_path) if n != "instance.png"]  # ids: not a picture
    assert pictures, "the block made no picture"
    for name, a in pictures:
        mean = float(a[..., :3].mean())
        print(f"\n{name}: mean {mean:.1f}/255")
        assert 40 < mean < 230, f"{name}: mean sRGB {mean:.1f}/255"
