"""Follower and distributed loads against closed forms and elastica solutions, in static and
dynamic runs; their Jacobians keep Newton quadratic."""

from __future__ import annotations

from itertools import pairwise

import numpy as np
import pytest
from conftest import SLENDER, SLENDER_LENGTH

from ancf_runtime import Joint, Load, Model, Probe, System, run_static
from ancf_runtime.core.machines import Machines
from benchmarks import machine_references as refs

EI = SLENDER.youngs_modulus * SLENDER.second_moment
L = SLENDER_LENGTH


def cantilever(elements: int, *loads: Load) -> tuple[System, object]:
    model = Model()
    beam = model.add_beam(SLENDER.beam("beam", (0.0, 0.0), (L, 0.0), elements))
    model.add_joint(Joint("clamp", beam.start_point))
    for load in loads:
        model.add_load(load)
    return System(model), beam


def tip(system: System, beam, load_steps: int = 10):
    result = run_static(
        system, load_steps=load_steps, probes=(Probe("tip", "position", beam.end_point),)
    )
    assert result.ok, result.message
    return result.probes["tip"][-1] / L, result


@pytest.mark.parametrize("frame", ["global", "local"])
def test_a_small_uniform_load_deflects_the_tip_by_q_l4_over_8_ei(frame) -> None:
    q = 1e-3 * EI / L**3  # q L^3 / EI = 1e-3: linear
    system, beam = cantilever(8, Load("distributed", None, (0.0, -q), beam="beam", frame=frame))
    (_, y), _ = tip(system, beam, load_steps=1)
    assert y == pytest.approx(-q * L**3 / (8 * EI), rel=2e-4)


@pytest.mark.parametrize("load", [2.0, 6.0])
def test_a_large_uniform_dead_load_matches_the_elastica(load) -> None:
    """q L^3 / EI = 2 and 6: the tip within 1e-3 L of the inextensible elastica (16 elements)."""
    system, beam = cantilever(16, Load("distributed", None, (0.0, -load * EI / L**3), beam="beam"))
    (x, y), _ = tip(system, beam)
    rx, ry = refs.uniform_load_elastica(load)
    assert abs(x - rx) < 1e-3 and abs(y - ry) < 1e-3
    assert ry < -0.2  # truly large: linear theory says -load / 8


def test_a_follower_tip_force_matches_its_elastica_and_newton_stays_quadratic() -> None:
    """F L^2 / EI = 3, always normal to the tip: the tip within 1e-3 L of the elastica, and
    Newton needs few iterations per load step (its Jacobian is the follower's own)."""
    load = 3.0
    system, beam = cantilever(16, Load("follower", _end(), (0.0, -load * EI / L**2)))
    (x, y), result = tip(system, beam)
    rx, ry, angle = refs.follower_elastica(load)
    assert abs(x - rx) < 1e-3 and abs(y - ry) < 1e-3
    slope = _slope(result)
    assert np.arctan2(slope[1], slope[0]) == pytest.approx(angle, abs=2e-3)
    assert result.stats.rejected_steps == 0
    assert _newton_increments(system, 0.9) == pytest.approx([1.0, 0.0, 0.0, 0.0], abs=0.1)


def _newton_increments(system: System, start: float) -> list[float]:
    """Newton from the equilibrium at load factor `start` to 1: each increment relative to the
    first, which falls quadratically (1, ~1e-2, ~1e-5, round-off) with the exact Jacobian."""
    qbar = run_static(system, load_steps=5).q[-1][system.independent]
    qbar = _solve(system, qbar, start, 20)[0]
    _, sizes = _solve(system, qbar, 1.0, 4)
    ratios = [size / sizes[0] for size in sizes]
    assert ratios[2] < 10 * ratios[1] ** 2  # quadratic: e_{k+1} <~ e_k^2
    return ratios


def _solve(system: System, qbar: np.ndarray, load_factor: float, iterations: int):
    sizes = []
    for _ in range(iterations):
        force, storage = system.residual(qbar, 0.0, load_factor=load_factor, jacobian=True)
        step = -system.layout.solve(system.layout.factor(storage), force)
        qbar = qbar + step
        sizes.append(float(np.abs(step).max()))
    return qbar, sizes


