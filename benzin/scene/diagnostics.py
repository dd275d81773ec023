"""How the scene layer reports what it tolerated: one line per warning through ``logging``.

Loaders collect their warnings (unsupported optional glTF extensions, skipped primitives, trimesh's
own log records) into ``Model.warnings`` and then :func:`report` logs each on the ``benzin.scene``
logger, newlines folded, without a traceback. With no logging configured Python prints WARNING
records to stderr as the bare message, so a warning is exactly one line; applications format or
silence them as with any logger (``logging.getLogger("benzin").setLevel(logging.ERROR)``).
"""

from __future__ import annotations

import contextlib
import logging

LOG = logging.getLogger("benzin.scene")


def one_line(message) -> str:
    return " ".join(str(message).split())


def report(messages) -> None:
    """Log each message as one WARNING line on ``benzin.scene``."""
    for m in messages:
        LOG.warning("%s", one_line(m))


class _Collect(logging.Handler):
    def __init__(self, prefix: str):
        super().__init__(logging.WARNING)
        self.prefix = prefix
        self.lines = []

    def emit(self, record):
        # The message only: trimesh logs some fallbacks with exc_info, which would print a traceback.
        self.lines.append(one_line(f"{self.prefix}{record.getMessage()}"))


@contextlib.contextmanager
def capture_log(name: str, prefix: str = ""):
    """Collect WARNING+ records of library logger ``name`` as one-line strings instead of printing them.

    The logger stops propagating inside the block, so nothing reaches stderr; the caller decides
    what to do with the lines (benzin's loaders put them in ``Model.warnings`` and :func:`report` them).
    """
    logger = logging.getLogger(name)
    handler = _Collect(prefix)
    propagate = logger.propagate
    logger.addHandler(handler)
    logger.propagate = False
    try:
        yield handler.lines
    finally:
        logger.removeHandler(handler)
        logger.propagate = propagate


class _Drop(logging.Filter):
    def filter(self, record):
        return False


@contextlib.contextmanager
def quiet():
    """Silence :func:`report` inside the block (for callers that show ``Model.warnings`` themselves)."""
    f = _Drop()
    LOG.addFilter(f)
    try:
        yield
    finally:
        LOG.removeFilter(f)
