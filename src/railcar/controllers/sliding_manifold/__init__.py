"""The paper's controller: the MIMO high-order sliding-manifold output feedback of Theorem 1.

* :mod:`.assumptions` every assumption of Theorem 1 as a named check;
* :mod:`.pbh` the controllability and observability tests on a scaled pencil;
* :mod:`.designer` the four-step design procedure (:class:`SlidingManifoldDesigner`);
* :mod:`.controller` the designed controller, its left matrix fraction (15) and realisation;
* :mod:`.eps_scan` the choice of eps and eps_0 (:class:`EpsScan`);
* :mod:`.loop` the eps-robust closed loop used for its poles and simulation;
* :mod:`.manifold` the time-varying manifold eta(t) of equations (4)-(6).
"""

from .assumptions import AssumptionCheck, AssumptionReport
from .constrained import ConstrainedSlidingDesigner, disturbance_rms_ratio, disturbance_rms_ratios
from .controller import SlidingManifoldController
from .designer import SlidingManifoldDesigner, boundary_layer_roots
from .eps_scan import EpsScan, eps_for_separation, scan_eps
from .loop import equivalent_closed_loop, equivalent_closed_loop_matrix
from .manifold import TimeVaryingManifold, manifold_coefficients

__all__ = [
    "AssumptionCheck",
    "AssumptionReport",
    "ConstrainedSlidingDesigner",
    "EpsScan",
    "SlidingManifoldController",
    "SlidingManifoldDesigner",
    "TimeVaryingManifold",
    "boundary_layer_roots",
    "disturbance_rms_ratio",
    "disturbance_rms_ratios",
    "eps_for_separation",
    "equivalent_closed_loop",
    "equivalent_closed_loop_matrix",
    "manifold_coefficients",
    "scan_eps",
]
