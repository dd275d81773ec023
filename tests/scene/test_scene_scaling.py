"""Loading cost grows linearly with the file: counted in Python calls (deterministic), not timed."""

import sys

from benzin.scene import load_model


def _calls_to_load(path) -> int:
    """Python and C function calls made while loading ``path`` (a machine-independent work measure)."""
    count = [0]

    def prof(frame, event, arg):
        if event in ("call", "c_call"):
            count[0] += 1

    sys.setprofile(prof)
    try:
        load_model(path)
    finally:
        sys.setprofile(None)
    return count[0]


def _many_nodes(builder, tmp_path, n):
    builder.triangle_mesh()
    for i in range(n):
        builder.node(mesh=0, translation=[i * 0.01, 0.0, 0.0])
    return builder.write(tmp_path / f"nodes{n}.gltf")


def test_loading_is_linear_in_node_count(builder, tmp_path):
    """Every reference used to re-check the whole top-level array (Document.item -> array): 10k
    nodes took 25-43 s, 100k never finished. 4x the nodes must cost about 4x the work, not 16x."""
    n = 400
    small = _calls_to_load(_many_nodes(builder, tmp_path, n))
    large = _calls_to_load(_many_nodes(type(builder)(), tmp_path, 4 * n))
    assert large < 4.6 * small, (small, large)
