"""Layer 0: the generated kernels. Manifest, loading (NumPy or C), the C compile cache.

Only the modules a model needs are loaded. Nothing here knows about beams or solvers.
"""

from .manifest import (
    ABI_VERSION,
    BACKENDS,
    common_module,
    curved_bending,
    manifest,
    model_options,
    stepper_file,
    variant_module_name,
)
from .modules import Kernel, KernelModule, load_common, load_module, load_variant
from .on_demand import KernelUnavailable

__all__ = [
    "ABI_VERSION",
    "BACKENDS",
    "Kernel",
    "KernelModule",
    "KernelUnavailable",
    "common_module",
    "curved_bending",
    "load_common",
    "load_module",
    "load_variant",
    "manifest",
    "model_options",
    "stepper_file",
    "variant_module_name",
]
