"""Progress bars of long calls (a sweep, a relief design): tqdm when it is installed, shown
on a terminal only, else a silent stand-in, so tqdm stays an optional dependency."""

from __future__ import annotations

from typing import Any

__all__ = ["bar"]


class _Silent:
    n = 0

    def update(self, n: int) -> None:
        pass

    def close(self) -> None:
        pass


def bar(enabled: bool, total: int, *, desc: str, unit: str, initial: int = 0, delay: float = 0.0) -> Any:
    """A tqdm bar counting ``total`` ``unit`` (``disable=None``: drawn on a terminal only;
    ``delay``: drawn only once the call has run that long, s), or a stand-in that draws
    nothing when ``enabled`` is false or tqdm is missing."""
    if not enabled:
        return _Silent()
    try:
        from tqdm import tqdm
    except ImportError:
        return _Silent()
    extra = {"delay": delay} if delay else {}
    return tqdm(total=total, initial=initial, unit=unit, desc=desc, disable=None, **extra)
