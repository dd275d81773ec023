"""WGSL memory layout of structs, declared once in Python.

A ``WgslStruct`` is built from (name, WGSL type) fields and yields both the WGSL declaration and a
numpy structured dtype with the exact offsets, alignment and size WGSL uses for storage/uniform
buffers (WGSL spec, "Memory Layout": vec3 aligns to 16 but is 12 bytes, so a scalar may follow it in
the same 16 bytes; matrices are arrays of column vectors; a struct's size is rounded to its alignment).
This is what keeps the thesis's 16-byte root-constant pitfall from biting: Python and WGSL can't drift.

``WgslStruct.from_dtype`` goes the other way: a plain numpy structured dtype (``('pos', 'f4', 3)``) is
mapped to WGSL types and re-laid out, and ``pack`` copies records into the padded layout.
"""

from __future__ import annotations

import numpy as np

from ..errors import GpuError

_SCALARS = {"f32": np.float32, "u32": np.uint32, "i32": np.int32, "f16": np.float16}

# WGSL type -> (align, size, numpy base, numpy shape)
def _type_info(t: str):
    t = t.replace(" ", "")
    if t.startswith("array<") and t.endswith(">") and "," in t:  # fixed-size arrays of 16-byte elements
        inner, count = t[6:-1].rsplit(",", 1)
        a, size, base, shape = _type_info(inner)
        if size % a or not count.isdigit():
            raise GpuError(f"WGSL type {t!r}: benzin's layout helper supports arrays of vec2/vec4 elements")
        return a, size * int(count), base, (int(count),) + shape
    if t in _SCALARS:
        base = _SCALARS[t]
        size = np.dtype(base).itemsize
        return size, size, base, ()
    for n in (2, 3, 4):
        for s, base in _SCALARS.items():
            short = {"f32": "f", "u32": "u", "i32": "i"}.get(s)  # vec3f, vec4u...
            if t == f"vec{n}<{s}>" or (short is not None and t == f"vec{n}{short}"):
                es = np.dtype(base).itemsize
                align = es * (4 if n == 3 else n)
                return align, es * n, base, (n,)
    for c in (2, 3, 4):
        for r in (2, 3, 4):
            if t in (f"mat{c}x{r}<f32>", f"mat{c}x{r}f"):
                col_align = 4 * (4 if r == 3 else r)
                # stored as c columns, each padded to the column alignment: numpy shape (c, padded rows)
                return col_align, col_align * c, np.float32, (c, col_align // 4)
    raise GpuError(f"WGSL type {t!r} is not supported by benzin's layout helper")


def _round_up(x: int, a: int) -> int:
    return (x + a - 1) // a * a


class WgslStruct:
    """A WGSL struct with its numpy twin. ``fields`` is a list of (name, WGSL type) pairs."""

    def __init__(self, name: str, fields):
        if not fields:
            raise GpuError(f"struct {name} has no fields")
        self.name = name
        self.fields = list(fields)
        names, formats, offsets = [], [], []
        offset, align = 0, 1
        for fname, ftype in self.fields:
            a, size, base, shape = _type_info(ftype)
            offset = _round_up(offset, a)
            names.append(fname)
            formats.append((base, shape) if shape else base)
            offsets.append(offset)
            offset += size
            align = max(align, a)
        self.align = align
        self.size = _round_up(offset, align)
        self.dtype = np.dtype({"names": names, "formats": formats, "offsets": offsets, "itemsize": self.size})

    @property
    def wgsl(self) -> str:
        body = "\n".join(f"    {n}: {t}," for n, t in self.fields)
        return f"struct {self.name} {{\n{body}\n}};\n"

    def zeros(self, count: int | None = None) -> np.ndarray:
        return np.zeros(() if count is None else count, dtype=self.dtype)

    @classmethod
    def from_dtype(cls, name: str, dtype) -> WgslStruct:
        """Map a numpy structured dtype's fields to WGSL types (f4 -> f32, ('f4', 3) -> vec3<f32>,
        ('f4', (4, 4)) -> mat4x4<f32>, u4 -> u32, i4 -> i32)."""
        dtype = np.dtype(dtype)
        if dtype.names is None:
            raise GpuError("Buffer.from_structured needs a structured numpy dtype")
        fields = []
        for fname in dtype.names:
            sub = dtype.fields[fname][0]
            base, shape = (sub.subdtype if sub.subdtype else (sub, ()))
            scalar = {np.dtype(np.float32): "f32", np.dtype(np.uint32): "u32", np.dtype(np.int32): "i32",
                      np.dtype(np.float16): "f16"}.get(np.dtype(base))
            if scalar is None:
                raise GpuError(f"field {fname!r}: dtype {base} has no WGSL equivalent (use float32/uint32/int32)")
            if shape == ():
                fields.append((fname, scalar))
            elif len(shape) == 1 and shape[0] in (2, 3, 4):
                fields.append((fname, f"vec{shape[0]}<{scalar}>"))
            elif len(shape) == 2 and scalar == "f32" and shape[0] in (2, 3, 4) and shape[1] in (2, 3, 4):
                fields.append((fname, f"mat{shape[0]}x{shape[1]}<f32>"))
            else:
                raise GpuError(f"field {fname!r}: shape {shape} has no WGSL equivalent")
        return cls(name, fields)

    def pack(self, records: np.ndarray) -> np.ndarray:
        """Copy records of any structured dtype with the same field names into this layout.

        Matrix fields are given as (columns, rows) arrays — i.e. a row-major numpy matrix ``M`` is
        passed as ``M.T`` — and padded to the WGSL column alignment here.
        """
        records = np.asarray(records)
        out = self.zeros(records.shape[0] if records.ndim else None)
        for fname, ftype in self.fields:
            src = records[fname]
            dst = out[fname]
            if ftype.startswith("mat"):
                rows = int(ftype[5])
                dst[..., :rows] = src
            else:
                dst[...] = src
        return out
