"""The progress bar (tqdm): frames done of all, frames/s, ETA, failed models, the current model."""

from __future__ import annotations


class Progress:
    def __init__(self, total: int, done: int, enabled: bool, desc: str = "batch"):
        self.failed = 0
        self._bar = None
        if enabled:
            from tqdm import tqdm

            self._bar = tqdm(total=total, initial=done, unit="frame", desc=desc, dynamic_ncols=True, smoothing=0.1)

    def add_total(self, n: int) -> None:
        if self._bar is not None and n:
            self._bar.total += n
            self._bar.refresh()

    def advance(self, n: int = 1) -> None:
        if self._bar is not None and n:
            self._bar.update(n)

    def status(self, model: str | None = None, failed: int | None = None) -> None:
        if failed is not None:
            self.failed = failed
        if self._bar is not None:
            self._bar.set_postfix_str(f"failed={self.failed}" + (f" {model}" if model else ""), refresh=False)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
