"""Units and the validation of scalar inputs.

railcar computes in SI units throughout (speeds in m/s); the command line, figures and reports
speak km/h. Every public function that takes a number checks it with one of the helpers below,
so that a string, a bool, a NaN or a negative value gives a :class:`~railcar.errors.RailcarError`
that names the quantity, the value and its unit, never a bare ``ValueError`` or a numpy
``TypeError`` from deep inside. Python and numpy integers and floats are accepted alike, and so are
0-d numpy arrays of them (``np.array(3.0)``, what a reduction such as ``np.sum`` of an array may give).
"""

from __future__ import annotations

import math
import numbers
import sys

from .errors import SpeedError, ValidationError

__all__ = [
    "KMH_PER_M_S",
    "as_array",
    "as_callable",
    "as_finite",
    "as_instance",
    "as_integer",
    "as_non_negative",
    "as_positive",
    "as_real",
    "as_speed",
    "kmh_to_m_s",
    "m_s_to_kmh",
    "shown",
    "unwrap_scalar",
]

#: km/h per m/s.
KMH_PER_M_S = 3.6


def kmh_to_m_s(speed_kmh: float) -> float:
    """A speed in km/h as m/s.

    Parameters
    ----------
    speed_kmh : float
        The speed, km/h (not checked: see :func:`as_speed`).

    Returns
    -------
    float
        The same speed, m/s: ``speed_kmh`` divided by :data:`KMH_PER_M_S`.
    """
    return speed_kmh / KMH_PER_M_S


def m_s_to_kmh(speed_m_s: float) -> float:
    """A speed in m/s as km/h.

    Parameters
    ----------
    speed_m_s : float
        The speed, m/s (not checked: see :func:`as_speed`).

    Returns
    -------
    float
        The same speed, km/h: ``speed_m_s`` times :data:`KMH_PER_M_S`.
    """
    return speed_m_s * KMH_PER_M_S


def _describe(name: str, unit: str) -> str:
    return f"{name} [{unit}]" if unit else name


#: The longest value repr an error message quotes in full.
SHOWN_LENGTH = 80


def shown(value: object) -> str:
    """``value``'s type and repr for an error message, on one line and cut short.

    The repr is cut to :data:`SHOWN_LENGTH` characters (a plant or a long array passed in the wrong
    place would otherwise fill the screen) and put on one line (a numpy array's repr breaks its rows:
    an error message is one line).

    Parameters
    ----------
    value : object
        Any value, typically the offending input of a validator.

    Returns
    -------
    str
        The type's name, a space and the repr with its runs of white space joined into single spaces,
        ending in ``...`` when cut to :data:`SHOWN_LENGTH` characters.
    """
    text = repr(value)
    if "\n" in text:
        text = " ".join(text.split())
    if len(text) > SHOWN_LENGTH:
        text = text[:SHOWN_LENGTH - 3] + "..."
    return f"{type(value).__name__} {text}"


def unwrap_scalar(value: object) -> object:
    """A 0-d numpy array of integers or floats as its numpy scalar; anything else unchanged.

    A 0-d array of bools, complex numbers or objects is returned unchanged, so that the validators
    then refuse it like the scalar it holds.

    Parameters
    ----------
    value : object
        Any value (numpy need not be loaded: without it the value cannot be an array).

    Returns
    -------
    object
        ``value[()]`` (a numpy integer or float) for a 0-d array of integers or floats, otherwise
        ``value`` itself.
    """
    numpy = sys.modules.get("numpy")  # no numpy loaded: the value cannot be an array
    if (numpy is not None and isinstance(value, numpy.ndarray) and value.ndim == 0
            and value.dtype.kind in "iuf"):
        return value[()]
    return value


def as_finite(name: str, value: object, unit: str = "", error: type[ValidationError] = ValidationError) -> float:
    """``value`` as a float, or ``error`` unless it is a finite real number (bool excluded), a 0-d
    array of one included.

    Parameters
    ----------
    name : str
        The quantity's name, as the error message names it.
    value : object
        The value to check: a Python or numpy real number, or a 0-d numpy array of one, in ``unit``.
    unit : str, optional
        The quantity's SI unit (``"m/s"``), shown in brackets after ``name`` in the message; the value is
        not converted. Empty (the default): no unit shown.
    error : type, optional
        The :class:`~railcar.errors.RailcarError` subclass to raise (:class:`~railcar.errors.ValidationError`
        by default; callers pass their own, such as :class:`~railcar.errors.SpeedError` or
        :class:`~railcar.errors.DesignError`).

    Returns
    -------
    float
        ``value`` as a Python float, in ``unit``.

    Raises
    ------
    ValidationError
        (or the given ``error``) When ``value`` is not a real number (a bool, a string, a complex
        number, ``None``), or is NaN or infinite.
    """
    scalar = unwrap_scalar(value)
    if isinstance(scalar, bool) or not isinstance(scalar, numbers.Real):
        raise error(f"{_describe(name, unit)} must be a number, got {type(value).__name__} {value!r}")
    number = float(scalar)
    if not math.isfinite(number):
        raise error(f"{_describe(name, unit)} must be finite, got {number!r}")
    return number


