"""``benzin inspect FILE...``: load model files without a GPU and summarise them.

One line per file (``OK`` or ``ERROR``), or one JSON object per line with ``--json``. Exit code 0
when every file loaded, 2 when any was refused. Large files show a progress bar on stderr, but
only when stderr is a terminal so that logs and pipes stay clean.
"""

from __future__ import annotations

import json
import os
import sys

from ..errors import AssetError, BenzinError
from . import one_line

LARGE_FILE_BYTES = 8 << 20


def add_arguments(parser) -> None:
    parser.add_argument("files", nargs="+", metavar="FILE", help="glTF/GLB/OBJ/PLY/STL/OFF files")
    parser.add_argument("--json", action="store_true", help="print one JSON object per file")
    parser.add_argument("--scene", type=int, default=None, help="glTF scene index to load (default: the file's)")
    parser.add_argument("--allow-outside-assets", action="store_true",
                        help="let buffer/image URIs name files outside the model's folder (refused by default)")


class _Bar:
    def __init__(self, name, stream):
        self.name, self.stream = os.path.basename(name), stream

    def __call__(self, fraction, stage):
        filled = int(fraction * 30)
        self.stream.write(f"\r{self.name} [{'#' * filled}{'.' * (30 - filled)}] {fraction * 100:5.1f}% {stage:<10}")
        if fraction >= 1.0:
            self.stream.write("\r" + " " * (len(self.name) + 56) + "\r")
        self.stream.flush()


def summarize(path, model) -> dict:
    counts = model.element_counts()
    return {
        "file": str(path),
        "ok": True,
        "nodes": len(model.nodes),
        "meshes": len(model.meshes),
        "primitives": sum(len(m.primitives) for m in model.meshes),
        "instances": model.instance_count,
        "triangles": counts["triangles"],
        "lines": counts["lines"],
        "points": counts["points"],
        "unique_triangles": model.unique_triangle_count,
        "materials": len(model.materials),
        "textures": len(model.images),
        "lights": len(model.lights),
        "cameras": sum(c is not None for c in model.cameras),
        "scenes": len(model.scenes),
        "extensions": list(model.extensions_used),
        "tangents_generated": model.tangents_generated,
        "skins": len(model.skins),
        "morph_primitives": sum(p.morph is not None for m in model.meshes for p in m.primitives),
        "animations": [{"name": a.name, "duration": a.duration, "channels": len(a.channels)} for a in model.animations],
        "bounds": [list(map(float, b)) for b in model.bounds()],
        "warnings": list(getattr(model, "warnings", [])),
    }


def run(args) -> int:
    from ..scene import load_model  # imported here so `benzin --help` stays fast
    from ..scene.diagnostics import quiet

    failed = False
    for f in args.files:
        bar = None
        try:
            if sys.stderr.isatty() and os.path.getsize(f) >= LARGE_FILE_BYTES:
                bar = _Bar(f, sys.stderr)
        except OSError:
            pass
        try:
            with quiet():  # the model's warnings are listed in the summary instead
                model = load_model(f, progress=bar, scene=args.scene, allow_outside=args.allow_outside_assets)
        except (AssetError, BenzinError) as exc:
            failed = True
            if args.json:
                print(json.dumps({"file": f, "ok": False, "error": str(exc), "where": getattr(exc, "where", ""),
                                  "cause": getattr(exc, "cause", str(exc))}))
            else:
                # the file name once: an AssetError's message starts with it already
                detail = str(exc)
                if isinstance(exc, AssetError) and exc.file == str(f):
                    detail = f"{exc.where}: {exc.cause}" if exc.where else exc.cause
                print(f"ERROR {one_line(f)}: {one_line(detail)}")
            continue
        s = summarize(f, model)
        if args.json:
            print(json.dumps(s))
        else:
            extra = "".join(f", {s[k]} {k}" for k in ("lines", "points") if s[k])  # line segments, points
            print(f"OK {one_line(f)}: {s['nodes']} nodes, {s['meshes']} meshes, {s['triangles']} triangles{extra}, "
                  f"{s['materials']} materials, {s['textures']} textures, extensions [{', '.join(s['extensions'])}]")
            for w in s["warnings"]:
                print(f"  warning: {one_line(w)}", file=sys.stderr)
    return 2 if failed else 0
