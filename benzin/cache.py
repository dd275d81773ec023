"""benzin's on-disk cache: where it lives, and entries that are atomic, checked, and never fatal.

Location (``cache_dir``): ``$BENZIN_CACHE`` when set (``off``/``0``/``none`` disables the cache),
else the platform's user cache folder -- ``$XDG_CACHE_HOME/benzin`` or ``~/.cache/benzin`` on Linux,
``~/Library/Caches/benzin`` on macOS, ``%LOCALAPPDATA%\\benzin\\Cache`` on Windows (the XDG base
directory spec and the platforms' conventions; the dozen lines are here rather than a new dependency
on ``platformdirs``, which the GPU hosts' package kit lacks). Layout::

    <cache>/wgsl/ab/ab12....bzc        preprocessed WGSL + line map (gpu/shaders.py)
    <cache>/env/cd/cd34....bzc         prefiltered environment cubes + SH (render/environment/disk.py)
    <cache>/images/ef/ef56....bzc      decoded glTF images (scene/gltf/image_cache.py; size-bounded)
    <cache>/texture-levels/...         their resized mip chains (render/extraction/texture_levels.py; bounded)
    <cache>/wgpu-ffi/01/0123....bzc     wgpu-py's header parsed into cffi type tables (gpu/wgpu_ffi.py; bounded)
    <cache>/driver/nvidia, driver/mesa the drivers' own shader/pipeline caches (gpu/driver_cache.py)

An entry file is ``BZC1`` + a JSON header (the full key, the payload's length and SHA-256 digest; entries of
earlier versions carry a BLAKE2b one, still read) + the payload (SHA-256: 3x BLAKE2b's speed where the CPU
has SHA instructions, and a warm texture load checks ~100 MB). ``put`` writes a temporary file beside the
entry and ``os.replace``-s it into place, so concurrent processes only ever see a whole old or a whole new
entry (two writers of one key both write valid data; the last rename wins). ``get`` checks magic, key,
length and digest: a torn, truncated or foreign file is deleted and reported as a miss, so the caller
rebuilds it. No cache error (read-only disk, full disk, permissions) ever reaches the caller. A namespace
made with ``max_bytes`` stays under it: after each write the least recently used entries (a hit refreshes an
entry's mtime) are deleted, with temporary files older than an hour (a writer killed mid-write);
it keeps no entry over half the bound, and reads no file over the bound. The digest
finds damage, not forgery: whoever can write the cache folder can also write the drivers' shader caches in
it; callers still check what an entry decodes to (shapes, dtypes) before using it, and ``get_arrays``
refuses compressed or oversized members (a small file that would unpack to a huge array).
"""

from __future__ import annotations

import hashlib
import io
import json
import logging
import os
import re
import stat
import struct
import sys
import tempfile
import time
import zipfile
from pathlib import Path

import numpy as np

_log = logging.getLogger(__name__)
MAGIC = b"BZC1"
VERSION = 1  # bump when an entry's meaning changes: old entries then simply miss
OFF_VALUES = ("0", "off", "none", "false", "no")  # an environment switch's "off" (BENZIN_CACHE, BENZIN_WGPU_FFI)


def cache_dir() -> Path | None:
    """The cache root, or None when ``BENZIN_CACHE`` disables it."""
    env = os.environ.get("BENZIN_CACHE")
    if env is not None and env.strip():
        return None if env.strip().lower() in OFF_VALUES else Path(env).expanduser()
    home = Path.home()
    if sys.platform == "win32":
        return Path(os.environ.get("LOCALAPPDATA") or home / "AppData" / "Local") / "benzin" / "Cache"
    if sys.platform == "darwin":
        return home / "Library" / "Caches" / "benzin"
    return Path(os.environ.get("XDG_CACHE_HOME") or home / ".cache") / "benzin"


def key_text(*parts) -> str:
    """A cache key as canonical text (what is stored and compared; its hash names the file)."""
    return json.dumps([VERSION, *parts], sort_keys=True, separators=(",", ":"), default=str)


def digest(data: bytes) -> str:
    return hashlib.blake2b(data, digest_size=20).hexdigest()


def content_digest(data) -> str:
    """SHA-256 of a bytes-like object (a numpy array's buffer too): large content keys and payload checks."""
    return hashlib.sha256(memoryview(data).cast("B")).hexdigest()


