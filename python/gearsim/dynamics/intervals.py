"""When the tooth pairs of a per-pair run stood open or touched on their back flanks:
:class:`ContactIntervals`, ``Response.open_intervals`` (docs/real_gears.md §2.6)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["ContactIntervals"]

#: The arrays of a :class:`ContactIntervals`, in the order of its fields.
FIELDS = ("t_open", "t_close", "pinion_tooth", "wheel_tooth", "pit", "back", "still_open")
_DTYPES = {"t_open": np.float64, "t_close": np.float64, "pinion_tooth": np.int64, "wheel_tooth": np.int64,
           "pit": np.bool_, "back": np.bool_, "still_open": np.bool_}


@dataclass(frozen=True, eq=False)
class ContactIntervals:
    """The intervals during which a load-carrying strip of the per-pair contact model
    (a tooth pair, or the intact or pit strip of a spalled pair) stood open (contact state 0)
    or touched on its back flank (state -1) while in the path of contact, one entry per
    interval in every array, ordered by ``t_open``.

    An interval starts when the strip leaves drive contact at a contact event, or when it
    enters the path of contact (or a spall's edge) already open; it ends when the strip's
    state changes again, or when its pair leaves the path of contact. Only the record's
    span counts: an interval under way at the first sample starts there, one still under
    way at the end of the record ends at ``t[0] + duration`` with ``still_open`` set. A run
    on the aggregate path (ideal teeth without an imposed transmission error or a spall)
    has none: it tracks the mesh as a whole, so only ``Response.contact_lost`` tells that
    the teeth separated.

    Attributes
    ----------
    t_open, t_close : ndarray of float
        Start and end of each interval (s), ``t_open < t_close``.
    pinion_tooth, wheel_tooth : ndarray of int
        The teeth of the strip's pair: the pair that entered contact at mesh count c holds
        pinion tooth c mod Z1 and wheel tooth c mod Z2 (docs/real_gears.md §1).
    pit : ndarray of bool
        The strip is a spall's pit strip (not the pair's intact face width).
    back : ndarray of bool
        Back-flank contact rather than open.
    still_open : ndarray of bool
        The interval was under way when the record ended.
    duration : ndarray of float
        ``t_close - t_open`` (s).

    Methods
    -------
    per_pair()
        Total time (s) each tooth pair stood open or on its back flank, longest first.
    clipped(start, stop)
        The intervals within a span of time.
    to_dict(), to_xarray()
        The arrays by name; an ``xarray.Dataset`` along ``interval``.

    Examples
    --------
    >>> import dataclasses, gearsim
    >>> s = gearsim.System.paper(backlash=49e-6)  # ISO/TR 10064-2's minimum half gap
    >>> errors = gearsim.ToothErrors.iso1328(6, seed=0)
    >>> pair = gearsim.GearPair(dataclasses.replace(s.pair.pinion, errors=errors),
    ...                         dataclasses.replace(s.pair.wheel, errors=errors))
    >>> r = gearsim.simulate(dataclasses.replace(s, pair=pair), duration=0.02)
    >>> iv = r.open_intervals
    >>> len(iv) > 0, bool((iv.t_open < iv.t_close).all()), bool(iv.duration.sum() > 0)
    (True, True, True)
    >>> (pinion_tooth, wheel_tooth), seconds = next(iter(iv.per_pair().items()))  # the longest open
    >>> bool(seconds > 0)
    True
    """

    t_open: np.ndarray
    t_close: np.ndarray
    pinion_tooth: np.ndarray
    wheel_tooth: np.ndarray
    pit: np.ndarray
    back: np.ndarray
    still_open: np.ndarray

    @classmethod
    def empty(cls) -> ContactIntervals:
        """No interval (the aggregate path)."""
        return cls(**{k: np.empty(0, dtype=d) for k, d in _DTYPES.items()})

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> ContactIntervals:
        """From :meth:`to_dict`'s arrays (or the core's); the dtypes are kept as given
        when they match, so a saved record reads back bit for bit."""
        return cls(**{k: np.asarray(d[k], dtype=_DTYPES[k]) for k in FIELDS})

    def __len__(self) -> int:
        return len(self.t_open)

    def __repr__(self) -> str:
        pairs = len(set(zip(self.pinion_tooth.tolist(), self.wheel_tooth.tolist())))
        return (f"ContactIntervals({len(self)} intervals on {pairs} tooth pairs, {self.duration.sum():.4g} s in all; "
                f"{int(self.back.sum())} on the back flanks, {int(self.pit.sum())} on pit strips, "
                f"{int(self.still_open.sum())} still open at the end)")

    def per_pair(self) -> dict[tuple[int, int], float]:
        """Total time (s) each tooth pair (pinion tooth, wheel tooth) stood open or on its
        back flank within the record, summed over its intervals and strips, longest first
        (ties in tooth order)."""
        total: dict[tuple[int, int], float] = {}
        for p, w, d in zip(self.pinion_tooth.tolist(), self.wheel_tooth.tolist(), self.duration.tolist()):
            total[(p, w)] = total.get((p, w), 0.0) + d
        return dict(sorted(total.items(), key=lambda kv: (-kv[1], kv[0])))

    @property
    def duration(self) -> np.ndarray:
        """``t_close - t_open`` (s)."""
        return self.t_close - self.t_open

    def to_dict(self) -> dict[str, np.ndarray]:
        """The arrays by field name."""
        return {k: getattr(self, k) for k in FIELDS}

    def to_xarray(self) -> Any:
        """The intervals as an ``xarray.Dataset`` along ``interval`` (times in s; a
        ``to_dataframe()`` of it gives a table)."""
        try:
            import xarray as xr
        except ImportError:
            raise ImportError('to_xarray needs xarray: pip install xarray (or "gearsim[dask]")') from None
        data = {k: ("interval", getattr(self, k)) for k in FIELDS}
        data["duration"] = ("interval", self.duration)
        ds = xr.Dataset(data)
        for k in ("t_open", "t_close", "duration"):
            ds[k].attrs["units"] = "s"
        return ds

    def clipped(self, start: float, stop: float) -> ContactIntervals:
        """The parts of the intervals within [start, stop] (s): those ending before
        ``start`` or starting at or after ``stop`` dropped, the others cut to the span,
        ``still_open`` set where one is cut at ``stop``."""
        keep = (self.t_close > start) & (self.t_open < stop)
        d = {k: getattr(self, k)[keep] for k in FIELDS}
        d["still_open"] = d["still_open"] | (d["t_close"] > stop)
        d["t_open"] = np.maximum(d["t_open"], start)
        d["t_close"] = np.minimum(d["t_close"], stop)
        return ContactIntervals(**d)
