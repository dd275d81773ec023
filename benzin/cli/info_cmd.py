"""``benzin info``: the adapters wgpu sees and the one benzin picks, with the features/limits it uses.

Like the thesis's adapter printout: it answers "which GPU am I on, and what will benzin do on it"
(e.g. whether GPU timers and immediates are available, how many descriptor pools fit).
"""

from __future__ import annotations

import json


def add_arguments(parser):
    parser.add_argument("--short", action="store_true", help='one line: "adapter: NAME (BACKEND)"')
    parser.add_argument("--json", action="store_true", help="machine-readable output")
    parser.add_argument("--backend", default=None, help="vulkan / gl / metal / dx12 (default: BENZIN_BACKEND or best)")
    parser.add_argument("--adapter", default=None, help="substring of the adapter name (default: BENZIN_ADAPTER)")


def _collect(args) -> dict:
    from ..gpu.backend import adapter_summary, choose_adapter, enumerate_adapters
    from ..gpu.device import OPTIONAL_FEATURES, USED_LIMITS

    adapters = enumerate_adapters()
    chosen = choose_adapter(backend=args.backend, adapter=args.adapter)
    limits = dict(chosen.limits)
    return {
        "adapters": [adapter_summary(a) for a in adapters],
        "chosen": adapter_summary(chosen),
        "features": {f: f in chosen.features for f in OPTIONAL_FEATURES},
        "limits": {k: limits.get(k) for k in USED_LIMITS if k in limits},
    }


def run(args) -> int:
    info = _collect(args)
    c = info["chosen"]
    if args.json:
        print(json.dumps(info, indent=2, default=str))
        return 0
    if args.short:
        print(f"adapter: {c['name']} ({c['backend']})")
        return 0
    print(f"wgpu sees {len(info['adapters'])} adapter(s):")
    for i, a in enumerate(info["adapters"]):
        mark = "*" if a == c else " "
        print(f" {mark} [{i}] {a['name']}  backend={a['backend']}  type={a['type']}  driver={a['driver'] or '?'}")
    print(f"\nchosen: {c['name']} ({c['backend']}, {c['type']})")
    print("features benzin uses:")
    for name, have in info["features"].items():
        print(f"  {'yes' if have else 'no ':3}  {name}")
    print("limits:")
    width = max((len(k) for k in info["limits"]), default=0)
    for name, value in info["limits"].items():
        print(f"  {name:<{width}}  {value}")
    return 0
