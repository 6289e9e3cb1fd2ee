"""Point masses and rigid bodies at a beam point: Blevins' tip-mass frequencies, the static
deflection under their weight, energies, and what the energy-conserving scheme keeps."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import SLENDER, SLENDER_LENGTH

from ancf_runtime import (
    DynamicOptions,
    Joint,
    Load,
    Model,
    Probe,
    System,
    run_dynamic,
    run_modes,
    run_static,
)
from ancf_runtime.core.bodies import Body
from benchmarks import machine_references as refs

L = SLENDER_LENGTH
EI = SLENDER.youngs_modulus * SLENDER.second_moment
BEAM_MASS = SLENDER.density * SLENDER.area * L


def cantilever(elements: int, *bodies: tuple, gravity: float = 0.0) -> tuple[System, object]:
    model = Model(gravity=(0.0, -gravity))
    beam = model.add_beam(SLENDER.beam("beam", (0.0, 0.0), (L, 0.0), elements))
    model.add_joint(Joint("clamp", beam.start_point))
    for k, (at, mass, inertia, offset) in enumerate(bodies):
        model.add_body(Body(f"body{k}", beam.at(at * L), mass, inertia, offset))
    return System(model), beam


@pytest.mark.parametrize("mass_ratio", [0.2, 1.0, 5.0])
def test_a_tip_mass_lowers_the_first_frequency_as_blevins_equation_says(mass_ratio) -> None:
    """1 + cos L cosh L + (M/m) L (cos L sinh L - sin L cosh L) = 0 (Blevins, table 8-8):
    the first frequency within 1e-4 with 8 elements."""
    system, _ = cantilever(8, (1.0, mass_ratio * BEAM_MASS, 0.0, (0.0, 0.0)))
    omega = 2 * math.pi * run_modes(system, modes=1).extra["frequencies_hz"][0]
    expected = refs.tip_mass_frequency(mass_ratio, EI, BEAM_MASS, L)
    assert omega == pytest.approx(expected, rel=1e-4)


def test_a_tip_rotary_inertia_as_the_tip_conditions_say() -> None:
    """A rigid tip body (M/m = 1, J/(m L^2) = 0.05): the first two frequencies from the
    determinant of EI w'' = J omega^2 w', EI w''' = -M omega^2 w, within 1e-4."""
    mass, inertia = BEAM_MASS, 0.05 * BEAM_MASS * L**2
    system, _ = cantilever(8, (1.0, mass, inertia, (0.0, 0.0)))
    omega = 2 * np.pi * run_modes(system, modes=2).extra["frequencies_hz"]
    for mode in (1, 2):
        lam = refs.tip_body_root(1.0, 0.05, mode)
        expected = lam**2 * math.sqrt(EI / (BEAM_MASS * L**3))
        assert omega[mode - 1] == pytest.approx(expected, rel=1e-4)


def test_an_offset_body_as_the_tip_conditions_say() -> None:
    """Its centre 0.1 L beyond the tip (a rigid lever) with an inertia too: the first two
    frequencies within 1e-4 of the tip conditions with w_c = w + d w'."""
    d, inertia = 0.1, 0.02
    system, _ = cantilever(8, (1.0, BEAM_MASS, inertia * BEAM_MASS * L**2, (d * L, 0.0)))
    omega = 2 * np.pi * run_modes(system, modes=2).extra["frequencies_hz"]
    for mode in (1, 2):
        lam = refs.tip_body_root(1.0, inertia, mode, offset_ratio=d)
        expected = lam**2 * math.sqrt(EI / (BEAM_MASS * L**3))
        assert omega[mode - 1] == pytest.approx(expected, rel=1e-4)
    assert refs.tip_body_root(1.0, 0.0) == pytest.approx(refs.tip_mass_root(1.0), rel=1e-12)