def _end():
    from ancf_runtime import Point

    return Point("beam", L)


def _slope(result) -> np.ndarray:
    from ancf_runtime.core.probes import point_states

    return point_states(result.system, result.q[-1:], _end())[0, 2:]


def test_the_assembled_follower_jacobian_is_exact_and_newton_quadratic_near_the_solution():
    """The system Jacobian with a follower tip force and a local (pressure) line load equals
    central differences of the residual at a bent state within 1e-6 (measured 2.6e-10, the
    differences' own error). Newton from the equilibrium at F L^2 / EI = 3 to 3.075: the first
    iterate over-stretches the slender beam (EA L^2 / EI = 1.2e5: the residual grows 700x),
    and the same loads as a dead force and a global line load need as many increments above
    1e-8 (4 and 4). From an increment of 1e-4 on each is below 1e3 x the previous one squared
    (quadratic; measured 1.6e-6 -> 4.1e-10 -> round-off). So the 5-8 iterations per load step
    of a large follower load are the slender beam's, not its Jacobian's."""
    load = 6.0 * EI / L**2
    counts = []
    for kind, frame in (("follower", "local"), ("force", "global")):
        tip_force = Load(kind, _end(), (0.0, -load))
        line = Load("distributed", None, (0.0, -0.5 * load / L), beam="beam", frame=frame)
        system, _ = cantilever(16, tip_force, line)
        bent = run_static(system, load_steps=8).q[4][system.independent]  # load factor 0.5
        _, sizes = _solve(system, bent, 0.5125, 8)
        counts.append(sum(size > 1e-8 for size in sizes))
        if kind == "force":
            continue
        _, storage = system.residual(bent, 0.0, load_factor=0.5, jacobian=True)
        jacobian = system.layout.to_sparse(storage).toarray()
        differences = np.zeros_like(jacobian)
        for i in range(system.n):
            step = np.zeros(system.n)
            step[i] = 1e-6
            plus = system.residual(bent + step, 0.0, load_factor=0.5)[0]
            minus = system.residual(bent - step, 0.0, load_factor=0.5)[0]
            differences[:, i] = (plus - minus) / 2e-6
        assert np.abs(jacobian - differences).max() < 1e-6 * np.abs(jacobian).max()
        tail = [size for size in sizes if size < 1e-4]
        assert len(tail) >= 3
        for previous, size in pairwise(tail):
            assert size < max(1e3 * previous**2, 1e-14)
    assert abs(counts[0] - counts[1]) <= 1


def test_a_dead_load_differs_from_the_follower_load() -> None:
    """The same tip force as a dead load deflects less far round (Mattiasson's elastica)."""
    load = 3.0
    dead, beam = cantilever(16, Load("force", _end(), (0.0, -load * EI / L**2)))
    follower, _ = cantilever(16, Load("follower", _end(), (0.0, -load * EI / L**2)))
    (xd, yd), _ = tip(dead, beam)
    (xf, yf), _ = tip(follower, beam)
    assert xf < xd - 0.15 and yf < yd


def test_a_tangential_follower_force_only_stretches() -> None:
    """F along the tangent at the tip of a straight cantilever pulls it straight: u = F L / EA."""
    force = 1e-3 * SLENDER.youngs_modulus * SLENDER.area
    system, beam = cantilever(4, Load("follower", _end(), (force, 0.0)))
    (x, y), _ = tip(system, beam, load_steps=1)
    assert x - 1.0 == pytest.approx(force / (SLENDER.youngs_modulus * SLENDER.area), rel=2e-3)
    assert abs(y) < 1e-14


def test_models_without_machines_build_none() -> None:
    """A model without machines runs exactly the kernels it ran before: no Machines at all."""
    system, _ = cantilever(4, Load("force", _end(), (0.0, -1.0)))
    assert system.machines is None
    loaded, _ = cantilever(4, Load("follower", _end(), (0.0, -1.0)))
    assert isinstance(loaded.machines, Machines) and loaded.machines.bodies is None
