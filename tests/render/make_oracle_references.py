"""Regenerate the reference renderer's images in tests/render/oracle/ (128x128; environment cases 64x64).

    BENZIN_SHARED=/work/shared .venv/bin/python tests/render/make_oracle_references.py [--oracle /tmp/oracle] [NAME ...]

Needs the Khronos glTF Sample Renderer set up per ../shared/oracle/README.md (copy, apt chromium,
npm ci). For each model it writes NAME.png (the oracle's image) and NAME.setup.json (the benzin
setup it was rendered with: camera, lights, exposure), which test_render_oracle.py renders benzin with.
LOOK at every PNG before committing it. Generated models (benzin/bench/oracle_models.py) are rebuilt
from their generator, so changing a generator means regenerating its reference.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
OUT = HERE / "oracle"
SIZE = 128
SHARED_MODELS = ("NormalTangentTest", "MetalRoughSpheresNoTextures", "ToyCar")
GENERATED = ("LinearInterpolationTest", "TextureTransformClampTest", "RoughnessExtremesTest", "NormalTangentMirrorUV",
             "ClearcoatTest", "SheenTest", "SpecularIorTest", "TransmissionTest", "IridescenceTest",
             "AnisotropyTest", "DiffuseTransmissionTest", "DiffuseTransmissionVolumeTest")
ENV_NAMES = ("SheenEnvTest",)  # lit by an environment alone (oracle_ext_models.ENV_CASES)
NAMES = SHARED_MODELS + GENERATED + ENV_NAMES


def env_setup(setup: dict, folder) -> dict:
    """An environment case's stored setup with its environment (named by its generator) written under
    ``folder``: the benzin setup to render it with."""
    from benzin.bench.oracle_ext_models import ENV_CASES
    from benzin.render.environment.hdr import encode_rgbe_file

    skies = {sky.__name__ + ".hdr": sky for _, sky, _ in ENV_CASES.values()}
    path = Path(folder) / setup["env"]
    path.write_bytes(encode_rgbe_file(skies[setup["env"]]()))
    return dict(setup, env=str(path))


def model_paths(folder, shared_gltf) -> dict:
    """{name: model file} of every reference model (generated ones written under ``folder``)."""
    from benzin.bench.oracle_cli import shared_cases
    from benzin.bench.oracle_models import write_all

    paths = {c.name: c.path for c in shared_cases(shared_gltf) if c.name in SHARED_MODELS} if shared_gltf else {}
    paths.update({k: v for k, v in write_all(folder, shared_gltf).items() if k in GENERATED})
    return paths


def main(argv=None) -> int:
    sys.path.insert(0, str(HERE.parents[1]))
    from benzin.bench.oracle import framing, needs_env_luts, oracle_config, render_oracle
    from benzin.bench.oracle_cli import SHARED_GLTF
    from benzin.bench.oracle_ext_models import ENV_CASES, SETUP_SUN
    from benzin.render.environment.hdr import encode_rgbe_file

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("names", nargs="*", default=list(NAMES))
    p.add_argument("--oracle", default="/tmp/oracle")
    args = p.parse_args(argv)
    OUT.mkdir(exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        paths = model_paths(Path(tmp) / "models", SHARED_GLTF)
        jobs, setups = [], {}
        for name in args.names:
            model, sky, size = ENV_CASES.get(name, (name, None, SIZE))
            if model not in paths:
                print(f"skip {name}: not available (shared models at {SHARED_GLTF}?)")
                continue
            setups[name] = dict(framing(paths[model]), width=size, height=size)
            if name in SETUP_SUN:  # lit from behind (oracle_ext_models.SETUP_SUN)
                setups[name]["lights"] = [SETUP_SUN[name]] + setups[name]["lights"][1:]
            cfg = oracle_config(setups[name], str(paths[model]), size, needs_env_luts(paths[model]))
            if sky is not None:  # the environment alone; the same file on both sides
                setups[name].update(lights=[], env=sky.__name__ + ".hdr")
                (Path(args.oracle) / "assets" / setups[name]["env"]).write_bytes(encode_rgbe_file(sky()))
                cfg.update(lights=[], useIBL=True, envHdr="assets/" + setups[name]["env"])
            jobs.append(dict(cfg, path=str(paths[model]),
                             out=str(Path(tmp) / f"{name}.png")))
        render_oracle(args.oracle, jobs)
        for name, setup in setups.items():
            png = Path(tmp) / f"{name}.png"
            if not png.exists():
                print(f"{name}: the oracle rendered nothing (see {png.with_suffix('.meta.json')})")
                continue
            shutil.copy(png, OUT / f"{name}.png")
            (OUT / f"{name}.setup.json").write_text(json.dumps(setup, indent=1) + "\n")
            print(f"wrote {OUT / name}.png + .setup.json")
    return 0


if __name__ == "__main__":
    sys.exit(main())
