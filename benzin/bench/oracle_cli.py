"""Command line of the oracle comparison (benchmarks/oracle_compare.py): which models, where to write."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from ..errors import BenzinError, ConfigError
from .oracle import Case, compare, table

# ../shared beside the repository; BENZIN_SHARED points elsewhere (a git worktree has no ../shared).
SHARED = Path(os.environ.get("BENZIN_SHARED") or Path(__file__).resolve().parents[2].parent / "shared")
SHARED_GLTF = SHARED / "assets" / "gltf"


def shared_cases(root=SHARED_GLTF) -> list:
    """One file per sample model folder (glTF-Binary preferred, then glTF)."""
    cases = []
    for d in sorted(Path(root).iterdir()) if Path(root).is_dir() else []:
        for variant, pattern in (("glTF-Binary", "*.glb"), ("glTF", "*.gltf")):
            files = sorted((d / variant).glob(pattern))
            if files:
                cases.append(Case(d.name, files[0]))
                break
    return cases


def generated_cases(folder, shared=SHARED_GLTF) -> list:
    from .oracle_models import write_all

    return [Case(name, path) for name, path in write_all(folder, shared).items()]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description="benzin against the Khronos glTF Sample Renderer")
    p.add_argument("models", nargs="*", help="model names (default: all)")
    p.add_argument("--oracle", default="/tmp/oracle", help="the oracle's folder, set up (npm ci) per its README")
    p.add_argument("--out", default="oracle-out", help="output folder")
    p.add_argument("--size", type=int, default=256, help="square image side (default 256)")
    p.add_argument("--shared", default=str(SHARED_GLTF), help="folder of Khronos sample models")
    p.add_argument("--geometry", default="auto", choices=("auto", "raster", "visibility"))
    p.add_argument("--reuse-oracle", action="store_true", help="keep oracle images already in --out")
    p.add_argument("--before", default=None, help="an earlier results.json: add before/after columns")
    args = p.parse_args(argv)
    try:
        from ..render.settings import RenderSettings

        out = Path(args.out)
        cases = shared_cases(args.shared) + generated_cases(out / "models", args.shared)
        if args.models:
            unknown = set(args.models) - {c.name for c in cases}
            if unknown:
                raise ConfigError(f"unknown models {sorted(unknown)}; known: {sorted(c.name for c in cases)}")
            cases = [c for c in cases if c.name in args.models]
        settings = RenderSettings(geometry=args.geometry)
        rows = compare(cases, out, args.oracle, args.size, settings, reuse_oracle=args.reuse_oracle)
        before = None
        if args.before:
            before = {r["model"]: r["psnr_db"] for r in json.loads(Path(args.before).read_text())["rows"]}
        md = table(rows, before)
        (out / "results.md").write_text(md)
        print(md)
        return 0
    except BenzinError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
