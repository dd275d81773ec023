"""The batch on a local Ray cluster started here (2 CPUs: two lavapipe workers): the small job gives
the same bytes as the local run, and a worker killed mid-shard costs nothing but a retry."""

import pytest

ray = pytest.importorskip("ray", reason="the [cluster] extra (ray) is not installed")

pytestmark = pytest.mark.gpu

KILL_FOLDER = "kill-one-worker"


@pytest.fixture(scope="module")
def cluster():
    def arm_worker_kill():
        """In every Ray worker: the third file renamed into a folder named KILL_FOLDER kills its
        process (SIGKILL, before the rename) once per test run, claimed by an O_EXCL marker file."""
        import os as _os
        import signal as _signal

        real, count = _os.replace, [0]

        def replace(src, dst, *args, **kwargs):
            d = str(dst)
            if "kill-one-worker" in d:
                count[0] += 1
                if count[0] == 3:
                    root = d[: d.index("kill-one-worker") + len("kill-one-worker")]
                    try:
                        _os.close(_os.open(_os.path.join(root, "killed"), _os.O_CREAT | _os.O_EXCL | _os.O_WRONLY))
                    except FileExistsError:
                        pass
                    else:
                        _os.kill(_os.getpid(), _signal.SIGKILL)
            return real(src, dst, *args, **kwargs)

        _os.replace = replace

    ray.init(address="local", num_cpus=2, include_dashboard=False, log_to_driver=False,
             runtime_env={"worker_process_setup_hook": arm_worker_kill})
    yield
    ray.shutdown()


def test_ray_gives_the_same_files_as_the_local_run(cluster, local_run, small_job, bt, tmp_path):
    from benzin.batch import run

    out = tmp_path / "ray"
    res = run(small_job, output=out, ray="", progress=False)
    assert res.exit_code == 0 and res.frames_rendered == 12 and res.models_done == 3 and res.retries == 0, res.to_dict()
    bt.check_complete(out)
    assert bt.tree_hashes(out) == bt.tree_hashes(local_run[0])
    assert not list((out / "_shards").glob("*.jsonl"))  # every shard log merged


def test_a_worker_killed_mid_shard_is_retried(cluster, local_run, small_job, bt, tmp_path):
    from benzin.batch import run
    from benzin.batch.manifest import read_records

    out = tmp_path / KILL_FOLDER
    res = run(small_job, output=out, ray="", progress=False)
    assert (out / "killed").exists(), "no worker was killed: the test did not test anything"
    assert res.exit_code == 0 and res.models_done == 3 and not res.failed and res.retries == 1, res.to_dict()
    (out / "killed").unlink()
    bt.check_complete(out)  # every frame exactly once, every file intact, no temp file left
    assert bt.tree_hashes(out) == bt.tree_hashes(local_run[0])
    assert not [r for r in read_records(out / "manifest.jsonl") if r["kind"] == "failed"]
