"""How a failed step or run is worded: one wording for every engine (Python loop and C)."""

from __future__ import annotations

from .settings import DynamicOptions

NOT_FINITE_STATE = "the state became NaN or inf (divergence)"
AT_SMALLEST_STEP = " at the smallest allowed step"


def newton_failure(code: str, options: DynamicOptions, detail: str = "") -> str:
    """Why Newton gave up, by code; the C engine reports the same codes."""
    return {
        "residual_not_finite": "the residual is not finite (NaN or inf)",
        "singular_matrix": f"singular iteration matrix ({detail})",
        "iterate_not_finite": "the Newton iterate is not finite",
        "not_converged": f"Newton did not converge in {options.max_iterations} iterations",
    }.get(code, code)


def hints(options: DynamicOptions) -> str:
    """What to try after a failed run, for the settings that failed (never the same
    integrator again), in the words of the scene's [solver] keys."""
    step = f"time_step (now {options.time_step:g} s)"
    tolerance = f"a tighter error_tolerance (now {options.error_tolerance:g})"
    implicit = 'integrator = "generalized-alpha" (with error control)'
    if options.integrator == "generalized-alpha":
        if not options.adaptive:
            return (
                f"adaptive = true (error control), a smaller {step}, or "
                f"spectral_radius < 1 (now {options.spectral_radius:g})"
            )
        return f'{tolerance}, integrator = "energy-conserving", or more elements'
    if options.integrator == "energy-conserving":
        if not options.adaptive:
            return f"adaptive = true (error control), a smaller {step}, or {implicit}"
        return f"{tolerance}, or {implicit}"
    if options.integrator == "rk4":
        return (
            f"a smaller {step} (explicit methods need h below the stability limit), or {implicit}"
        )
    return f"{tolerance}, or {implicit}"


def takeover_hints(options: DynamicOptions) -> str:
    """What to try when the energy-conserving scheme failed too, where it had taken over from
    generalized-alpha (dynamics/takeover.py): neither integrator again."""
    return (
        f"a tighter error_tolerance (now {options.error_tolerance:g}), more elements, or "
        f"spectral_radius < 1 (now {options.spectral_radius:g}: more numerical damping)"
    )


KEPT = " Results up to the last accepted state"


def failure_words(message: str) -> str:
    """Where and why of a failure_message, without what is kept and what to try."""
    return message.split(KEPT, 1)[0]


def failure_message(
    options: DynamicOptions,
    t: float,
    step: int,
    h: float,
    reason: str,
    t_ok: float,
    diagnosis: str = "",
) -> str:
    """One message for a failed run: where, why, the last accepted state, what is kept and
    what to try."""
    state = f" At the last accepted state {diagnosis}." if diagnosis else ""
    return (
        f"{options.integrator} failed at t = {t:.6g} s, step {step} (h = {h:.3g} s): {reason}."
        f"{state}{KEPT} (t = {t_ok:.6g} s) are kept. "
        f"Try {hints(options)}."
    )
