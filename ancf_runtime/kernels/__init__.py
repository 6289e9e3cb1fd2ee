"""Layer 0: the generated kernels. Manifest, loading (NumPy or C), the C compile cache.

Only the modules a model needs are loaded. Nothing here knows about beams or solvers. User
formulations (a file of energy densities) are generated, checked and cached on first use.
"""

from .manifest import (
    ABI_VERSION,
    BACKENDS,
    common_module,
    curved_bending,
    field_points,
    machines_module,
    manifest,
    model_options,
    stepper_file,
    variant_module_name,
)
from .modules import (
    Kernel,
    KernelModule,
    load_common,
    load_damping,
    load_machines,
    load_module,
    load_variant,
)
from .on_demand import KernelUnavailable
from .user_formulations import FormulationUnavailable, load_formulation, read_source

__all__ = [
    "ABI_VERSION",
    "BACKENDS",
    "FormulationUnavailable",
    "Kernel",
    "KernelModule",
    "KernelUnavailable",
    "common_module",
    "curved_bending",
    "field_points",
    "load_common",
    "load_damping",
    "load_formulation",
    "load_machines",
    "load_module",
    "load_variant",
    "machines_module",
    "manifest",
    "model_options",
    "read_source",
    "stepper_file",
    "variant_module_name",
]
