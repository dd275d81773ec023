"""What the ``benzin render`` tests share: the OBJ cube they render, ``run`` (the CLI in-process, its exit code
and captured output) and ``assert_clean_error`` (exit 2, one error line, no traceback)."""

import os

os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp/xdg")
os.makedirs(os.environ["XDG_RUNTIME_DIR"], exist_ok=True)

CUBE_OBJ = """\
v -0.5 -0.5 -0.5\nv 0.5 -0.5 -0.5\nv 0.5 0.5 -0.5\nv -0.5 0.5 -0.5
v -0.5 -0.5 0.5\nv 0.5 -0.5 0.5\nv 0.5 0.5 0.5\nv -0.5 0.5 0.5
f 1 4 3\nf 1 3 2\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 4 8 7\nf 4 7 3\nf 1 5 8\nf 1 8 4\nf 2 3 7\nf 2 7 6
"""


def write_cube(folder):
    """``CUBE_OBJ`` as ``folder``/cube.obj."""
    p = folder / "cube.obj"
    p.write_text(CUBE_OBJ)
    return p


def run(argv, capsys):
    from benzin.cli import main

    code = main(["render", *map(str, argv)])
    cap = capsys.readouterr()
    return code, cap.out, cap.err


def assert_clean_error(code, err, *words):
    assert code == 2, err
    lines = [l for l in err.strip().splitlines() if l.strip()]
    assert len(lines) == 1, f"expected one error line, got:\n{err}"
    assert "Traceback" not in err and lines[0].startswith("benzin render: error:")
    for w in words:
        assert w.lower() in lines[0].lower(), lines[0]
