"""Material (Kelvin-Voigt) and mass-proportional damping: modal damping ratios in closed form,
the decay of a free vibration, and the energy balance with the dissipated work."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import SLENDER, SLENDER_LENGTH

from ancf_runtime import (
    Beam,
    DynamicOptions,
    Joint,
    Load,
    Model,
    Probe,
    System,
    run_dynamic,
    run_modes,
)
from ancf_runtime.core.damping import Damping
from ancf_runtime.core.profiles import Table
from benchmarks import machine_references as refs

L = SLENDER_LENGTH


def damped_cantilever(
    elements: int, damping: Damping | None, mass_damping: float = 0.0, pulse: bool = False
):
    model = Model(mass_damping=mass_damping)
    beam = model.add_beam(
        Beam("beam", (0.0, 0.0), (L, 0.0), elements, **SLENDER.params(), damping=damping)
    )
    model.add_joint(Joint("clamp", beam.start_point))
    if pulse:  # a tip pulse of 0.1 s, then free vibration
        model.add_load(
            Load("force", beam.end_point, (0.0, -0.05), time=Table(((0, 0), (0.05, 1), (0.1, 0))))
        )
    return System(model), beam


def test_modal_damping_ratios_are_tau_omega_over_2() -> None:
    """Kelvin-Voigt: zeta_b = tau_b omega / 2 for every bending mode, tau_a omega / 2 axially."""
    tau_a, tau_b = 1e-5, 1e-3
    system, _ = damped_cantilever(10, Damping(axial=tau_a, bending=tau_b))
    result = run_modes(system, modes=8)
    omega = 2 * np.pi * result.extra["frequencies_hz"]
    axial = result.extra["axial_fraction"] > 0.5
    expected = np.where(axial, tau_a, tau_b) * omega / 2
    np.testing.assert_allclose(result.extra["damping_ratio"], expected, rtol=1e-6)
    assert axial.sum() >= 1 and (~axial).sum() >= 5


def test_mass_damping_gives_alpha_over_two_omega() -> None:
    system, _ = damped_cantilever(8, None, mass_damping=2.0)
    result = run_modes(system, modes=4)
    omega = 2 * np.pi * result.extra["frequencies_hz"]
    np.testing.assert_allclose(result.extra["damping_ratio"], 2.0 / (2 * omega), rtol=1e-9)


@pytest.mark.parametrize("integrator", ["generalized-alpha", "energy-conserving"])
def test_a_free_vibration_decays_at_tau_omega_over_2_and_the_balance_closes(integrator) -> None:
    """After a tip pulse the first mode rings down with zeta = tau_b omega_1 / 2 (measured
    from 6 peaks once the higher modes are gone, within 2 %); total = T + U - W + W_d stays
    at its start value: exactly (to Newton's tolerance) with the energy-conserving scheme,
    to the trapezoidal rule's error with generalized-alpha."""
    tau = 2e-3
    system, beam = damped_cantilever(6, Damping(bending=tau), pulse=True)
    omega = 2 * np.pi * run_modes(system, modes=1).extra["frequencies_hz"][0]
    options = DynamicOptions(
        integrator=integrator, time_step=2e-3, end_time=5.0, spectral_radius=1.0, adaptive=False
    )
    result = run_dynamic(system, options, (Probe("tip", "position", beam.end_point),))
    assert result.ok
    _, peaks = refs.peaks(result.t, result.probes["tip"][:, 1], after=1.5)
    assert len(peaks) >= 6
    assert refs.damping_ratio_from_peaks(peaks[:6]) == pytest.approx(tau * omega / 2, rel=0.02)
    energy = result.energy
    assert energy["dissipated"][-1] > 0.5 * energy["external"].max()  # e^{-2 zeta omega t} left
    drift = np.abs(energy["total"] - energy["total"][0]).max() / energy["external"].max()
    assert drift < (1e-8 if integrator == "energy-conserving" else 2e-3)
    assert np.all(np.diff(energy["dissipated"]) >= -1e-15)


def test_damping_needs_no_changes_to_a_model_without_it() -> None:
    """A beam with Damping() (zero times) is undamped: no Machines, the kernels of before."""
    system, _ = damped_cantilever(4, Damping())
    assert system.machines is None
    assert "damping_ratio" not in run_modes(system, modes=2).extra


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [({"axial": -1.0}, "axial must be a finite time >= 0"), ({"bending": float("nan")}, "bending")],
)
def test_bad_damping(kwargs, message) -> None:
    with pytest.raises(ValueError, match=message):
        Damping(**kwargs)
