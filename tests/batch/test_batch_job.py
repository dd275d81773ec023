"""The job file: schema and semantic validation, one clear error naming the JSON path per bad job."""

import json
import os

import pytest

from benzin.batch import load_job, parse_job
from benzin.errors import ConfigError


def bad(models_dir, bt, **changes) -> str:
    path = bt.write_job(models_dir, "bad.json", **changes)
    with pytest.raises(ConfigError) as info:
        load_job(path)
    return str(info.value)


def test_small_job_parses(small_job, models_dir):
    job = load_job(small_job)
    assert [m.key for m in job.models] == ["box", "sphere", "helmet"]
    assert job.size == (64, 64) and job.cameras.fixed_count() == 4
    assert [(o.name, o.format) for o in job.outputs] == [("color", "png"), ("hdr", "exr")]
    assert job.output == models_dir / "out" and job.lighting[0].env.endswith("venice_sunset_1k.hdr")
    assert job.fingerprint_hash() == load_job(small_job).fingerprint_hash()


@pytest.mark.parametrize("changes, path, words", [
    ({"outputs": ["color", "colour"]}, "$.outputs[1]", "unknown output 'colour' (did you mean 'color'?)"),
    ({"outputs": {"color": "png", "normals": "npz"}}, "$.outputs", "unknown output 'normals' (did you mean 'normal'?)"),
    ({"outputs": {"depth": "png"}}, "$.outputs.depth", "'png'"),
    ({"models": ["box.glb", "missing.glb"]}, "$.models[1]", "missing.glb not found"),
    ({"models": ["nothing/*.glb"]}, "$.models[0]", "matches no model files"),
    ({"size": -64}, "$.size", "-64 is less than the minimum of 1"),
    ({"size": [64, 0]}, "$.size[1]", "0 is less than the minimum of 1"),
    ({"cameras": {"type": "orbit", "view": 4}}, "$.cameras", "unknown key 'view' (did you mean 'views'?)"),
    ({"cameras": {"type": "random", "count": 3, "distance": [2.0, 1.0]}}, "$.cameras.distance", "low <= high"),
    ({"cameras": {"type": "spiral"}}, "$.cameras.type", "unknown value 'spiral'"),
    ({"lighting": [{"env": "nowhere.hdr"}]}, "$.lighting[0].env", "nowhere.hdr not found"),
    ({"render": {"tonemap": "filmic"}}, "$.render.tonemap", "unknown value 'filmic'"),
    ({"antialias": "msaa"}, "$.antialias", "unknown value 'msaa'"),
    ({"ouput": "x"}, "$", "unknown key 'ouput' (did you mean 'output'?)"),
])
def test_bad_job_names_the_json_path(models_dir, bt, changes, path, words):
    message = bad(models_dir, bt, **changes)
    assert message.startswith(f"{models_dir / 'bad.json'}: {path}: "), message
    assert words in message, message
    assert "\n" not in message


def test_unwritable_output_folder(models_dir, bt, tmp_path):
    (tmp_path / "a_file").write_text("x")
    for out, words in ((tmp_path / "a_file" / "dataset", "is not a folder"), (tmp_path / "a_file", "is not a folder"),
                       ("/proc/benzin-batch-test", "cannot write to /proc")):
        message = bad(models_dir, bt, output=str(out))
        assert "$.output: " in message and words in message, message
    if os.geteuid() != 0:  # root may write anywhere: the /proc case above is the one that holds for it
        ro = tmp_path / "ro"
        ro.mkdir(mode=0o500)
        assert "cannot write to" in bad(models_dir, bt, output=str(ro / "out"))


def test_bad_job_on_the_command_line_is_one_line(models_dir, bt, capsys):
    from benzin.cli import main

    path = bt.write_job(models_dir, "bad.json", outputs=["color", "colour"])
    assert main(["batch", str(path), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("benzin batch: error: ") and "$.outputs[1]" in err[0]
    assert not (models_dir / "out-bad").exists()


def test_models_from_globs_and_folders_get_unique_keys(tmp_path):
    import shutil

    from benzin.render.api.default_scene import asset_path

    for sub in ("a", "b"):
        (tmp_path / sub).mkdir()
        shutil.copy(asset_path("DamagedHelmet.glb"), tmp_path / sub / "helmet.glb")
    (tmp_path / "b" / "notes.txt").write_text("not a model")
    job = parse_job({"models": ["a", "b/*"], "output": "out"}, tmp_path, "j.json")
    keys = [m.key for m in job.models]
    assert len(keys) == 2 and len(set(keys)) == 2 and all(k.startswith("helmet-") for k in keys)
    again = parse_job({"models": ["b/*", "a"], "output": "out"}, tmp_path, "j.json")
    assert {m.path: m.key for m in again.models} == {m.path: m.key for m in job.models}  # keys follow the file


def test_schema_is_printable(capsys):
    from benzin.cli import main

    assert main(["batch", "--schema"]) == 0
    schema = json.loads(capsys.readouterr().out)
    assert schema["required"] == ["models", "output"]
    assert set(schema["properties"]["outputs"]["else"]["properties"]) == {
        "color", "hdr", "depth", "range", "normal", "normal_camera", "albedo", "roughness", "metallic", "instance",
        "semantic", "alpha"}


def test_random_lighting_is_seeded_per_model_and_in_range(small_job, bt, models_dir):
    from benzin.batch.lighting import variants_for
    from benzin.render.api.default_scene import asset_path

    sky = str(asset_path("venice_sunset_1k.hdr"))
    path = bt.write_job(models_dir, "lit.json", lighting={"random": {
        "count": 50, "seed": 3, "envs": [sky, None], "env_rotation_deg": [-90, 90], "env_intensity": [0.5, 2.0]}})
    job = load_job(path)
    a, b = variants_for(job, "box"), variants_for(job, "sphere")
    assert a == variants_for(load_job(path), "box") and a != b and len(a) == 50
    assert {v.env for v in a} == {sky, None}
    assert all(-90 <= v.env_rotation_deg <= 90 and 0.5 <= v.env_intensity <= 2.0 for v in a + b)
    assert max(v.env_rotation_deg for v in a) - min(v.env_rotation_deg for v in a) > 90


def test_ray_placement_follows_the_cluster(small_job):
    from benzin.batch.cluster import placement

    job = load_job(small_job)
    assert placement(job, {"GPU": 8.0, "CPU": 64.0}) == ({"num_gpus": 1.0, "num_cpus": 1.0}, 8)
    assert placement(job, {"CPU": 2.0}) == ({"num_cpus": 1.0}, 2)
    from dataclasses import replace

    from benzin.batch.job import Cluster

    wide = replace(job, cluster=Cluster(num_cpus=4.0, workers=None))
    assert placement(wide, {"CPU": 16.0}) == ({"num_cpus": 4.0}, 4)
