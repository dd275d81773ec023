"""benzin.cache: the folder follows BENZIN_CACHE / the platform's convention; entries are atomic under
concurrent writers, damaged ones are deleted and rebuilt, and no cache failure reaches the caller."""

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from benzin import cache
from benzin.cache import DiskCache, key_text


def test_cache_dir_conventions(monkeypatch, tmp_path):
    monkeypatch.setenv("BENZIN_CACHE", str(tmp_path / "here"))
    assert cache.cache_dir() == tmp_path / "here"
    for off in ("off", "0", "none", "OFF"):
        monkeypatch.setenv("BENZIN_CACHE", off)
        assert cache.cache_dir() is None
    monkeypatch.delenv("BENZIN_CACHE")
    monkeypatch.setattr(sys, "platform", "linux")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert cache.cache_dir() == tmp_path / "xdg" / "benzin"
    monkeypatch.delenv("XDG_CACHE_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert cache.cache_dir() == tmp_path / "home" / ".cache" / "benzin"
    monkeypatch.setattr(sys, "platform", "darwin")
    assert cache.cache_dir() == tmp_path / "home" / "Library" / "Caches" / "benzin"
    monkeypatch.setattr(sys, "platform", "win32")
    monkeypatch.setenv("LOCALAPPDATA", str(tmp_path / "local"))
    assert cache.cache_dir() == tmp_path / "local" / "benzin" / "Cache"


def test_round_trip_and_disabled(tmp_path, monkeypatch):
    c = DiskCache("t", root=tmp_path)
    key = key_text("k", 1, (2, 3))
    assert c.get(key) is None and c.misses == 1
    assert c.put(key, b"payload")
    assert c.get(key) == b"payload" and c.hits == 1
    assert c.put_arrays(key_text("a"), {"x": np.arange(5.0), "n": np.int64(3)})
    arrays = c.get_arrays(key_text("a"))
    assert np.array_equal(arrays["x"], np.arange(5.0)) and int(arrays["n"]) == 3
    monkeypatch.setenv("BENZIN_CACHE", "off")
    off = DiskCache("t")
    assert off.folder is None and not off.put(key, b"x") and off.get(key) is None


@pytest.mark.parametrize("damage", ["truncate", "flip", "magic", "empty", "other_key"])
def test_a_damaged_entry_is_a_miss_and_is_deleted(tmp_path, damage):
    c = DiskCache("t", root=tmp_path)
    key = key_text("entry")
    c.put(key, bytes(range(256)) * 8)
    path = c.path(key)
    raw = path.read_bytes()
    if damage == "truncate":
        raw = raw[:-100]
    elif damage == "flip":
        raw = raw[:-5] + bytes([raw[-5] ^ 0xFF]) + raw[-4:]
    elif damage == "magic":
        raw = b"XXXX" + raw[4:]
    elif damage == "empty":
        raw = b""
    else:  # a whole, valid entry of another key under this name (a hash collision, a copied file)
        c.put(key_text("another"), b"other")
        raw = c.path(key_text("another")).read_bytes()
    path.write_bytes(raw)
    assert c.get(key) is None
    assert not path.exists() and c.rebuilt == 1
    assert c.put(key, b"fresh") and c.get(key) == b"fresh"


def test_unwritable_folder_is_not_fatal(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    c = DiskCache("t", root=blocker)  # the namespace folder cannot be made under a file
    assert c.put(key_text("k"), b"x") is False
    assert c.get(key_text("k")) is None


def test_concurrent_writers_never_show_a_torn_entry(tmp_path):
    """Four processes rewrite one key 40 times each with their own 2 MB payload while this process
    reads it: every read is a miss or one writer's whole payload."""
    writer = textwrap.dedent(f"""
        import sys
        from benzin.cache import DiskCache, key_text
        c = DiskCache("t", root=r"{tmp_path}")
        payload = bytes([int(sys.argv[1])]) * (2 << 20)
        for _ in range(40):
            assert c.put(key_text("shared"), payload)
    """)
    env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[1]))
    procs = [subprocess.Popen([sys.executable, "-c", writer, str(i)], env=env) for i in range(1, 5)]
    c = DiskCache("t", root=tmp_path)
    while any(p.poll() is None for p in procs):
        got = c.get(key_text("shared"))
        if got is not None:
            assert len(got) == 2 << 20 and got == bytes([got[0]]) * len(got)
    assert all(p.wait() == 0 for p in procs)
    assert c.rebuilt == 0  # never a damaged file, only whole ones
    assert c.get(key_text("shared")) is not None
    assert not list((tmp_path / "t").rglob("*.tmp"))  # no temporary file left behind


def test_a_bounded_namespace_evicts_the_least_recently_used(tmp_path):
    c = DiskCache("t", root=tmp_path)
    keys = [key_text("k", i) for i in range(4)]
    c.put(keys[0], bytes(1000))
    c.max_bytes = 3 * c.path(keys[0]).stat().st_size  # room for three entries
    for i, k in enumerate(keys[:3]):
        assert c.put(k, bytes(1000))
        os.utime(c.path(k), (1000.0 + i, 1000.0 + i))  # written in order, seconds apart
    assert c.get(keys[0]) is not None  # a hit: now the most recently used
    stale = c.path(keys[0]).parent / ".dead.tmp"
    stale.write_bytes(b"x")
    os.utime(stale, (1.0, 1.0))  # a writer killed mid-write long ago
    assert c.put(keys[3], bytes(1000))
    assert c.get(keys[1]) is None and c.evicted == 1  # the oldest untouched one went
    assert all(c.get(k) is not None for k in (keys[0], keys[2], keys[3]))
    assert not stale.exists()


def test_entries_with_a_blake2b_digest_are_still_read(tmp_path):
    import json
    import struct

    from benzin.cache import MAGIC, digest

    c = DiskCache("t", root=tmp_path)
    key, payload = key_text("old"), b"older entry"
    header = json.dumps({"key": key, "size": len(payload), "blake2b": digest(payload)}).encode()
    c.path(key).parent.mkdir(parents=True)
    c.path(key).write_bytes(MAGIC + struct.pack("<I", len(header)) + header + payload)
    assert c.get(key) == payload
    header = json.dumps({"key": key, "size": len(payload)}).encode()  # no digest at all: damaged
    c.path(key).write_bytes(MAGIC + struct.pack("<I", len(header)) + header + payload)
    assert c.get(key) is None and c.rebuilt == 1


def test_an_entry_numpy_could_unpack_huge_is_refused(tmp_path):
    """A digest-valid entry of compressed arrays (a zip bomb: small file, huge array) is a miss, deleted, and
    a file larger than a bounded namespace is not read at all."""
    import io as _io

    c = DiskCache("t", root=tmp_path)
    buf = _io.BytesIO()
    np.savez_compressed(buf, x=np.zeros(1 << 22, np.uint8))  # 4 MiB of zeros in a few kB
    key = key_text("bomb")
    assert c.put(key, buf.getvalue()) and c.path(key).stat().st_size < 100_000
    assert c.get_arrays(key) is None and not c.path(key).exists() and c.rebuilt == 1
    bounded = DiskCache("b", root=tmp_path, max_bytes=1000)
    assert not bounded.put(key_text("big"), bytes(600))  # over half the bound: not kept
    bounded.path(key_text("big")).parent.mkdir(parents=True)
    bounded.path(key_text("big")).write_bytes(bytes(5000))  # a foreign file of more than the bound
    assert bounded.get(key_text("big")) is None and not bounded.path(key_text("big")).exists()
