"""The time-frequency transforms and the module-wide memory limit under their documented
module name: :func:`spwvd`, :func:`stransform`, :func:`istransform`, :func:`cwt`,
:func:`max_component` (defined in :mod:`gearsim.signal`) and :func:`set_memory_limit`,
:func:`get_memory_limit`, :func:`temporary_memory_limit` (the limit every kernel that
allocates a large output honours, simulations included).

Examples
--------
>>> import gearsim.timefrequency as tf
>>> tf.get_memory_limit() == tf.DEFAULT_MEMORY_LIMIT
True
"""

from __future__ import annotations

from ._memory import DEFAULT_MEMORY_LIMIT, get_memory_limit, set_memory_limit, temporary_memory_limit
from .signal.wavelet import cwt
from .signal.peaks import MaxComponent, max_component
from .signal.timefrequency import TimeFrequency, istransform, spwvd, stransform

__all__ = ["TimeFrequency", "MaxComponent", "spwvd", "stransform", "istransform", "cwt", "max_component",
           "DEFAULT_MEMORY_LIMIT", "set_memory_limit", "get_memory_limit", "temporary_memory_limit"]
