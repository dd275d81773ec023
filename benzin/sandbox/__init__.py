"""The benzin sandbox: the interactive viewer behind ``benzin view`` (docs/sandbox.md).

app (state and input, no window), lights (grid editor), loader (dropped files), script (timed
input), window (rendercanvas/glfw glue), ui (Dear ImGui panels), screenshot, stats.
"""