# the payload digests an entry header may name (first: what ``put`` writes)
_PAYLOAD_DIGESTS = {"sha256": content_digest, "blake2b": digest}
STALE_TMP_S = 3600.0


def file_digest(path) -> tuple[str, int]:
    """(``digest`` of a file's bytes, its size), read in 1 MiB blocks (an 8k HDRI is not held in memory)."""
    h, size = hashlib.blake2b(digest_size=20), 0
    with open(path, "rb") as f:
        while block := f.read(1 << 20):
            h.update(block)
            size += len(block)
    return h.hexdigest(), size


class DiskCache:
    """One namespace of the cache (``wgsl``, ``env``, ``images``, ``texture-levels``): ``get(key) -> bytes | None``,
    ``put(key, bytes)``;
    ``max_bytes``: the namespace's size bound (None: unbounded)."""

    def __init__(self, namespace: str, root: Path | None = None, max_bytes: int | None = None):
        self.namespace = namespace
        self._root = root
        self.max_bytes = max_bytes
        self.hits = self.misses = self.writes = self.rebuilt = self.evicted = 0

    @property
    def folder(self) -> Path | None:
        root = self._root if self._root is not None else cache_dir()
        return None if root is None else Path(root) / self.namespace

    def path(self, key: str) -> Path | None:
        folder = self.folder
        if folder is None:
            return None
        h = digest(key.encode())
        return folder / h[:2] / f"{h}.bzc"

    def get(self, key: str) -> bytes | None:
        path = self.path(key)
        if path is None:
            return None
        try:
            raw = _read_bounded(path, self.max_bytes)
        except OSError:
            self.misses += 1
            return None
        payload = _unpack(raw, key)
        if payload is None:
            self.rebuilt += 1
            _log.warning("benzin cache: %s is damaged or foreign; rebuilding it", path)
            try:
                path.unlink()
            except OSError:
                pass
            self.misses += 1
            return None
        self.hits += 1
        if self.max_bytes is not None:
            try:
                os.utime(path)  # recently used: evicted last
            except OSError:
                pass
        return payload

    def entry_size(self, key: str) -> int | None:
        """The size in bytes of ``key``'s entry file (unread, unchecked), None without one: a caller may
        weigh an entry against its own budget before reading it."""
        path = self.path(key)
        try:
            st = None if path is None else path.lstat()
        except OSError:
            return None
        return st.st_size if st is not None and stat.S_ISREG(st.st_mode) else None

    def put(self, key: str, payload: bytes) -> bool:
        path = self.path(key)
        if path is None or (self.max_bytes is not None and len(payload) > self.max_bytes // 2):
            return False  # (an entry over half the bound would evict nearly everything, every time)
        header = json.dumps({"key": key, "size": len(payload), "sha256": content_digest(payload)}).encode()
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem[:8]}.", suffix=".tmp")
            try:
                with os.fdopen(fd, "wb") as f:
                    f.write(MAGIC + struct.pack("<I", len(header)) + header)
                    f.write(payload)
                os.replace(tmp, path)
            except BaseException:
                try:
                    os.unlink(tmp)
                except OSError:
                    pass
                raise
        except OSError as exc:
            _log.warning("benzin cache: cannot write %s (%s); continuing without it", path, exc)
            return False
        self.writes += 1
        if self.max_bytes is not None:
            self._evict(path)
        return True

    def _evict(self, keep: Path) -> None:
        """Delete least recently used entries (never ``keep``, just written) until under ``max_bytes``.
        Only what ``put`` makes is counted or deleted (``<2 hex>/<40 hex>.bzc`` and its temporary files, regular
        files, symlinks not followed): a cache folder pointed at a folder of the user's own files deletes none."""
        entries, total, now = [], 0, time.time()
        try:
            subs = [e for e in os.scandir(self.folder) if _SUB.fullmatch(e.name) and e.is_dir(follow_symlinks=False)]
        except OSError:
            return
        for sub in subs:
            try:
                files = list(os.scandir(sub.path))
            except OSError:
                continue
            for e in files:
                entry, tmp = _ENTRY.fullmatch(e.name), _TMP.fullmatch(e.name)
                if not (entry or tmp):
                    continue
                try:
                    st = e.stat(follow_symlinks=False)
                except OSError:
                    continue  # (another process evicted it meanwhile)
                if not stat.S_ISREG(st.st_mode):
                    continue
                if tmp:
                    if now - st.st_mtime > STALE_TMP_S:
                        _unlink(e.path)
                    continue
                total += st.st_size
                if e.path != str(keep):
                    entries.append((st.st_mtime, st.st_size, e.path))
        for _, size, p in sorted(entries):
            if total <= self.max_bytes:
                break
            if _unlink(p):
                total -= size
                self.evicted += 1

    # --- numpy arrays (np.savez: no pickles are ever loaded from the cache) -----------------------
    def get_arrays(self, key: str, names=None) -> dict | None:
        """The arrays ``put_arrays`` kept under ``key``, or None. ``names``: the arrays the caller expects; an
        entry with others is refused before any array is read."""
        payload = self.get(key)
        if payload is None:
            return None
        try:
            buf = io.BytesIO(payload)
            _check_archive(payload, buf, names)
            buf.seek(0)
            with np.load(buf, allow_pickle=False) as z:
                return {k: z[k] for k in z.files}
        except Exception:  # noqa: BLE001  (a valid digest of a payload numpy cannot read: rebuild)
            path = self.path(key)
            _log.warning("benzin cache: %s holds no readable arrays; rebuilding it", path)
            self.rebuilt += 1
            try:
                path.unlink()
            except OSError:
                pass
            return None

    def put_arrays(self, key: str, arrays: dict) -> bool:
        buf = io.BytesIO()
        np.savez(buf, **arrays)
        return self.put(key, buf.getvalue())


