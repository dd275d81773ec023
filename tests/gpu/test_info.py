"""``benzin info`` prints the adapters and the chosen one's features and limits."""

import json

from benzin.cli import main


def test_info_full(capsys, device):
    assert main(["info"]) == 0
    out = capsys.readouterr().out
    assert "adapter(s)" in out and "chosen:" in out and device.name in out
    assert "max-sampled-textures-per-shader-stage" in out and "timestamp-query" in out
    assert "backend=" in out and "driver=" in out


def test_info_short(capsys, device):
    assert main(["info", "--short"]) == 0
    out = capsys.readouterr().out.strip()
    assert out == f"adapter: {device.name} ({device.backend})"


def test_info_json(capsys, device):
    assert main(["info", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["chosen"]["name"] == device.name
    assert data["adapters"] and "max-texture-array-layers" in data["limits"]
    assert isinstance(data["features"]["immediates"], bool)


def test_info_unknown_backend_is_one_clear_line(capsys):
    assert main(["info", "--backend", "nope"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("benzin info: error:") and "nope" in err
