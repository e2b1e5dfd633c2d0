"""Exceptions raised by gearsim.

Every error derives from :class:`GearsimError` and from the built-in class a caller would
already catch (``ValueError`` or ``TypeError``), and its message names the parameter, the
value given and the valid range.

Examples
--------
>>> import gearsim
>>> try:
...     gearsim.Gear(25, module=-2e-3, face_width=0.02, bore_radius=0.01)
... except gearsim.errors.ParameterError as e:
...     print(e)
module = -0.002 is out of range: a finite number > 0 (m)
"""

from __future__ import annotations

__all__ = ["GearsimError", "ParameterError", "ParameterTypeError", "GeometryError", "SolverError", "ContactChatter",
           "MemoryLimitError", "ConfigError",
           "SweepError", "FileFormatError",
           "ValidityWarning"]


class GearsimError(Exception):
    """Base class of every gearsim error."""


class ParameterError(GearsimError, ValueError):
    """A parameter value is outside its valid range (or NaN/inf)."""


class ParameterTypeError(GearsimError, TypeError):
    """A parameter has the wrong type (for example a non-integer tooth count)."""


class GeometryError(ParameterError):
    """The gears are valid one by one but cannot mesh as given (interference, contact ratio
    below 1, a crack that leaves no ligament)."""


class SolverError(GearsimError, RuntimeError):
    """The integrator failed (step-size underflow, step limit, NaN). ``time`` is the
    simulated time reached (s); no partial result is returned."""

    def __init__(self, message: str, time: float) -> None:
        super().__init__(message)
        self.time = time


class ContactChatter(SolverError):
    """A tooth pair of a per-pair run (docs/real_gears.md §2.6) opened or closed more than 64
    times within one mesh period beyond what its separation and the gears' vibration explain
    (4 per harmonic of an imposed transmission error, 2 per form-deviation cycle, 4 per
    cycle of the model's fastest oscillation): it kept touching and leaving its flank, each
    switch a restart of the integration, and the run was stopped rather than left to crawl
    to ``max_steps``. ``time`` is when (s), ``pinion_tooth`` and ``wheel_tooth`` name the
    pair, ``pit`` tells a spall's pit strip, ``events`` the openings and closings counted; the
    message says how to avoid it (more mesh damping, ungated damping, backlash, a tighter
    ``rtol``). No partial result is returned."""

    def __init__(self, message: str, time: float, pinion_tooth: int, wheel_tooth: int, pit: bool, events: int) -> None:
        super().__init__(message, time)
        self.pinion_tooth = pinion_tooth
        self.wheel_tooth = wheel_tooth
        self.pit = pit
        self.events = events

    def __reduce__(self) -> tuple[type, tuple[str, float, int, int, bool, int]]:
        # the default pickles args = (message,) only, which __init__ cannot take back
        return (type(self), (str(self), self.time, self.pinion_tooth, self.wheel_tooth, self.pit, self.events))


class SignalNotKeptError(ParameterError, AttributeError):
    """A signal of a :class:`~gearsim.Response` simulated with ``outputs=`` that was not kept.

    Also an ``AttributeError``, so ``hasattr(r, "x_p")`` and ``getattr(r, "x_p", None)`` tell
    whether a record holds a signal."""


class MemoryLimitError(GearsimError, ValueError):
    """An output (a transform, a simulated record) would exceed the memory limit, or a
    simulated record the memory available now; the message gives the size and how to reduce
    it."""


class ConfigError(ParameterError):
    """A run configuration file (``gearsim simulate CONFIG.toml``) is missing, is not valid
    TOML, or has an unknown key, a value of the wrong type or out of range; the message is one
    line naming the file and the key."""


class FileFormatError(GearsimError, ValueError):
    """A file given to :func:`gearsim.load` is not a gearsim result it can read: damaged or
    truncated, not an ``.npz`` at all (a text file), an ``.npz`` without gearsim's metadata,
    or written by a newer gearsim in a format this version does not know. The message names
    the file, says what it is and what was expected. A missing file raises
    ``FileNotFoundError`` as usual."""


class SweepError(GearsimError, ValueError):
    """Some cases of a sweep could not be simulated (the kernel refused the geometry, the
    integrator failed); the message names the first one. Every other case finished and, with
    ``store=``, is stored. ``case`` is the first failed case's index and ``parameters`` its
    parameters; ``failures`` lists ``(index, parameters, message)`` of every failed case;
    ``result`` is the sweep's ``xarray.Dataset`` of the finished cases."""

    def __init__(self, message: str, case: int, parameters: dict, failures: list, result: object) -> None:
        super().__init__(message)
        self.case = case
        self.parameters = parameters
        self.failures = failures
        self.result = result


class ValidityWarning(UserWarning):
    """A model is used outside the range where its source fitted or validated it (for
    example the Sainsot fillet-foundation fit for a very small bore; the message gives the
    bore radii that bring it back), or a value is valid but implausible for a gear, most
    likely a unit slip (``module = 3.0 m ... is it in mm? pass 0.003``; the bounds are listed
    in the docstrings of :class:`~gearsim.Gear` and :class:`~gearsim.System`), or an output
    that fits in memory but is large: a simulation record above half the memory limit (1 GiB
    by default; docs/integrator.md). It is raised at the line that built the gear or system,
    or that asked for the output."""
