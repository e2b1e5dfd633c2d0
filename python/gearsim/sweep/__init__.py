"""Sweeps at scale: :func:`sweep` over a grid or a list of cases, locally, on any map or on a
Dask client, with features computed in the workers and a resumable Zarr store
(:func:`open_sweep`)."""

from __future__ import annotations

from .cases import PARAMETERS
from .run import open_sweep, sweep

__all__ = ["sweep", "open_sweep", "PARAMETERS"]
