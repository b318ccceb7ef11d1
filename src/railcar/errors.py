"""Exceptions raised by railcar.

Every error that a user can cause (a bad parameter file, an impossible request)
is a subclass of :class:`RailcarError`, so that the command line can print one
clear line and exit with status 2 instead of a traceback.
"""

from __future__ import annotations


class RailcarError(Exception):
    """Base class of every error that names a problem with the user's input."""


class ParameterError(RailcarError, ValueError):
    """An invalid vehicle parameter: unknown, missing, wrong type, non-finite or out of range.

    Attributes
    ----------
    key:
        The parameter name (or file section) concerned, or ``None``.
    value:
        The offending value, or ``None`` when the value is missing.
    """

    def __init__(self, message: str, key: str | None = None, value: object = None) -> None:
        super().__init__(message)
        self.key = key
        self.value = value


class SpeedError(RailcarError, ValueError):
    """A vehicle speed that is not a finite positive number (or an invalid speed range)."""


class SensorLayoutError(RailcarError, ValueError):
    """An unknown sensor layout or a custom layout naming unknown degrees of freedom."""


class AnalysisError(RailcarError, ArithmeticError):
    """An analysis that cannot give a meaningful answer (for example a singular H_rho)."""


class RelativeDegreeError(AnalysisError):
    """The plant has no uniform relative degree, or its first non-zero Markov parameter is singular."""


class ExportError(RailcarError, OSError):
    """An export that cannot be written (unknown format, unwritable destination)."""


class DesignError(RailcarError, ValueError):
    """A controller design that cannot be carried out as asked."""


class AssumptionError(DesignError):
    """An assumption of the paper's Theorem 1 fails; ``check`` is the failed :class:`AssumptionCheck`."""

    def __init__(self, message: str, check: object = None) -> None:
        super().__init__(message)
        self.check = check


class NotControllableError(AssumptionError):
    """The plant is not controllable (Theorem 1 asks for a completely controllable plant)."""


class NotObservableError(AssumptionError):
    """The plant is not observable (Theorem 1 asks for a completely observable plant)."""


class NonMinimumPhaseError(AssumptionError):
    """Assumption (i): an invariant zero is not in the open left half plane."""


class UnmatchedDisturbanceError(AssumptionError):
    """Assumption (ii): the disturbance input is not in the range of B."""


class SingularMarkovParameterError(AssumptionError):
    """Assumption (iii): H_rho is singular, the relative degree is not uniform, or a lower
    Markov parameter is not zero."""


class OrderError(AssumptionError):
    """nu < rho: the controller would not be proper."""


class NotHurwitzError(AssumptionError):
    """Conditions (10), (11), (14) or (12): a polynomial or W is not Hurwitz."""


class UnstableDesignError(DesignError):
    """The closed loop of the plant and the realised controller is not stable."""
