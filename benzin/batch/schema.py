"""The job file's JSON Schema (declared once, here) and validation with errors naming the JSON path.

``validate(data, source)`` raises one ConfigError such as
``job.json: $.outputs[1]: unknown output 'colour'; choose from color, hdr, ...``. The schema checks
shapes, types, enums and ranges; ``job.py`` adds what a schema cannot say (files exist, globs match,
lo <= hi) with the same kind of message. ``benzin batch --schema`` prints it for editors.
"""

from __future__ import annotations

import difflib
from dataclasses import fields

from ..errors import ConfigError
from ..render.gpu_structs import TONEMAPS
from ..render.settings import CHOICES, GEOMETRY_MODES, LIGHTING_MODES, NORMAL_ENCODINGS, RenderSettings
from .outputs import FORMATS, OUTPUTS

ANTIALIAS = {"none": 1, "ssaa4": 2, "ssaa16": 4}  # the job's RenderSettings.antialias -> samples per side
CAMERA_TYPES = ("orbit", "random", "list", "file")

_INT1 = {"type": "integer", "minimum": 1}
_NUM = {"type": "number"}
_VEC3 = {"type": "array", "items": _NUM, "minItems": 3, "maxItems": 3}
_RANGE = {"type": "array", "items": _NUM, "minItems": 2, "maxItems": 2}
_YFOV = {"type": "number", "exclusiveMinimum": 0, "exclusiveMaximum": 180}
_PATH = {"type": "string", "minLength": 1}
_POSITIVE = {"type": "number", "exclusiveMinimum": 0}


def _closed(properties: dict, required=()) -> dict:
    return {"type": "object", "properties": properties, "additionalProperties": False, "required": list(required)}


def _either(types: list, when: str, then: dict, otherwise: dict) -> dict:
    """A value of one of ``types``; ``then`` applies when it is of type ``when``, ``otherwise`` else."""
    return {"type": types, "if": {"type": when}, "then": then, "else": otherwise}


_CAMERAS = {
    "orbit": {"views": _INT1, "elevations_deg": {"type": "array", "minItems": 1,
                                                  "items": {"type": "number", "minimum": -90, "maximum": 90}},
              "distance": {"type": "number", "exclusiveMinimum": 0}, "yfov_deg": _YFOV, "azimuth_offset_deg": _NUM},
    "random": {"count": _INT1, "seed": {"type": "integer", "minimum": 0}, "hemisphere": {"type": "boolean"},
               "distance": _either(["number", "array"], "array",
                                   {**_RANGE, "items": _POSITIVE}, {"exclusiveMinimum": 0}),
               "yfov_deg": _YFOV},
    "list": {"cameras": {"type": "array", "minItems": 1,
                         "items": _closed({"eye": _VEC3, "target": _VEC3, "up": _VEC3, "yfov_deg": _YFOV},
                                          ["eye", "target"])}},
    "file": {},
}

_VARIANT = _closed({"name": {"type": "string"}, "env": {"type": ["string", "null"], "minLength": 1},
                    "env_intensity": {"type": "number", "minimum": 0}, "env_rotation_deg": _NUM,
                    "setup": _PATH, "exposure": _NUM})
_RANDOM_LIGHTING = _closed({"count": _INT1, "seed": {"type": "integer", "minimum": 0},
                            "envs": {"type": "array", "minItems": 1, "items": {"type": ["string", "null"]}},
                            "setups": {"type": "array", "minItems": 1, "items": _PATH},
                            "env_rotation_deg": _RANGE, "env_intensity": _RANGE, "exposure": _RANGE}, ["count"])

# The render block takes the renderer's own scalar settings (RenderSettings validates the values);
# "view" (debug views), "sun", "render_scale" and "antialias" (the job's own "antialias" key) are left out.
_SETTING_TYPES = {float: "number", int: "integer", str: "string", tuple: "array", bool: "boolean"}
_RENDER_ENUMS = {"tonemap": TONEMAPS, "lighting": LIGHTING_MODES, "geometry": GEOMETRY_MODES,
                 "normal_encoding": tuple(NORMAL_ENCODINGS), "shadows": CHOICES["shadows"]}
RENDER_KEYS = tuple(f.name for f in fields(RenderSettings)
                    if f.name not in ("view", "sun", "render_scale", "antialias"))


def _render_schema() -> dict:
    props = {}
    defaults = RenderSettings()
    for name in RENDER_KEYS:
        if name == "shadow":  # the shadow knobs: an object RenderSettings turns into ShadowSettings and checks
            props[name] = {"type": "object"}
            continue
        kind = _SETTING_TYPES[type(getattr(defaults, name))]
        props[name] = {"enum": list(_RENDER_ENUMS[name])} if name in _RENDER_ENUMS else {"type": kind}
        if name == "background":
            props[name] = {**_VEC3, "items": {"type": "number", "minimum": 0}}
    return _closed(props)


