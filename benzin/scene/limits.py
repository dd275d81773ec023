"""The value ranges benzin accepts, chosen so that everything it sends to the GPU is a finite float32.

A value can pass "is a finite float64" and still break a frame: ``yfov = 1e-300`` makes
``1 / tan(yfov / 2)`` infinite in float32, ``znear = 1e-300`` rounds to 0, a background of 1e39 or an
exposure of 2000 EV (``2 ** 2000``) overflow, a NaN intensity blacks out every pixel it touches.
Components and settings validate against these limits where they are made, and the error is a
``ConfigError`` naming the argument and the value. See docs/reliability.md.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from ..errors import ConfigError

FLOAT32_MAX = float(np.finfo(np.float32).max)  # 3.4e38: any value uploaded must stay below it
MAX_COORDINATE = 1e18  # positions, eyes, targets, far planes: |p|^2 (<= 3e36) stays finite in float32
MAX_EXPOSURE_EV = 126.0  # 2^126 and 2^-126 are normal float32 numbers; 2^128 is not finite
MIN_FOV = 1e-6  # radians: 1 / tan(fov / 2) ~ 2e6, no precision cliff in the projection
MIN_ZNEAR = 1e-12  # metres: reversed-Z depth n / -z (>= 1e-30) stays a normal float32 out to MAX_COORDINATE
MIN_ASPECT, MAX_ASPECT = 1e-6, 1e6


def number(value, what: str, lo: float | None = None, hi: float | None = None, lo_open: bool = False,
           hi_open: bool = False) -> float:
    """``value`` as a float after checking it is a real number (not a string or bool), finite, in
    float32 range and inside [lo, hi] (open ends with ``lo_open`` / ``hi_open``)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise ConfigError(f"{what} must be a number, got {show(value)}")
    v = float(value)
    if not math.isfinite(v) or abs(v) > FLOAT32_MAX:
        raise ConfigError(f"{what} must be a finite number (float32 range), got {show(value)}")
    if lo is not None and (v < lo or (lo_open and v == lo)):
        raise ConfigError(f"{what} must be {'>' if lo_open else '>='} {lo:g}, got {show(value)}")
    if hi is not None and (v > hi or (hi_open and v == hi)):
        raise ConfigError(f"{what} must be {'<' if hi_open else '<='} {hi:g}, got {show(value)}")
    return v


def vector(value, n: int, what: str, limit: float = FLOAT32_MAX, lo: float | None = None,
           hi: float | None = None, nonzero: bool = False) -> tuple:
    """``n`` finite numbers, each |x| <= ``limit`` and in [lo, hi]; ``nonzero``: not all zero."""
    if isinstance(value, (str, bytes)):
        raise ConfigError(f"{what} must be {n} numbers, got {show(value)}")
    if isinstance(value, (tuple, list)) and all(type(x) in (float, int) for x in value):
        items = list(value)  # the common case without numpy (its object-array round trip is ~20 us a call)
    else:
        try:
            items = list(np.asarray(value, dtype=object).reshape(-1))
        except (TypeError, ValueError):
            raise ConfigError(f"{what} must be {n} numbers, got {show(value)}") from None
    if len(items) != n:
        raise ConfigError(f"{what} must be {n} numbers, got {show(value)}")
    out = tuple(number(x, f"{what}[{i}]", lo, hi) for i, x in enumerate(items))
    if any(abs(x) > limit for x in out):
        raise ConfigError(f"{what} must have components within +-{limit:g}, got {show(value)}")
    if nonzero and not any(out):
        raise ConfigError(f"{what} must not be all zero")
    return out


def color(value, what: str) -> tuple:
    """An RGB colour in [0, 1] (KHR_lights_punctual: brightness belongs in the intensity)."""
    return vector(value, 3, what, lo=0.0, hi=1.0)


def intensity(value, what: str) -> float:
    return number(value, what, lo=0.0)


def light_range(value, what: str) -> float | None:
    """None (infinite) or a positive distance."""
    return None if value is None else number(value, what, lo=0.0, lo_open=True, hi=MAX_COORDINATE)


def cone_angles(inner, outer, what: str) -> tuple:
    """0 <= inner < outer <= pi/2 (KHR_lights_punctual spot cones, radians)."""
    inner = number(inner, f"{what}.inner_cone_angle", lo=0.0)
    outer = number(outer, f"{what}.outer_cone_angle", hi=math.pi / 2 + 1e-9)
    if not inner < outer:
        raise ConfigError(f"{what}: inner_cone_angle {inner:g} must be smaller than outer_cone_angle {outer:g}")
    return inner, outer


def show(value) -> str:
    """A value for a one-line message (reprs cut at 60 characters)."""
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."
