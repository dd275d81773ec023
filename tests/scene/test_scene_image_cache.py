"""Decoded glTF images come from the disk cache on a second load: same pixels, same checks and budget;
an entry holding anything but an image of the file is decoded again and rewritten."""

import io

import numpy as np
import pytest

from benzin.cache import DiskCache
from benzin.errors import AssetError
from benzin.scene import load_model
from benzin.scene.gltf import image_cache


def _png(pixels) -> bytes:
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(pixels).save(buf, "PNG")
    return buf.getvalue()


@pytest.fixture
def textured(builder, tmp_path, monkeypatch):
    monkeypatch.setenv("BENZIN_CACHE", str(tmp_path / "cache"))
    rng = np.random.default_rng(3)
    pixels = rng.integers(0, 256, (256, 320, 4), dtype=np.uint8)
    (tmp_path / "tex.png").write_bytes(_png(pixels))
    builder.add("images", {"uri": "tex.png"})
    builder.add("textures", {"source": 0})
    builder.add("materials", {"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}})
    builder.triangle_mesh(indices=[0, 1, 2], material=0, TEXCOORD_0=[[0, 0], [1, 0], [0, 1]])
    builder.node(mesh=0)
    return builder.write(tmp_path / "t.gltf"), pixels


def _entry_key(tmp_path):
    return image_cache.image_key((tmp_path / "tex.png").read_bytes())


def test_second_load_reads_the_cache(textured, tmp_path, monkeypatch):
    path, pixels = textured
    first = load_model(path).images[0].pixels
    assert np.array_equal(first, pixels)
    disk = DiskCache("images")
    assert disk.get_arrays(_entry_key(tmp_path)) is not None  # written by the first load
    decodes = []
    import benzin.scene.gltf.images as images

    monkeypatch.setattr(images, "_decode_checked", lambda raw: decodes.append(1))
    second = load_model(path).images[0].pixels
    assert decodes == [] and np.array_equal(second, pixels)


def test_cached_image_still_meets_the_decode_budget(textured, monkeypatch):
    """Refused as without the cache, and the entry is never read into memory first (its file size says the
    budget could not pay for what it may hold)."""
    path, _ = textured
    load_model(path)
    reads = []
    real = DiskCache.get_arrays
    monkeypatch.setattr(DiskCache, "get_arrays", lambda self, *a, **k: reads.append(1) or real(self, *a, **k))
    with pytest.raises(AssetError, match="images/0"):
        load_model(path, max_decoded_bytes=256 * 320 * 4)
    assert reads == []
    assert np.array_equal(load_model(path).images[0].pixels, textured[1]) and reads == [1]  # (a real hit)


@pytest.mark.parametrize("content", ["shape", "dtype", "names"])
def test_a_foreign_entry_is_decoded_again_and_rewritten(textured, tmp_path, content):
    path, pixels = textured
    key = _entry_key(tmp_path)
    bad = {"shape": {"pixels": np.zeros((4, 4, 3), np.uint8)},
           "dtype": {"pixels": np.zeros((256, 320, 4), np.float32)},
           "names": {"pixels": pixels, "extra": np.zeros(1)}}[content]
    DiskCache("images").put_arrays(key, bad)  # a well-formed entry whose arrays are not this image
    assert np.array_equal(load_model(path).images[0].pixels, pixels)
    again = DiskCache("images").get_arrays(key)
    assert set(again) == {"pixels"} and np.array_equal(again["pixels"], pixels)


def test_small_images_are_not_cached(builder, tmp_path, monkeypatch):
    monkeypatch.setenv("BENZIN_CACHE", str(tmp_path / "cache"))
    (tmp_path / "s.png").write_bytes(_png(np.full((8, 8, 4), 7, np.uint8)))
    builder.add("images", {"uri": "s.png"})
    builder.triangle_mesh(indices=[0, 1, 2])
    builder.node(mesh=0)
    load_model(builder.write(tmp_path / "s.gltf"))
    assert not (tmp_path / "cache" / "images").exists()