def as_real(name: str, value: object, unit: str = "", error: type[ValidationError] = ValidationError) -> float:
    """``value`` as a float, or ``error`` unless it is a real number that is not NaN.

    Infinities are allowed: the spectral abscissa of a system without states is ``-inf``.

    Parameters
    ----------
    name : str
        The quantity's name, as the error message names it.
    value : object
        The value to check: a Python or numpy real number, or a 0-d numpy array of one, in ``unit``.
    unit : str, optional
        The quantity's SI unit, shown in brackets after ``name`` in the message; the value is not
        converted. Empty (the default): no unit shown.
    error : type, optional
        The :class:`~railcar.errors.RailcarError` subclass to raise (:class:`~railcar.errors.ValidationError`
        by default).

    Returns
    -------
    float
        ``value`` as a Python float (possibly ``inf`` or ``-inf``), in ``unit``.

    Raises
    ------
    ValidationError
        (or the given ``error``) When ``value`` is not a real number (a bool, a string, a complex
        number, ``None``) or is NaN.
    """
    scalar = unwrap_scalar(value)
    if isinstance(scalar, bool) or not isinstance(scalar, numbers.Real):
        raise error(f"{_describe(name, unit)} must be a number, got {shown(value)}")
    number = float(scalar)
    if math.isnan(number):
        raise error(f"{_describe(name, unit)} must not be NaN, got {number!r}")
    return number


def as_positive(name: str, value: object, unit: str = "", error: type[ValidationError] = ValidationError) -> float:
    """``value`` as a float, or ``error`` unless it is finite and above zero.

    Parameters
    ----------
    name : str
        The quantity's name, as the error message names it.
    value : object
        The value to check: a Python or numpy real number, or a 0-d numpy array of one, in ``unit``.
    unit : str, optional
        The quantity's SI unit, shown in brackets after ``name`` in the message; the value is not
        converted. Empty (the default): no unit shown.
    error : type, optional
        The :class:`~railcar.errors.RailcarError` subclass to raise (:class:`~railcar.errors.ValidationError`
        by default).

    Returns
    -------
    float
        ``value`` as a Python float, in ``unit``.

    Raises
    ------
    ValidationError
        (or the given ``error``) When ``value`` is not a finite real number (see :func:`as_finite`) or
        is zero or negative.
    """
    number = as_finite(name, value, unit, error)
    if number <= 0.0:
        raise error(f"{_describe(name, unit)} must be positive, got {number!r}")
    return number


def as_non_negative(name: str, value: object, unit: str = "",
                    error: type[ValidationError] = ValidationError) -> float:
    """``value`` as a float, or ``error`` unless it is finite and not below zero.

    Parameters
    ----------
    name : str
        The quantity's name, as the error message names it.
    value : object
        The value to check: a Python or numpy real number, or a 0-d numpy array of one, in ``unit``.
    unit : str, optional
        The quantity's SI unit, shown in brackets after ``name`` in the message; the value is not
        converted. Empty (the default): no unit shown.
    error : type, optional
        The :class:`~railcar.errors.RailcarError` subclass to raise (:class:`~railcar.errors.ValidationError`
        by default).

    Returns
    -------
    float
        ``value`` as a Python float, in ``unit``.

    Raises
    ------
    ValidationError
        (or the given ``error``) When ``value`` is not a finite real number (see :func:`as_finite`) or
        is negative.
    """
    number = as_finite(name, value, unit, error)
    if number < 0.0:
        raise error(f"{_describe(name, unit)} must not be negative, got {number!r}")
    return number


def as_integer(name: str, value: object, minimum: int | None = None,
               error: type[ValidationError] = ValidationError) -> int:
    """``value`` as an int, or ``error`` unless it is an integer of at least ``minimum``.

    Python and numpy integers are accepted, and so is a 0-d numpy array of one; a bool or a float
    (even ``3.0``) is not.

    Parameters
    ----------
    name : str
        The quantity's name, as the error message names it.
    value : object
        The value to check (a count, dimensionless).
    minimum : int or None, optional
        The smallest value allowed; ``None`` (the default) for no bound.
    error : type, optional
        The :class:`~railcar.errors.RailcarError` subclass to raise (:class:`~railcar.errors.ValidationError`
        by default).

    Returns
    -------
    int
        ``value`` as a Python int.

    Raises
    ------
    ValidationError
        (or the given ``error``) When ``value`` is not an integer, or is below ``minimum``.
    """
    scalar = unwrap_scalar(value)
    if isinstance(scalar, bool) or not isinstance(scalar, numbers.Integral):
        raise error(f"{name} must be an integer, got {type(value).__name__} {value!r}")
    number = int(scalar)
    if minimum is not None and number < minimum:
        raise error(f"{name} must be at least {minimum}, got {number}")
    return number


