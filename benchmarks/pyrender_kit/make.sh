#!/bin/bash
# Builds .pyrender-kit/ (git-ignored, ~6 MB) in the project root: the wheels the batch throughput benchmark's
# pyrender row needs on the GPU machine (no internet there) beyond the shared gpu-kit and the CUDA image's own
# packages, and use.sh (this folder's) that installs them into /tmp/site. Run here once (pip reaches PyPI):
#   bash benchmarks/pyrender_kit/make.sh
# then name .gpu-kit and .pyrender-kit in the run's `carry` and start its command with
#   source .gpu-kit/use.sh && source .pyrender-kit/use.sh && ...
# Pure-Python wheels once; rpds-py (jsonschema's) for CPython 3.11, 3.12, 3.13 manylinux x86_64.
set -euo pipefail
cd "$(dirname "$0")/../.."
K=.pyrender-kit
PY=${PYTHON:-python3}
rm -rf "$K" && mkdir -p "$K"
plat=(--platform manylinux_2_28_x86_64 --platform manylinux_2_17_x86_64 --platform manylinux2014_x86_64)
"$PY" -m pip download -q --no-deps --only-binary=:all: --python-version 3.12 --implementation cp "${plat[@]}" -d "$K" \
    pyrender==0.1.45 PyOpenGL==3.1.10 pyglet==2.1.19 \
    jsonschema==4.26.0 jsonschema-specifications==2025.9.1 referencing==0.37.0
for v in 3.11 3.12 3.13; do
    "$PY" -m pip download -q --no-deps --only-binary=:all: --python-version $v --implementation cp "${plat[@]}" \
        -d "$K" rpds-py==2026.9.1
done
cp benchmarks/pyrender_kit/use.sh "$K/use.sh"
du -sh "$K"
