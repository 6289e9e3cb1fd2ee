"""Layer 2: the analyses on an assembled System: static, modal and dynamic.

Every analysis takes its settings from :mod:`.settings` (a light module that scene files read
before anything heavy loads) and returns a :class:`~ancf_runtime.core.results.Result`.
"""

from importlib import import_module

_EXPORTS = {
    "DynamicOptions": "settings",
    "StaticOptions": "settings",
    "ModalOptions": "settings",
    "BucklingOptions": "settings",
    "run_dynamic": "analyses",
    "run_static": "analyses",
    "run_modes": "analyses",
    "run_buckling": "analyses",
}
__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    """Lazy exports: importing solvers.settings must not load scipy."""
    if name in _EXPORTS:
        return getattr(import_module(f".{_EXPORTS[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
