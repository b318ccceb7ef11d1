"""Every exception railcar raises for a problem with the user's input or request.

All of them derive from :class:`RailcarError`, so that the command line can print one clear
line and exit with status 2 instead of a traceback, and a caller can catch them all at once.
Each also derives from the built-in exception a Python programmer would expect
(``ValueError`` for a bad value, ``ArithmeticError`` for an analysis without an answer,
``OSError`` for a file that cannot be written).

The tree::

    RailcarError
      ValidationError                 a value that is not finite, positive, an integer ...
        ParameterError                  a vehicle parameter or parameter file
        SpeedError                      a speed or speed range
        SensorLayoutError               a sensor layout
        SignalError                     an unknown input or output group or signal name
        FractionError                   a matrix fraction that cannot be formed or realised
        SimulationError                 a simulation that cannot be run as asked
        DisturbanceError                a disturbance signal that cannot be formed
        DigitalImplementationError      settings of a sampled (digital) implementation
        InterconnectionError            a plant and a controller that do not fit together
        ExperimentError                 settings of a study that cannot be run
          ControllerSelectionError        an unknown controller, or a layout it cannot use
        UncertaintyError                an uncertainty model or its file
        ParallelError                   a worker pool or cluster that cannot be used
      AnalysisError                   an analysis without a meaningful answer
        RelativeDegreeError
      DesignError                     a controller design that cannot be carried out
        AssumptionError                 an assumption of the paper's Theorem 1 fails
          NotControllableError, NotObservableError, NonMinimumPhaseError,
          UnmatchedDisturbanceError, SingularMarkovParameterError, OrderError, NotHurwitzError
        NoFeasibleDesignError           a constrained design search found nothing
        UnstableDesignError
      ExportError                     an output that cannot be written
      PlausibilityWarning             a valid value outside the range of real vehicles (a warning)
      ModelRangeWarning               a result where the linear model no longer holds
      StoredResultWarning             stored results that cannot be used and are computed again
    Interrupted (a BaseException)     a signal stopped the run
"""

from __future__ import annotations

__all__ = [
    "AnalysisError",
    "AssumptionError",
    "ControllerSelectionError",
    "DesignError",
    "DigitalImplementationError",
    "DisturbanceError",
    "ExperimentError",
    "ExportError",
    "FractionError",
    "InterconnectionError",
    "Interrupted",
    "ModelRangeWarning",
    "NoFeasibleDesignError",
    "NonMinimumPhaseError",
    "NotControllableError",
    "NotHurwitzError",
    "NotObservableError",
    "OrderError",
    "ParallelError",
    "ParameterError",
    "PlausibilityWarning",
    "RailcarError",
    "RelativeDegreeError",
    "SensorLayoutError",
    "SignalError",
    "SimulationError",
    "SingularMarkovParameterError",
    "SpeedError",
    "StoredResultWarning",
    "UncertaintyError",
    "UnmatchedDisturbanceError",
    "UnstableDesignError",
    "ValidationError",
]


class RailcarError(Exception):
    """Base class of every error that names a problem with the user's input."""


class ValidationError(RailcarError, ValueError):
    """A value of the wrong kind: not a number, not finite, not positive, not an integer."""


class ParameterError(ValidationError):
    """An invalid vehicle parameter: unknown, missing, wrong type, non-finite or out of range.

    Parameters
    ----------
    message : str
        The one-line explanation, naming the parameter and the value.
    key : str or None, optional
        The parameter name (or file section) concerned; ``None`` (the default) when there is none.
    value : object, optional
        The offending value, as given (a number in the parameter's SI unit, a string from a file);
        ``None`` (the default) when the value is missing.

    Attributes
    ----------
    key : str or None
        The parameter name (or file section) concerned, or ``None``.
    value : object
        The offending value, or ``None`` when the value is missing.
    """

    def __init__(self, message: str, key: str | None = None, value: object = None) -> None:
        super().__init__(message)
        self.key = key
        self.value = value


