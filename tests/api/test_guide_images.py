"""docs/make_guide_images.py (the guide's pictures) runs end to end; here at a tiny size."""

import sys
from pathlib import Path

import numpy as np
import pytest

DOCS = Path(__file__).resolve().parents[2] / "docs"


@pytest.mark.gpu
def test_the_guide_script_makes_every_picture(tmp_path):
    import imageio.v3 as iio

    sys.path.insert(0, str(DOCS))
    try:
        import make_guide_images
    finally:
        sys.path.remove(str(DOCS))
    assert make_guide_images.main(["--size", "64x36", "--out", str(tmp_path), "--fast"]) == 0
    for name in ("helmet", "trimesh", "points", "outputs", "intrinsics", "transparent"):
        img = iio.imread(tmp_path / f"{name}.png")
        assert img.shape[:2] == ((72, 192) if name == "outputs" else (36, 64)), name
        shown = img[..., 3] > 0 if img.shape[-1] == 4 else np.ones(img.shape[:2], bool)
        assert img[..., :3][shown].mean() > 20, name
    assert (iio.imread(tmp_path / "transparent.png")[..., 3] == 0).any()  # RGBA, background transparent
    referenced = set(__import__("re").findall(r"\(guide/(\w+)\.png\)", (DOCS / "guide.md").read_text()))
    assert referenced == {p.stem for p in (DOCS / "guide").glob("*.png")}  # the guide shows every picture