def test_the_static_tip_deflection_under_the_weights() -> None:
    """Small deflection: M g L^3 / 3EI + rho A g L^4 / 8EI."""
    g, stiff = 9.81, SLENDER.stiffer(1e3)
    bending = stiff.youngs_modulus * stiff.second_moment
    mass = 1e-4 * 3 * bending / (g * L**2)  # tip deflection 1e-4 L from the mass
    model = Model(gravity=(0.0, -g))
    beam = model.add_beam(stiff.beam("beam", (0.0, 0.0), (L, 0.0), 8))
    model.add_joint(Joint("clamp", beam.start_point))
    model.add_body(Body("tip", beam.end_point, mass))
    result = run_static(
        System(model), load_steps=1, probes=(Probe("tip", "position", beam.end_point),)
    )
    weight = stiff.density * stiff.area * g
    deflection = mass * g * L**3 / (3 * bending) + weight * L**4 / (8 * bending)
    assert result.probes["tip"][-1, 1] == pytest.approx(-deflection, rel=1e-4)


def test_energies_include_the_bodies_and_the_scheme_keeps_them() -> None:
    """A pendulum with a point mass and a rigid body released from horizontal: the energy-
    conserving scheme keeps T + U + U_g exactly with constant inertia (point masses) and to
    O(h^2) with an offset rigid body (configuration-dependent inertia)."""
    errors = {}
    for name, body in (("point", (0.0, 0.0, (0.0, 0.0))), ("rigid", (0.02, 0.01, (0.1, 0.05)))):
        model = Model(gravity=(0.0, -9.81))
        beam = model.add_beam(SLENDER.stiffer(100).beam("beam", (0.0, 0.0), (L, 0.0), 4))
        model.add_joint(Joint("pin", beam.start_point))
        model.add_body(Body("tip", beam.end_point, 0.3, body[1], body[2]))
        for h in (4e-3, 2e-3):
            options = DynamicOptions(
                integrator="energy-conserving", time_step=h, end_time=0.4, adaptive=False
            )
            result = run_dynamic(System(model), options)
            total = result.energy["total"]
            errors[(name, h)] = np.abs(total - total[0]).max() / result.energy["kinetic"].max()
    assert errors[("point", 4e-3)] < 1e-9
    assert errors[("rigid", 4e-3)] < 1e-2
    assert errors[("rigid", 2e-3)] < 0.4 * errors[("rigid", 4e-3)]  # second order


def test_the_kinetic_energy_of_a_body_in_rigid_rotation() -> None:
    """A stiff pinned beam turning rigidly at omega with a body at its tip: T = 1/2 omega^2
    (J_beam + J + M |r_c|^2)."""
    omega, mass, inertia, offset = 2.0, 0.4, 0.03, (0.1, 0.2)
    model = Model(initial_angular_velocity=omega)
    beam = model.add_beam(SLENDER.beam("beam", (0.0, 0.0), (L, 0.0), 2))
    model.add_joint(Joint("pin", beam.start_point))
    model.add_body(Body("tip", beam.end_point, mass, inertia, offset))
    result = run_dynamic(System(model), DynamicOptions(end_time=0.0))
    arm = (L + offset[0]) ** 2 + offset[1] ** 2
    expected = 0.5 * omega**2 * (BEAM_MASS * L**2 / 3 + inertia + mass * arm)
    assert result.energy["kinetic"][0] == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"mass": 0.0}, "mass must be a finite number > 0"),
        ({"mass": 1.0, "inertia": -1.0}, "inertia must be a finite number >= 0"),
        ({"mass": 1.0, "offset": (1.0,)}, "offset must be a pair"),
    ],
)
def test_bad_bodies(kwargs, message) -> None:
    from ancf_runtime import Point

    with pytest.raises(ValueError, match=message):
        Body("payload", Point("beam", 1.0), **kwargs)


def test_a_body_off_the_beam_is_refused() -> None:
    from ancf_runtime import Point

    model = Model()
    model.add_beam(SLENDER.beam("beam", (0.0, 0.0), (L, 0.0), 2))
    with pytest.raises(ValueError, match="off beam"):
        model.add_body(Body("payload", Point("beam", 2.0), 1.0))
    assert Load  # the module's imports are the public API's
