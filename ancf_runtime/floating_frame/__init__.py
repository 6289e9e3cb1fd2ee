"""The floating-frame (hybrid coordinate) beam: the paper's comparison model.

A rigid frame rotation plus a few elastic modes of one pinned or clamped beam, linear or
with geometric stiffening; see :mod:`.simulate`. :class:`FloatingFrameProblem` is the model as
a DynamicProblem of the integration core.
"""

from .beam import FloatingFrameBeam
from .constants import INTEGRATORS, MAX_MODES, VARIANTS
from .problem import FloatingFrameProblem
from .reduction import Modal, check_supported, kernel_module, reduce_beam
from .simulate import ancf_system, simulate

__all__ = [
    "INTEGRATORS",
    "MAX_MODES",
    "VARIANTS",
    "FloatingFrameBeam",
    "FloatingFrameProblem",
    "Modal",
    "ancf_system",
    "check_supported",
    "kernel_module",
    "reduce_beam",
    "simulate",
]
