"""The shadow atlas: square power-of-two tiles packed into one depth texture (a buddy allocator).

The atlas is a row of root squares (side = its height), each split in four as tiles need. Tiles are
placed largest first, so power-of-two squares pack without gaps. When they do not fit, every local
light's tile is halved (down to the smallest) and packing starts again; what still does not fit
goes without a shadow this frame (the least important lights, which are placed last).
"""

from __future__ import annotations


class Atlas:
    def __init__(self, width: int, height: int):
        self.width, self.height = int(width), int(height)
        root = min(self.width, self.height)
        self._free = {}  # side -> [(x, y)] free squares
        for k in range(self.width // root):
            for j in range(self.height // root):
                self._free.setdefault(root, []).append((k * root, j * root))
        self.used = 0  # texels allocated

    def allocate(self, side: int):
        """(x, y) of a free side x side square, or None when the atlas is full."""
        sizes = sorted(s for s, free in self._free.items() if s >= side and free)
        if not sizes:
            return None
        s = sizes[0]
        x, y = self._free[s].pop(0)
        while s > side:  # split: keep the first quarter, free the other three
            s //= 2
            self._free.setdefault(s, []).extend([(x + s, y), (x, y + s), (x + s, y + s)])
            self._free[s].sort(key=lambda p: (p[1], p[0]))
        self.used += side * side
        return x, y


def pack(sizes, width: int, height: int, fixed: int = 0):
    """Place ``sizes`` (tile sides, in order of importance; the first ``fixed`` are never shrunk).

    Returns (placements, sides): placements[i] is (x, y) or None (no room even at the smallest side).
    """
    sides = list(sizes)
    min_side = 64
    while True:
        atlas = Atlas(width, height)
        order = sorted(range(len(sides)), key=lambda i: (-sides[i], i))
        placed = [None] * len(sides)
        failed = False
        for i in order:
            placed[i] = atlas.allocate(sides[i])
            failed |= placed[i] is None
        shrinkable = [i for i in range(fixed, len(sides)) if sides[i] > min_side]
        if not failed or not shrinkable:
            return placed, sides
        for i in shrinkable:
            sides[i] //= 2
