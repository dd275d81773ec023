"""Writers (deterministic encoders, atomic writes) and the manifest (torn lines, merge, resume state)."""

import numpy as np
import pytest

from benzin.batch import manifest as M
from benzin.batch.outputs import OutputSpec
from benzin.batch.writers import clean_temp_files, encode, write_atomic


def test_encoders_are_deterministic_and_round_trip(tmp_path):
    import imageio.v3 as iio

    rng = np.random.default_rng(0)
    hdr = rng.random((8, 6, 3), dtype=np.float32) * 4
    color = rng.integers(0, 256, (8, 6, 3), dtype=np.uint8)
    cases = ((OutputSpec("hdr", "npz"), hdr), (OutputSpec("hdr", "npy"), hdr), (OutputSpec("color", "png"), color),
             (OutputSpec("color", "png16"), color.astype(np.uint16) * 257), (OutputSpec("hdr", "exr"), hdr))
    for spec, a in cases:
        one, two = tmp_path / f"a{spec.extension}", tmp_path / f"b{spec.extension}"
        write_atomic(one, encode(spec, a))
        write_atomic(two, encode(spec, a.copy()))
        assert one.read_bytes() == two.read_bytes(), spec
    write_atomic(tmp_path / "h.npz", encode(OutputSpec("hdr", "npz"), hdr))
    assert np.array_equal(np.load(tmp_path / "h.npz")["hdr"], hdr)
    write_atomic(tmp_path / "c.png", encode(OutputSpec("color", "png"), color))
    assert np.array_equal(iio.imread(tmp_path / "c.png"), color)


def test_depth_as_png16_uses_the_scale_and_zero_for_background(tmp_path):
    from PIL import Image

    depth = np.array([[0.5, 1.25], [np.inf, 70.0]], np.float32)  # 70 m does not fit 16 bits of mm
    write_atomic(tmp_path / "d.png", encode(OutputSpec("depth", "png16", scale=0.001), depth))
    back = np.asarray(Image.open(tmp_path / "d.png"))
    assert back.dtype == np.uint16 and back.tolist() == [[500, 1250], [0, 0]]


def test_atomic_write_leaves_nothing_on_failure(tmp_path):
    def broken(path):
        open(path, "wb").write(b"half")
        raise RuntimeError("encoder died")

    with pytest.raises(RuntimeError):
        write_atomic(tmp_path / "x.exr", broken)
    assert list(tmp_path.iterdir()) == []
    (tmp_path / ".y.png.123.tmp").write_bytes(b"left by a killed writer")
    assert clean_temp_files(tmp_path) == 1 and list(tmp_path.iterdir()) == []


def _frame(key, i, root, payload=b"abc"):
    path = root / key / f"{i}.bin"
    path.parent.mkdir(parents=True, exist_ok=True)
    n, sha = write_atomic(path, payload)
    return {"kind": "frame", "frame": f"{key}/{i:06d}", "model": key, "index": i, "view": i, "lighting": 0,
            "files": {"color": {"path": f"{key}/{i}.bin", "bytes": n, "sha256": sha}}}


def test_torn_last_line_is_dropped_and_cut(tmp_path):
    log = tmp_path / "manifest.jsonl"
    with M.Manifest(log) as m:
        m.append([_frame("a", 0, tmp_path), _frame("a", 1, tmp_path)])
    with open(log, "ab") as f:
        f.write(b'{"kind": "frame", "frame": "a/0000')  # the crash came mid-line
    assert [r["frame"] for r in M.read_records(log)] == ["a/000000", "a/000001"]
    with M.Manifest(log) as m:  # reopening cuts the torn tail before appending
        m.append([_frame("a", 2, tmp_path)])
    assert [r["frame"] for r in M.read_records(log)] == ["a/000000", "a/000001", "a/000002"]
    log.write_bytes(log.read_bytes().replace(b'"frame": "a/000001"', b'"frame": a/000001'))  # damaged mid-file
    with pytest.raises(Exception, match="manifest.jsonl:2: not a manifest line"):
        M.read_records(log)


def test_state_keeps_only_frames_whose_files_are_intact(tmp_path):
    recs = [_frame("a", i, tmp_path) for i in range(3)] + [{"kind": "model", "model": "a", "frames": 3}]
    with M.Manifest(tmp_path / "manifest.jsonl") as m:
        m.append(recs)
    assert M.load_state(tmp_path).model_complete("a")
    (tmp_path / "a" / "1.bin").write_bytes(b"ab")  # truncated (power loss before the data reached disk)
    (tmp_path / "a" / "2.bin").write_bytes(b"abd")  # same size, other bytes: only --verify sees it
    state = M.load_state(tmp_path)
    assert sorted(state.frames) == ["a/000000", "a/000002"] and not state.model_complete("a")
    assert sorted(M.load_state(tmp_path, verify=True).frames) == ["a/000000"]


def test_merge_logs_each_frame_once(tmp_path):
    shards = tmp_path / "_shards"
    shards.mkdir()
    with M.Manifest(tmp_path / "manifest.jsonl") as m:
        m.append([_frame("a", 0, tmp_path)])
    with M.Manifest(shards / "a.jsonl") as s:  # a retried shard logs frame 0 again, then 1
        s.append([_frame("a", 0, tmp_path), _frame("a", 1, tmp_path), {"kind": "model", "model": "a", "frames": 2}])
    assert M.fold_shards(tmp_path) == 2 and not list(shards.iterdir())
    frames = [r["frame"] for r in M.read_records(tmp_path / "manifest.jsonl") if r["kind"] == "frame"]
    assert frames == ["a/000000", "a/000001"]
    assert M.load_state(tmp_path).model_complete("a")


def test_log_writer_keeps_order_and_reports_a_failed_append(tmp_path):
    from benzin.errors import ConfigError

    log = M.Manifest(tmp_path / "manifest.jsonl")
    writer = M.LogWriter(log)
    writer.start()
    for i in range(200):
        writer.put([{"kind": "model", "model": f"m{i}", "frames": 1}])
    writer.close()
    assert [r["model"] for r in M.read_records(tmp_path / "manifest.jsonl")] == [f"m{i}" for i in range(200)]
    log.close()  # appending to a closed file fails: the error surfaces at close, naming the log
    writer = M.LogWriter(log)
    writer.start()
    writer.put([{"kind": "model", "model": "late", "frames": 1}])
    with pytest.raises(ConfigError, match="cannot append to .*manifest.jsonl"):
        writer.close()


def test_sigterm_stops_like_ctrl_c_and_the_exit_code_says_which():
    import signal

    from benzin.batch.interrupt import Stop, signals_stop
    from benzin.batch.runner import Result

    stop, before = Stop(), signal.getsignal(signal.SIGTERM)
    with signals_stop(stop, quiet=True):
        signal.raise_signal(signal.SIGTERM)
        assert stop.is_set() and stop.signal == signal.SIGTERM
        with pytest.raises(KeyboardInterrupt):  # a second signal aborts at once
            signal.raise_signal(signal.SIGINT)
    assert signal.getsignal(signal.SIGTERM) is before  # the old handlers are back
    assert Result(signal=stop.signal).exit_code == 143 and Result(signal=signal.SIGINT).exit_code == 130
    assert Result(failed={"m": "load: x"}).exit_code == 1 and Result().exit_code == 0
