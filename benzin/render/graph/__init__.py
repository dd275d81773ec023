"""The pass graph: passes declare what they create, read and write; ``compile()`` makes a Plan.

``builder`` (RenderGraph, PassBuilder), ``compile`` (the compile steps), ``plan`` (Plan, PassContext),
``types`` (TextureDesc, BufferDesc, usages, GraphError), ``transient`` (the pool that survives frames).
See docs/render-graph.md.
"""

from .builder import PassBuilder, RenderGraph
from .plan import PassContext, Permutation, Plan, ResourceInfo
from .transient import MockAllocator, TransientPool
from .types import BufferDesc, GraphError, TextureDesc

__all__ = [
    "RenderGraph", "PassBuilder", "TextureDesc", "BufferDesc", "GraphError", "Plan", "ResourceInfo",
    "PassContext", "Permutation", "TransientPool", "MockAllocator",
]