def as_speed(speed_m_s: object) -> float:
    """A vehicle speed in m/s, or :class:`~railcar.errors.SpeedError` unless finite and positive.

    Parameters
    ----------
    speed_m_s : object
        The speed, m/s: a Python or numpy real number, or a 0-d numpy array of one.

    Returns
    -------
    float
        The speed as a Python float, m/s.

    Raises
    ------
    SpeedError
        When ``speed_m_s`` is not a real number, is NaN or infinite, or is zero or negative.
    """
    return as_positive("speed", speed_m_s, "m/s", SpeedError)


def as_array(name: str, value: object, error: type[ValidationError] = ValidationError, ndim: int | None = None,
             finite: bool = True, complex_values: bool = False):
    """``value`` as a float (with ``complex_values`` a complex) numpy array, or ``error`` unless valid.

    Valid is an array (or nested sequence) of numbers, bools excluded, with ``ndim`` dimensions when
    given and, with ``finite``, no NaN or infinite entry. An array of the right kind is returned
    without a copy.

    Parameters
    ----------
    name : str
        The array's name, as the error message names it.
    value : object
        The value to check: a numpy array or a nested sequence of numbers, in the quantity's SI unit
        (not converted).
    error : type, optional
        The :class:`~railcar.errors.RailcarError` subclass to raise (:class:`~railcar.errors.ValidationError`
        by default).
    ndim : int or None, optional
        The number of dimensions required; ``None`` (the default) accepts any.
    finite : bool, optional
        Refuse NaN and infinite entries (real and imaginary parts); default ``True``.
    complex_values : bool, optional
        Accept complex entries and return a complex array; default ``False`` (real entries only, a float
        array).

    Returns
    -------
    numpy.ndarray
        ``value`` as an array of dtype float (complex with ``complex_values``); ``value`` itself when it
        is already an array of that dtype.

    Raises
    ------
    ValidationError
        (or the given ``error``) When ``value`` is ragged, holds something other than numbers (bools
        included, and complex numbers without ``complex_values``), has not ``ndim`` dimensions, or,
        with ``finite``, has a NaN or infinite entry.
    """
    import numpy as np

    kinds = "iufc" if complex_values else "iuf"
    try:
        array = np.asarray(value)
    except (TypeError, ValueError):  # a ragged sequence
        raise error(f"{name} must be an array of numbers, got {shown(value)}") from None
    if array.dtype.kind not in kinds:
        expected = "numbers" if complex_values else "real numbers"
        raise error(f"{name} must be an array of {expected}, got {shown(value)}")
    array = array.astype(complex if complex_values else float, copy=False)
    if ndim is not None and array.ndim != ndim:
        raise error(f"{name} must be a {ndim}-d array, got shape {array.shape}: {shown(value)}")
    if finite and array.size:
        # min and max carry a NaN through and show an infinity, without a mask the array's size
        parts = (array.real, array.imag) if complex_values else (array,)
        if not all(np.isfinite(part.min()) and np.isfinite(part.max()) for part in parts):
            raise error(f"{name} has non-finite entries: {shown(value)}")
    return array


def as_callable(name: str, value: object, error: type[ValidationError] = ValidationError,
                what: str = "a function") -> object:
    """``value``, or ``error`` unless it can be called.

    Parameters
    ----------
    name : str
        The argument's name, as the error message names it.
    value : object
        The value to check.
    error : type, optional
        The :class:`~railcar.errors.RailcarError` subclass to raise (:class:`~railcar.errors.ValidationError`
        by default).
    what : str, optional
        What ``value`` should be, in the message ("must be ``what``"); default ``"a function"``.

    Returns
    -------
    callable
        ``value`` itself.

    Raises
    ------
    ValidationError
        (or the given ``error``) When ``value`` is not callable.
    """
    if not callable(value):
        raise error(f"{name} must be {what}, got {shown(value)}")
    return value


def as_instance(name: str, value: object, kind: type | tuple[type, ...], what: str,
                error: type[ValidationError] = ValidationError) -> object:
    """``value``, or ``error`` unless it is an instance of ``kind`` (``what`` names it in the message).

    Parameters
    ----------
    name : str
        The argument's name, as the error message names it.
    value : object
        The value to check.
    kind : type or tuple of type
        The class (or classes) ``value`` must be an instance of, as for :func:`isinstance`.
    what : str
        What ``value`` should be, in the message ("must be ``what``"), e.g. ``"a Plant"``.
    error : type, optional
        The :class:`~railcar.errors.RailcarError` subclass to raise (:class:`~railcar.errors.ValidationError`
        by default).

    Returns
    -------
    object
        ``value`` itself.

    Raises
    ------
    ValidationError
        (or the given ``error``) When ``value`` is not an instance of ``kind``.
    """
    if not isinstance(value, kind):
        raise error(f"{name} must be {what}, got {shown(value)}")
    return value
