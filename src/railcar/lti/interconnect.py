"""Output feedback of a plant and a controller, with every signal named.

The plant is a :class:`~railcar.lti.named.NamedSystem` with a control input group ``u`` and a
measured output group ``y = C_y x + sum_g D_yg w_g`` (strictly proper in u); the controller a
realisation ``x_c_dot = A_c x_c + B_c v``, ``u = C_c x_c + D_c v`` whose input is what the
sensors report, ``v = y + n`` with ``n`` the sensor noise. Then::

    x_dot   = (A + B_u D_c C_y) x + B_u C_c x_c + sum_g (B_g + B_u D_c D_yg) w_g + B_u D_c n
    x_c_dot = B_c C_y x + A_c x_c + sum_g B_c D_yg w_g + B_c n
    u       = D_c C_y x + C_c x_c + sum_g D_c D_yg w_g + D_c n

and every plant output ``z_o = C_o x + D_ou u + sum_g D_og w_g`` follows with u substituted.
The closed loop has state ``[x; x_c]``, the plant's exogenous input groups plus ``sensor_noise``,
and the plant's output groups plus ``control``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..errors import InterconnectionError
from ..units import as_instance, shown
from .named import NamedSystem
from .statespace import StateSpaceRealization

__all__ = ["NOISE_GROUP", "feedback"]

#: Name of the closed loop's input group of sensor noise (added to what the controller sees).
NOISE_GROUP = "sensor_noise"


def feedback(plant: NamedSystem, controller: StateSpaceRealization, control: str = "control",
             measured: str = "measured", noise_names: Sequence[str] | None = None,
             name: str = "closed_loop") -> NamedSystem:
    """The closed loop of ``plant`` and ``controller`` (input ``y + n``, output ``u``), see the module
    docstring.

    The closed loop has the state ``[x; x_c]`` (the controller's states named ``controller_1``,
    ``controller_2``, ...), the plant's input groups other than ``control`` plus
    :data:`NOISE_GROUP`, and the plant's output groups plus ``control`` (the control input,
    named as in the plant).

    Parameters
    ----------
    plant : NamedSystem
        The plant, with the input group ``control`` and the output group ``measured``, in SI
        units; its measured outputs must not depend directly on the control input.
    controller : StateSpaceRealization
        ``x_c_dot = A_c x_c + B_c v``, ``u = C_c x_c + D_c v``, with one input per measured
        output and one output per control input (``A_c`` in 1/s).
    control : str, optional
        Name of the plant's control input group; default ``"control"``.
    measured : str, optional
        Name of the plant's measured output group; default ``"measured"``.
    noise_names : sequence of str or None, optional
        Names of the sensor noise inputs, one per measured output; ``None`` (the default) gives
        ``noise_<measured output name>``. Each is in the unit of its measured output.
    name : str, optional
        Name of the closed loop; default ``"closed_loop"``.

    Returns
    -------
    NamedSystem
        The closed loop.

    Raises
    ------
    railcar.errors.InterconnectionError
        If ``plant`` is not a :class:`~railcar.lti.named.NamedSystem` or ``controller`` not a
        :class:`~railcar.lti.statespace.StateSpaceRealization`, ``control``, ``measured`` or
        ``name`` is not a string, ``noise_names`` is not a sequence of names, the plant has no
        such group, the controller's inputs and outputs do not match the measured outputs and
        controls, the measured outputs depend directly on the control (an algebraic loop), or
        the number of noise names differs from the number of measured outputs.
    """
    as_instance("plant", plant, NamedSystem, "a NamedSystem", InterconnectionError)
    as_instance("controller", controller, StateSpaceRealization, "a StateSpaceRealization", InterconnectionError)
    for label, value in (("control", control), ("measured", measured), ("name", name)):
        if not isinstance(value, str):
            raise InterconnectionError(f"{label} must be a string (a signal group name), got {shown(value)}")
    if noise_names is not None and (isinstance(noise_names, str) or not isinstance(noise_names, Sequence)):
        raise InterconnectionError(f"noise_names must be a sequence of names, got {shown(noise_names)}")
    for group, kind in ((control, plant.B), (measured, plant.C)):
        if group not in kind:
            raise InterconnectionError(f"the plant has no {'input' if kind is plant.B else 'output'} group "
                                       f"{group!r}")
    B_u, C_y = plant.B[control], plant.C[measured]
    n_u, n_y = B_u.shape[1], C_y.shape[0]
    if controller.n_inputs != n_y or controller.n_outputs != n_u:
        raise InterconnectionError(f"the controller maps {controller.n_inputs} inputs to {controller.n_outputs} "
                                   f"outputs; the plant measures {n_y} signals and takes {n_u} controls")
    if np.any(plant.feedthrough(measured, control)):
        raise InterconnectionError("the measured outputs depend directly on the control input: the loop "
                                   "would be algebraic")
    Ac, Bc, Cc, Dc = controller.A, controller.B, controller.C, controller.D
    nc = controller.order
    exogenous = [g for g in plant.input_groups if g != control]

    A = np.block([[plant.A + B_u @ Dc @ C_y, B_u @ Cc], [Bc @ C_y, Ac]])
    B: dict[str, np.ndarray] = {}
    D_u: dict[str, np.ndarray] = {}  # u's feedthrough from each closed-loop input group
    for g in exogenous:
        D_yg = plant.feedthrough(measured, g)
        B[g] = np.vstack([plant.B[g] + B_u @ Dc @ D_yg, Bc @ D_yg])
        D_u[g] = Dc @ D_yg
    B[NOISE_GROUP] = np.vstack([B_u @ Dc, Bc])
    D_u[NOISE_GROUP] = Dc.copy()
    control_row = np.hstack([Dc @ C_y, Cc])

    C: dict[str, np.ndarray] = {}
    D: dict[tuple[str, str], np.ndarray] = {}
    for o in plant.output_groups:
        D_ou = plant.feedthrough(o, control)
        C[o] = np.hstack([plant.C[o], np.zeros((plant.C[o].shape[0], nc))]) + D_ou @ control_row
        for g in B:
            direct = plant.feedthrough(o, g) if g in plant.B else 0.0
            D[(o, g)] = direct + D_ou @ D_u[g]
    C[control] = control_row
    for g in B:
        D[(control, g)] = D_u[g]

    measured_names = plant.output_names[measured]
    noise = tuple(noise_names) if noise_names is not None else tuple(f"noise_{s}" for s in measured_names)
    if len(noise) != n_y:
        raise InterconnectionError(f"{len(noise)} noise names for {n_y} measured outputs")
    input_names = {g: plant.input_names[g] for g in exogenous} | {NOISE_GROUP: noise}
    output_names = dict(plant.output_names) | {control: plant.input_names[control]}
    state_names = tuple(plant.state_names) + tuple(f"controller_{i + 1}" for i in range(nc))
    return NamedSystem(A, B, C, D, state_names, input_names, output_names, name=name)
