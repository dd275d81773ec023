"""``benzin view [SCENE]``: the interactive sandbox window; the command lives with the sandbox
(benzin/sandbox/command.py), so the sandbox never imports the CLI."""

from __future__ import annotations

from ..sandbox.command import add_arguments, run

__all__ = ["add_arguments", "run"]
