"""benzin.cache: the folder follows BENZIN_CACHE / the platform's convention; entries are atomic under
concurrent writers, damaged ones are deleted and rebuilt, and no cache failure reaches the caller."""

import io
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
    stale = c.path(keys[0]).parent / f".{c.path(keys[0]).stem[:8]}.k1ll3d.tmp"  # as put's mkstemp names them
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


def test_eviction_deletes_only_its_own_entries(tmp_path):
    """A cache folder pointed at the user's own files (BENZIN_CACHE=~/project with an images/ folder):
    eviction counts and deletes only ``<2 hex>/<40 hex>.bzc`` regular files, follows no symlink."""
    outside = tmp_path / "thesis"
    outside.mkdir()
    (outside / "thesis.tex").write_bytes(bytes(5000))
    ns = tmp_path / "root" / "t"
    (ns / "holiday").mkdir(parents=True)
    (ns / "holiday" / "p0.jpg").write_bytes(bytes(5000))
    (ns / "ab").mkdir()
    (ns / "ab" / "notes.txt").write_bytes(bytes(5000))
    os.symlink(outside, ns / "cd")
    c = DiskCache("t", root=tmp_path / "root", max_bytes=4000)
    for i in range(4):
        assert c.put(key_text("k", i), bytes(1000))
    assert c.evicted >= 1
    assert (outside / "thesis.tex").exists() and (ns / "holiday" / "p0.jpg").exists()
    assert (ns / "ab" / "notes.txt").exists()


def _nested_members_zip(n=8, bulk=1 << 16) -> bytes:
    """A zip of ``n`` stored members nested in each other: member i's data is its .npy header followed by every
    later member (local headers included) and a shared bulk, so n arrays of ~``bulk`` bytes come from one file
    of ~``bulk`` bytes. Each member on its own is stored and no bigger than the file."""
    import struct
    import zlib

    from numpy.lib import format as npf

    def npy_header(nbytes):
        b = io.BytesIO()
        npf.write_array_header_1_0(b, {"descr": "|u1", "fortran_order": False, "shape": (nbytes,)})
        return b.getvalue()

    names = [f"a{i:03d}.npy".encode() for i in range(n)]
    tail, datas = bytes(bulk), [None] * n
    for i in reversed(range(n)):
        datas[i] = npy_header(len(tail)) + tail  # the array: the whole tail after its header
        tail = struct.pack("<IHHHHHIIIHH", 0x04034B50, 20, 0, 0, 0, 0, zlib.crc32(datas[i]), len(datas[i]),
                           len(datas[i]), len(names[i]), 0) + names[i] + datas[i]
    blob, cd, pos = tail, b"", 0
    for i in range(n):
        cd += struct.pack("<IHHHHHHIIIHHHHHII", 0x02014B50, 20, 20, 0, 0, 0, 0, zlib.crc32(datas[i]), len(datas[i]),
                          len(datas[i]), len(names[i]), 0, 0, 0, 0, 0, pos) + names[i]
        pos += 30 + len(names[i]) + len(datas[i]) - (len(datas[i + 1]) + 30 + len(names[i + 1]) if i + 1 < n else 0)
    return blob + cd + struct.pack("<IHHHHIIH", 0x06054B50, 0, 0, n, n, len(cd), len(blob), 0)


def test_overlapping_zip_members_are_refused(tmp_path):
    """A digest-valid entry of nested stored members (n arrays from one bulk: a small file that would load as
    many times its size; numpy reads it, checked below) is refused before numpy reads anything, as is an entry
    with other members than the caller expects."""
    import zipfile

    c = DiskCache("t", root=tmp_path)
    assert c.put_arrays(key_text("ok"), {"a": np.arange(1000, dtype=np.uint8)})
    assert set(c.get_arrays(key_text("ok"), names=("a",))) == {"a"}
    assert c.get_arrays(key_text("ok"), names=("b",)) is None and c.rebuilt == 1
    bomb = _nested_members_zip()
    with np.load(io.BytesIO(bomb)) as z:  # what it would be without the check: 8 arrays of 64 KiB+ each
        assert sum(z[k].nbytes for k in z.files) > 7 * len(bomb)
    assert all(i.compress_type == zipfile.ZIP_STORED for i in zipfile.ZipFile(io.BytesIO(bomb)).infolist())
    assert c.put(key_text("bomb"), bomb)
    assert c.get_arrays(key_text("bomb")) is None and c.rebuilt == 2
