#!/usr/bin/env bash
# Set-up and the two everyday tasks on a fresh Debian machine with python3:
#   ./dev.sh render [ARGS...]   renders the built-in default scene to benzin-default.png
#   ./dev.sh test [PYTEST ARGS] runs the test suite (installs Mesa's lavapipe and Xvfb via apt when missing)
set -euo pipefail
cd "$(dirname "$0")"
VENV=${BENZIN_VENV:-.venv}

have_pkg() { dpkg -s "$1" >/dev/null 2>&1; }

system_packages() {
    # Mesa's software Vulkan (lavapipe) and Xvfb for the window tests; without apt we run on whatever
    # adapter wgpu finds (OpenGL llvmpipe) and the window tests skip.
    local want=()
    have_pkg mesa-vulkan-drivers || want+=(mesa-vulkan-drivers)
    have_pkg xvfb || want+=(xvfb)
    have_pkg xauth || want+=(xauth)
    have_pkg libgl1 || want+=(libgl1)
    have_pkg libegl1 || want+=(libegl1)
    if [ ${#want[@]} -gt 0 ]; then
        if command -v apt-get >/dev/null && [ "$(id -u)" = 0 ]; then
            echo "dev.sh: installing ${want[*]}"
            apt-get update -qq >/dev/null && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${want[@]}" >/dev/null \
                || echo "dev.sh: apt-get failed; continuing with the adapters wgpu finds"
        else
            echo "dev.sh: cannot install ${want[*]} (no apt or not root); continuing with the adapters wgpu finds"
        fi
    fi
}

python_env() {
    [ -x "$VENV/bin/python" ] || python3 -m venv "$VENV"
    "$VENV/bin/python" -m pip install -q --upgrade pip >/dev/null
    "$VENV/bin/python" -m pip install -q -e ".[dev,app]"
}

export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp/benzin-xdg-$(id -u)}
mkdir -p "$XDG_RUNTIME_DIR" && chmod 700 "$XDG_RUNTIME_DIR"

case "${1:-}" in
    render)
        shift
        system_packages
        python_env
        "$VENV/bin/benzin" info --short
        "$VENV/bin/benzin" render -o benzin-default.png "$@"
        ;;
    test)
        shift
        system_packages
        python_env
        # The whole suite on the default adapter (lavapipe where installed) and, when this machine has it,
        # the GPU layer and the renderer again on OpenGL (llvmpipe), the fallback wgpu finds by itself: both
        # backends must work. The two runs share no state but Mesa's compiled-shader cache (tests/conftest.py;
        # safe for concurrent processes) and each session has its own benzin cache, so they run side by side:
        # on a 2-core machine the suite takes about the longer run's time, not the sum. A signal to this script
        # stops the OpenGL run too.
        gl=0
        if [ $# -eq 0 ] && "$VENV/bin/python" -c 'import sys, wgpu; sys.exit(0 if any(a.info["backend_type"] == "OpenGL" for a in wgpu.gpu.enumerate_adapters_sync()) else 1)' 2>/dev/null; then
            gl=1
            gl_log=$(mktemp -t benzin-gl-tests.XXXXXX)
            (
                # The reference-image suites in their own process: GL has one device per process and at most
                # 8 texture-pool shapes, which the other files' live models would fill.
                rc=0
                BENZIN_BACKEND=gl "$VENV/bin/python" -m pytest -q -ra -p no:cacheprovider \
                    tests/render/test_render_oracle.py tests/render/test_render_regression.py || rc=$?
                BENZIN_BACKEND=gl "$VENV/bin/python" -m pytest -q -ra -p no:cacheprovider tests/gpu tests/render \
                    tests/test_cli_render.py tests/test_cli_animation.py \
                    --ignore=tests/render/test_render_oracle.py --ignore=tests/render/test_render_regression.py \
                    "tests/batch/test_batch_render.py::test_small_job_renders_every_frame_once" \
                    "tests/batch/test_batch_render.py::test_intrinsics_match_the_rasterised_edges" || rc=$?
                exit $rc
            ) > "$gl_log" 2>&1 &
            gl_pid=$!
            trap 'pkill -TERM -P $gl_pid 2>/dev/null; kill $gl_pid 2>/dev/null; rm -f "$gl_log"; exit 130' INT TERM HUP
        fi
        vk=0
        "$VENV/bin/python" -m pytest -q -ra "$@" || vk=$?
        if [ $gl = 1 ]; then
            glrc=0
            wait $gl_pid || glrc=$?
            echo "dev.sh: again on the OpenGL backend (run alongside)"
            cat "$gl_log" && rm -f "$gl_log"
            [ $glrc = 0 ] || { echo "dev.sh: the OpenGL run failed (exit $glrc)"; exit $glrc; }
        fi
        exit $vk
        ;;
    *)
        echo "usage: ./dev.sh render [ARGS] | ./dev.sh test [PYTEST ARGS]" >&2
        exit 2
        ;;
esac
