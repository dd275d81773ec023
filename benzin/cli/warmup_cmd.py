"""``benzin warmup [MODEL ...]``: fill the shader, pipeline and environment caches (benzin/render/warmup.py).

Run it once after installing (or upgrading) benzin, or in a container image build: later first
frames on this machine skip preprocessing, driver compiles and environment prefiltering. The cache
folder is ``$BENZIN_CACHE`` or the platform's user cache folder (``benzin warmup --where`` prints
it); ``BENZIN_CACHE=off`` disables caching.
"""

from __future__ import annotations

import json


def add_arguments(p):
    p.add_argument("models", nargs="*", help="model files to draw too (their material permutations and pipelines)")
    p.add_argument("--env", default=None, help="an equirect HDR to build and keep (default: the bundled sky)")
    p.add_argument("--where", action="store_true", help="print the cache folder and exit")
    p.add_argument("--json", action="store_true", help="print the result as JSON")


def _fmt(entries: dict) -> str:
    return ", ".join(f"{k} {v['files']} files {v['bytes'] / 2**20:.1f} MiB" for k, v in entries.items()) or "empty"


def run(args) -> int:
    from ..cache import cache_dir

    if args.where:
        root = cache_dir()
        print(root if root is not None else "disabled (BENZIN_CACHE=off)")
        return 0
    from ..render.warmup import warmup

    res = warmup(args.models, env=args.env)
    if args.json:
        print(json.dumps(res, indent=2))
        return 0
    if res["cache"] is None:
        print("benzin warmup: the cache is disabled (BENZIN_CACHE=off); nothing kept")
        return 0
    print(f"benzin warmup: {len(res['scenes'])} scene(s), {res['pipelines']} pipelines in {res['seconds']:.1f} s")
    print(f"  cache {res['cache']}: {_fmt(res['after'])}")
    return 0