_SUB = re.compile(r"[0-9a-f]{2}")
_ENTRY = re.compile(r"[0-9a-f]{40}\.bzc")
_TMP = re.compile(r"\.[0-9a-f]{8}\..+\.tmp")  # put's mkstemp names
MAX_MEMBERS = 64  # put_arrays' entries hold a handful of arrays (a mip chain: <= 15)


def _read_bounded(path: Path, max_bytes: int | None) -> bytes:
    """A regular file's bytes, or b"" when it is larger than ``max_bytes`` (not ours; never read into memory)."""
    with open(path, "rb") as f:
        st = os.fstat(f.fileno())
        if not stat.S_ISREG(st.st_mode) or (max_bytes is not None and st.st_size > max_bytes):
            return b""
        raw = f.read(st.st_size + 1 if max_bytes is None else max_bytes + 1)  # (a file growing meanwhile: cut)
    return b"" if max_bytes is not None and len(raw) > max_bytes else raw


def _check_archive(payload, buf, names) -> None:
    """Raise unless ``payload`` is a zip as np.savez writes it: at most MAX_MEMBERS stored (uncompressed) members
    whose bytes lie side by side inside the payload, no two overlapping (overlapping members would let a small
    file unpack to many times its size), named ``names`` when given. Checked from the end record first, so
    a forged directory of millions of entries is never parsed."""
    eocd = payload[-22:]
    if len(eocd) != 22 or eocd[:4] != b"PK\x05\x06" or struct.unpack("<H", eocd[10:12])[0] > MAX_MEMBERS:
        raise ValueError("not a small zip archive")
    with zipfile.ZipFile(buf) as zf:
        infos = zf.infolist()
    if names is not None and sorted(i.filename for i in infos) != sorted(f"{n}.npy" for n in names):
        raise ValueError("unexpected members")
    end = 0
    for i in sorted(infos, key=lambda i: i.header_offset):
        if i.compress_type != zipfile.ZIP_STORED or i.file_size != i.compress_size or i.header_offset < end:
            raise ValueError("compressed or overlapping member")
        end = i.header_offset + 30 + len(i.filename.encode()) + i.file_size  # (+ its extra field, >= 0)
    if end > len(payload) or sum(i.file_size for i in infos) > len(payload):
        raise ValueError("members larger than the archive")


def _unlink(path) -> bool:
    try:
        os.unlink(path)
        return True
    except OSError:
        return False


def _unpack(raw: bytes, key: str) -> bytes | None:
    try:
        if raw[:4] != MAGIC:
            return None
        (n,) = struct.unpack("<I", raw[4:8])
        header = json.loads(raw[8:8 + n])
        payload = memoryview(raw)[8 + n:]
        if header.get("key") != key or header.get("size") != len(payload):
            return None
        name = next((k for k in _PAYLOAD_DIGESTS if k in header), None)
        if name is None or header[name] != _PAYLOAD_DIGESTS[name](payload):
            return None
        return payload.tobytes()
    except Exception:  # noqa: BLE001  (any malformed header is a damaged entry)
        return None