class SpeedError(ValidationError):
    """A vehicle speed that is not a finite positive number (or an invalid speed range)."""


class SensorLayoutError(ValidationError):
    """An unknown sensor layout or a custom layout naming unknown degrees of freedom."""


class SignalError(ValidationError):
    """An unknown input or output group, or an unknown signal name."""


class FractionError(ValidationError):
    """A matrix fraction that cannot be formed or realised (shapes, non-row-reduced denominator)."""


class SimulationError(ValidationError):
    """A simulation that cannot be run as asked (grid, shapes, hold)."""


class DisturbanceError(ValidationError):
    """A disturbance signal that cannot be formed as asked."""


class DigitalImplementationError(ValidationError):
    """Settings of a sampled (digital) implementation that cannot be simulated, or a diverging sampled loop."""


class InterconnectionError(ValidationError):
    """A plant and a controller whose signals do not fit together."""


class ExperimentError(ValidationError):
    """Settings of a study (the paper's experiment) that cannot be run."""


class ControllerSelectionError(ExperimentError):
    """An unknown controller name, or a sensor layout the named controller cannot be designed on."""


class UncertaintyError(ValidationError):
    """An uncertainty model (its file, a parameter's interval or distribution) that cannot be used."""


class ParallelError(ValidationError):
    """A worker pool or a cluster that cannot be used (no dask, no scheduler at the address)."""


class AnalysisError(RailcarError, ArithmeticError):
    """An analysis that cannot give a meaningful answer (for example a singular ``H_rho``)."""


class RelativeDegreeError(AnalysisError):
    """The plant has no uniform relative degree, or its first non-zero Markov parameter is singular."""


class PlausibilityWarning(RailcarError, UserWarning):  # noqa: N818 (a warning, named as one)
    """A value that is valid but outside the range of real vehicles.

    The command line's ``--strict`` turns it into an error.
    """


class ModelRangeWarning(RailcarError, UserWarning):  # noqa: N818 (a warning, named as one)
    """A result that lies where the linear model no longer holds (a wheelset in flange contact, say)."""


class StoredResultWarning(RailcarError, UserWarning):  # noqa: N818 (a warning, named as one)
    """Stored results that could not be used (a damaged or foreign line) and are computed again."""


class ExportError(RailcarError, OSError):
    """An export that cannot be written (unknown format, unwritable destination)."""


class DesignError(RailcarError, ValueError):
    """A controller design that cannot be carried out as asked."""


class AssumptionError(DesignError):
    """An assumption of the paper's Theorem 1 fails; ``check`` is the failed assumption check.

    Parameters
    ----------
    message : str
        The one-line explanation: the paper's reference of the assumption and why it fails.
    check : AssumptionCheck or None, optional
        The failed check (``railcar.controllers.sliding_manifold.AssumptionCheck``: its name, whether it
        passed, the detail, the paper's reference and its numbers); ``None`` (the default) when there is none.

    Attributes
    ----------
    check : AssumptionCheck or None
        The failed check given, or ``None``.
    """

    def __init__(self, message: str, check: object = None) -> None:
        super().__init__(message)
        self.check = check


class NotControllableError(AssumptionError):
    """The plant is not controllable (Theorem 1 asks for a completely controllable plant).

    Parameters
    ----------
    message : str
        The one-line explanation: the paper's reference and the smallest singular value ratio of the
        scaled PBH pencil.
    check : AssumptionCheck or None, optional
        The failed check, named ``"controllable"`` (see :class:`AssumptionError`); ``None`` (the default)
        when there is none.
    """


class NotObservableError(AssumptionError):
    """The plant is not observable (Theorem 1 asks for a completely observable plant).

    Parameters
    ----------
    message : str
        The one-line explanation: the paper's reference and the smallest singular value ratio of the
        scaled PBH pencil.
    check : AssumptionCheck or None, optional
        The failed check, named ``"observable"`` (see :class:`AssumptionError`); ``None`` (the default)
        when there is none.
    """


