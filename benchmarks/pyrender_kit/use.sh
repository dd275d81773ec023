#!/bin/bash
# pyrender 0.1.45 for the batch throughput benchmark's pyrender row, on a machine without internet.
# Made by benchmarks/pyrender_kit/make.sh (this file is copied from there). Source AFTER the gpu-kit's use.sh
# (it brings trimesh, freetype-py, the GL/EGL loaders and /tmp/site on PYTHONPATH), from the project root, with
# .gpu-kit and .pyrender-kit named in `carry`:
#   source .gpu-kit/use.sh && source .pyrender-kit/use.sh && <your command>
# Wheels (pure Python, one each): pyrender 0.1.45, PyOpenGL 3.1.10 (not pyrender 0.1.45's pin 3.1.0: that one
# fails to draw on Python >= 3.12, ctypes ArgumentError in glGenTextures), pyglet 2.1.19 (pyrender imports its
# viewer module). numpy, Pillow, imageio, networkx, six are the CUDA image's; scipy, in pyrender's metadata, is
# never imported by it (trimesh uses it where present). Also jsonschema (+ referencing,
# jsonschema-specifications, rpds-py for this python): `benzin batch` validates its job with it and the CUDA
# image lacks it. pyrender renders through EGL (PYOPENGL_PLATFORM=egl) on the NVIDIA EGL vendor.
K=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
py=$(python3 -c 'import sys; print(f"cp{sys.version_info[0]}{sys.version_info[1]}")')
whl=$(ls "$K"/*.whl | grep -v '/rpds_py-'; ls "$K"/rpds_py-*-$py-*.whl)
python3 -m pip install -q --no-index --no-deps --no-compile --no-cache-dir --upgrade --target /tmp/site $whl \
  || { echo "pyrender-kit: wheel install failed"; return 1 2>/dev/null || exit 1; }
case ":${PYTHONPATH:-}:" in *:/tmp/site:*) ;; *) export PYTHONPATH=/tmp/site:$PWD${PYTHONPATH:+:$PYTHONPATH} ;; esac
export PYOPENGL_PLATFORM=egl
nv=/usr/local/nvidia/share/glvnd/egl_vendor.d/10_nvidia.json
[ -z "${__EGL_VENDOR_LIBRARY_FILENAMES:-}" ] && [ -f "$nv" ] && export __EGL_VENDOR_LIBRARY_FILENAMES=$nv
python3 -c 'import pyrender; from OpenGL.GL import glGetString as g, GL_RENDERER as R
r = pyrender.OffscreenRenderer(8, 8); print("pyrender-kit: EGL", g(R).decode()); r.delete()' \
  || echo "pyrender-kit: pyrender has no EGL context here (the benchmark's pyrender row will say skipped)"