def _output_schema(name: str) -> dict:
    fmts = list(OUTPUTS[name].formats)
    opts = {"format": {"enum": fmts}, "compression": {"type": "integer", "minimum": 0, "maximum": 9}}
    if name == "depth":
        opts["scale"] = {"type": "number", "exclusiveMinimum": 0}
    return _either(["string", "object"], "string", {"enum": fmts}, _closed(opts, ["format"]))


def job_schema() -> dict:
    """The JSON Schema (draft 2020-12) of a batch job file."""
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "benzin batch job",
        **_closed({
            "version": {"const": 1},
            "name": {"type": "string"},
            "models": {"type": "array", "minItems": 1, "items": _either(
                ["string", "object"], "object",
                _closed({"path": _PATH, "name": {"type": "string", "pattern": r"^[A-Za-z0-9._-]+$"},
                         "label": {"type": "string"}, "scene": {"type": "integer", "minimum": 0}}, ["path"]),
                {"minLength": 1})},
            "output": _PATH,
            "size": _either(["integer", "array"], "array", {"items": _INT1, "minItems": 2, "maxItems": 2},
                            {"minimum": 1}),
            "antialias": {"enum": list(ANTIALIAS)},
            "cameras": {"type": "object", "required": ["type"], "properties": {"type": {"enum": list(CAMERA_TYPES)}},
                        "allOf": [{"if": {"properties": {"type": {"const": t}}, "required": ["type"]},
                                   "then": _closed({"type": {"const": t}, **props})} for t, props in _CAMERAS.items()]},
            "lighting": _either(["array", "object"], "array", {"minItems": 1, "items": _VARIANT},
                                _closed({"random": _RANDOM_LIGHTING}, ["random"])),
            "outputs": _either(["array", "object"], "array",
                               {"minItems": 1, "uniqueItems": True, "items": {"enum": list(OUTPUTS)}},
                               {"minProperties": 1, "properties": {n: _output_schema(n) for n in OUTPUTS},
                                "additionalProperties": False}),
            "render": _render_schema(),
            "pose": _closed({"animation": {"type": ["string", "integer"]}, "time": {"type": "number", "minimum": 0}},
                            ["time"]),
            "layout": _closed({"bop": {"type": "boolean"}}),
            "seed": {"type": "integer", "minimum": 0},
            "fsync": {"type": "boolean"},
            "pipeline": _closed({"encoders": _INT1, "prefetch": _INT1, "in_flight": _INT1}),
            "cluster": _closed({"workers": _INT1, "num_cpus": {"type": "number", "exclusiveMinimum": 0},
                                "num_gpus": {"type": "number", "exclusiveMinimum": 0},
                                "max_retries": {"type": "integer", "minimum": 0}}),
        }, ["models", "output"]),
    }


def where(*parts) -> str:
    """A JSON path: where("outputs", 1) -> "$.outputs[1]"."""
    out = "$"
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else f".{p}"
    return out


def fail(source: str, path: str, message: str):
    raise ConfigError(f"{source}: {path}: {message}")


def _message(error) -> str:
    if error.validator == "additionalProperties":
        known = sorted(error.schema.get("properties", {}))
        extra = sorted(set(error.instance) - set(known))
        what = "output" if error.schema.get("properties", {}).keys() == OUTPUTS.keys() else "key"
        hint = difflib.get_close_matches(extra[0], known, n=1) if extra else []
        tip = f" (did you mean {hint[0]!r}?)" if hint else ""
        return f"unknown {what} {extra[0]!r}{tip}; choose from {', '.join(known)}"
    if error.validator == "enum":
        hint = difflib.get_close_matches(str(error.instance), [str(v) for v in error.validator_value], n=1)
        tip = f" (did you mean {hint[0]!r}?)" if hint else ""
        kind = "output" if list(error.validator_value) == list(OUTPUTS) else "value"
        return (f"unknown {kind} {error.instance!r}{tip}; choose from "
                f"{', '.join(str(v) for v in error.validator_value)}")
    return error.message


def validate(data, source: str) -> None:
    """Raise one ConfigError naming the JSON path of the most relevant schema violation."""
    import jsonschema

    if not isinstance(data, dict):
        fail(source, "$", "a job must be a JSON object")
    validator = jsonschema.Draft202012Validator(job_schema())
    error = jsonschema.exceptions.best_match(validator.iter_errors(data))
    if error is not None:
        fail(source, error.json_path, _message(error))


def formats_help() -> str:
    return ", ".join(f"{n}: {'/'.join(k.formats)}" for n, k in OUTPUTS.items()) + f" ({', '.join(FORMATS)})"
