"""Planar ANCF flexible-beam runtime on generated element kernels (numpy and scipy only).

from ancf_runtime import Model, Beam, Joint, Probe, System, DynamicOptions, run_dynamic
model = Model(gravity=(0.0, -9.81))
arm = model.add_beam(Beam("arm", (0, 0), (1.8, 0), 4, 2766.67, 68.95e9, 0.0025, 1.3e-9))
model.add_joint(Joint("pin", arm.start_point))
result = run_dynamic(System(model), DynamicOptions(end_time=2.0), (Probe("tip", "position", arm.end_point),))

or a scene file: result = run_scene("scenes/paper_pendulum.toml", ["solver.end_time=0.5"])
and back from a results folder: result = load_result("out/paper_pendulum")
then result.plot_probes(), result.plot_shapes(scale=10, color_by="M"), result.animate("a.gif"),
result.fields, result.to_dataframe(), result.to_xarray(), result.to_vtk("vtk")  (docs/api.md)

The layers import only downward: kernels (generated code) <- core (model, system, results)
<- solvers (static, modal, dynamic) <- floating_frame <- app (scenes, pipeline, files, CLI).
"""

from importlib import import_module

__version__ = "0.1.0"

_EXPORTS = {
    "Model": "core.model",
    "Beam": "core.model",
    "Arc": "core.reference_shape",
    "Joint": "core.model",
    "Load": "core.model",
    "Point": "core.model",
    "Rotation": "core.model",
    "Formulation": "core.model",
    "Body": "core.bodies",
    "Motor": "core.motors",
    "Damping": "core.damping",
    "Constant": "core.profiles",
    "Ramp": "core.profiles",
    "SpinUp": "core.profiles",
    "Harmonic": "core.profiles",
    "RestToRest": "core.profiles",
    "Table": "core.profiles",
    "ModelError": "core.errors",
    "System": "core.system",
    "InitialState": "core.initial_state",
    "Probe": "core.probes",
    "Result": "core.results",
    "RunFailedWarning": "core.results",
    "SolverStats": "core.results",
    "Fields": "core.fields",
    "DynamicOptions": "solvers.settings",
    "StaticOptions": "solvers.settings",
    "ModalOptions": "solvers.settings",
    "BucklingOptions": "solvers.settings",
    "run_dynamic": "solvers.analyses",
    "run_static": "solvers.analyses",
    "run_modes": "solvers.analyses",
    "run_buckling": "solvers.analyses",
    "load_scene": "app.scene",
    "SceneError": "app.scene",
    "run_scene": "app.pipeline",
    "load_result": "app.pipeline",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    """Lazy exports, so that importing one submodule stays cheap."""
    if name in _EXPORTS:
        return getattr(import_module(f".{_EXPORTS[name]}", __name__), name)
    raise AttributeError(f"module 'ancf_runtime' has no attribute {name!r}")