class NonMinimumPhaseError(AssumptionError):
    """Assumption (i): an invariant zero is not in the open left half plane.

    Parameters
    ----------
    message : str
        The one-line explanation: the paper's reference and the largest real part of the invariant zeros.
    check : AssumptionCheck or None, optional
        The failed check, named ``"minimum_phase"`` (see :class:`AssumptionError`); ``None`` (the default)
        when there is none.
    """


class UnmatchedDisturbanceError(AssumptionError):
    """Assumption (ii): the disturbance input is not in the range of B.

    Parameters
    ----------
    message : str
        The one-line explanation: the paper's reference and the unmatched fraction of the disturbance input.
    check : AssumptionCheck or None, optional
        The failed check, named ``"matched_disturbance"`` (see :class:`AssumptionError`); ``None`` (the
        default) when there is none.
    """


class SingularMarkovParameterError(AssumptionError):
    """Assumption (iii): ``H_rho`` is singular, the relative degree is not uniform, or a lower
    Markov parameter is not zero.

    Parameters
    ----------
    message : str
        The one-line explanation: the paper's reference and what fails.
    check : AssumptionCheck or None, optional
        The failed check, named ``"relative_degree"`` or ``"H_rho_invertible"`` (see
        :class:`AssumptionError`); ``None`` (the default) when there is none.
    """


class OrderError(AssumptionError):
    """``nu < rho``: the controller would not be proper.

    Parameters
    ----------
    message : str
        The one-line explanation: the paper's reference, ``nu`` and ``rho``.
    check : AssumptionCheck or None, optional
        The failed check, named ``"nu_at_least_rho"`` (see :class:`AssumptionError`); ``None`` (the default)
        when there is none.
    """


class NotHurwitzError(AssumptionError):
    """Conditions (10), (11), (14) or (12): a polynomial or W is not Hurwitz.

    Parameters
    ----------
    message : str
        The one-line explanation: the paper's condition and the largest real part of the roots.
    check : AssumptionCheck or None, optional
        The failed check, named ``"condition_10"``, ``"condition_11"``, ``"condition_14"`` or
        ``"condition_12"`` (see :class:`AssumptionError`); ``None`` (the default) when there is none.
    """


class NoFeasibleDesignError(DesignError):
    """A constrained design search found no candidate that meets the constraints; ``search`` holds
    every candidate with its figures (the evidence).

    Parameters
    ----------
    message : str
        The one-line explanation: the search, its constraints and the evidence in short.
    search : list of dict or None, optional
        The search's record: one dict per candidate with its settings and figures (raised with one by
        :class:`~railcar.controllers.ConstrainedSlidingDesigner` and :class:`~railcar.controllers.LQGDesigner`);
        ``None`` (the default) when there is none.

    Attributes
    ----------
    search : list of dict or None
        The ``search`` given.
    """

    def __init__(self, message: str, search: object = None) -> None:
        super().__init__(message)
        self.search = search


class UnstableDesignError(DesignError):
    """The closed loop of the plant and the realised controller is not stable."""


class Interrupted(BaseException):
    """The run was interrupted by a signal (Ctrl-C, SIGTERM).

    The command line exits 128 + the signal number after the ``finally`` blocks have cleaned up.
    Not a :class:`RailcarError`: like ``KeyboardInterrupt`` it must pass every ``except Exception``.

    Parameters
    ----------
    signal_number : int
        The number of the signal that stopped the run (2 for SIGINT, 15 for SIGTERM).

    Attributes
    ----------
    signal_number : int
        The ``signal_number`` given.
    """

    def __init__(self, signal_number: int) -> None:
        super().__init__(signal_number)
        self.signal_number = signal_number

    @property
    def exit_status(self) -> int:
        """The command line's exit status for this signal: 128 + the signal number (130 for SIGINT)."""
        return 128 + self.signal_number
