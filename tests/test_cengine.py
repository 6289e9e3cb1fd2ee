"""The hand-written C core of the C engine (ancf_runtime/solvers/cengine/), tested directly.

The headers are compiled with strict flags around a hand-written test element instead of a
generated one: a linear spring between the element's two nodes, on each of the 4 nodal
coordinates alike, with lumped masses. A chain of them pinned at node 0 is M x'' + K x = 0,
whose step-by-step solutions are known in closed form, so the integrators are checked against
numbers, not only for running:

- generalized-alpha with rho_inf = 1 and the energy-conserving scheme are both the trapezoidal
  rule on a linear system: x_n = x_0 cos(n theta), v_n = -x_0 omega sin(n theta) with
  tan(theta / 2) = omega h / 2, and the quadratic energy is conserved to round-off;
- generalized-alpha with rho_inf < 1 converges with order 2;
- classical RK4 multiplies omega x - i v by R(i omega h) = sum_k (i omega h)^k / k!, k <= 4.
"""

from __future__ import annotations

import ctypes
import math
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
from conftest import needs_compiler

from ancf_runtime.solvers.cengine import library as cstepper
from ancf_runtime.solvers.dynamics import control
from ancf_runtime.solvers.dynamics.stepper import CONTRACTION, SAME_STEP, kept_tolerance

pytestmark = needs_compiler

STRICT = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic")
ABI = f"-DANCF_STEPPER_ABI={cstepper.STEPPER_ABI_VERSION}"

SPRING_ELEMENT = r"""
#include <math.h>
#include <stdint.h>

/* A linear spring of stiffness k = youngs_modulus area / length between node a (e[0..3]) and
 * node b (e[4..7]), on every coordinate: U = k/2 |e_b - e_a|^2, force = dU/de. */
static void element_force(const int64_t n, const double *restrict e,
                          const double *restrict length, const double *restrict youngs_modulus,
                          const double *restrict area, const double *restrict second_moment,
                          const double *restrict extra, double *restrict force,
                          double *restrict jacobian)
{
    (void)second_moment;
    (void)extra;
    for (int64_t i = 0; i < n; ++i) {
        const double k = youngs_modulus[i] * area[i] / length[i];
        for (int d = 0; d < 4; ++d) {
            const double stretch = e[8 * i + 4 + d] - e[8 * i + d];
            force[8 * i + d] = -k * stretch;
            force[8 * i + 4 + d] = k * stretch;
        }
        if (jacobian) {
            double *block = jacobian + 64 * i;
            for (int entry = 0; entry < 64; ++entry) {
                block[entry] = 0.0;
            }
            for (int d = 0; d < 4; ++d) {
                block[8 * d + d] = k;
                block[8 * (d + 4) + d + 4] = k;
                block[8 * d + d + 4] = -k;
                block[8 * (d + 4) + d] = -k;
            }
        }
    }
}

static void element_energy(const int64_t n, const double *restrict e,
                           const double *restrict length, const double *restrict youngs_modulus,
                           const double *restrict area, const double *restrict second_moment,
                           const double *restrict extra, double *restrict energy)
{
    (void)second_moment;
    (void)extra;
    for (int64_t i = 0; i < n; ++i) {
        const double k = youngs_modulus[i] * area[i] / length[i];
        double sum = 0.0;
        for (int d = 0; d < 4; ++d) {
            const double stretch = e[8 * i + 4 + d] - e[8 * i + d];
            sum += stretch * stretch;
        }
        energy[2 * i] = 0.5 * k * sum;
        energy[2 * i + 1] = 0.0;
    }
}

#define ANCF_STEPPER_PREFIX spring_
#include "stepper_core.h"
"""


def _compile(tmp: Path, *flags: str) -> subprocess.CompletedProcess:
    source = tmp / "spring.c"
    source.write_text(SPRING_ELEMENT)
    cc = os.environ.get("CC", "cc")
    command = [cc, *STRICT, f"-I{cstepper.CENGINE_DIR}", *flags, str(source), "-lm"]
    return subprocess.run(command, capture_output=True, text=True)


@pytest.fixture(scope="module")
def library(tmp_path_factory: pytest.TempPathFactory) -> ctypes.CDLL:
    tmp = tmp_path_factory.mktemp("cengine")
    target = tmp / "libspring.so"
    result = _compile(tmp, ABI, "-O2", "-fPIC", "-shared", "-o", str(target))
    assert result.returncode == 0, result.stderr
    lib = ctypes.CDLL(str(target))
    lib.spring_layout.restype = ctypes.c_char_p
    lib.spring_create.argtypes = [ctypes.c_void_p] * 19 + [ctypes.POINTER(ctypes.c_void_p)]
    lib.spring_run.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_int64, ctypes.c_int64]
    lib.spring_run.argtypes += [ctypes.c_void_p] * 7
    lib.spring_destroy.argtypes = [ctypes.c_void_p]
    lib.spring_destroy.restype = None
    return lib


def layout(lib: ctypes.CDLL) -> dict[str, list[str]]:
    text = lib.spring_layout().decode()
    return {key: names.split(",") for key, names in (part.split("=") for part in text.split(";"))}


STIFFNESS, MASS = 4.0, 2.0  # per element; one element's end node: omega^2 = 2 k / m = 4


def run(
    lib: ctypes.CDLL,
    integrator: str,
    x0: np.ndarray,
    h: float,
    steps: int,
    rho_inf: float = 1.0,
    modified: bool = False,
) -> tuple[np.ndarray, np.ndarray, dict[str, float]]:
    """(q, v, stats) after each of `steps` steps of a chain of len(x0) / 4 springs, from rest
    at x0, pinned at node 0: element j joins node j and j + 1, node j > 0 holds x[4 (j - 1):]."""
    n = len(x0)
    elements = n // 4
    node = np.arange(-4, n).reshape(-1, 4)  # reduced index of each node's coordinates; -1 pinned
    node[0] = -1
    element_map = np.ascontiguousarray(np.hstack([node[:-1], node[1:]]), dtype=np.int64)
    spread = element_map.max(axis=1) - np.where(element_map >= 0, element_map, n).min(axis=1)
    names = layout(lib)
    am, af = (2 * rho_inf - 1) / (rho_inf + 1), rho_inf / (rho_inf + 1)
    config = dict.fromkeys(names["config"], 0)  # no machines
    config |= {
        "n": n,
        "elements": elements,
        "kl": int(spread.max()),
        "ku": int(spread.max()),
        "integrator": names["integrators"].index(integrator),
        "modified_newton": int(modified),
        "max_iterations": 10,
        "fixed": 1,  # fixed steps: the closed forms are of the fixed-step maps
        "loads": 0,
        "refresh": 0,
        "refresh_iterations": 0,
        "watch_energy": 0,
        "order": 2,
        "regrow_after": 4,
        "even_split": 4,
        "extras": 0,  # the spring takes no extra per-element inputs
        "profile_values": 1,
    }
    params = dict.fromkeys(names["params"], 0.0)
    params.update(
        time_step=h,
        end_time=steps * h,
        sample_interval=h,
        sliver=control.SLIVER,
        contraction=CONTRACTION,
        kept_tolerance=kept_tolerance(1e-10),
        refresh_cost=math.inf,
        keep_below=math.inf,  # a linear chain: its factorization is exact however far
        same_step=SAME_STEP,
        min_step=h / 2**10,
        max_steps=1e12,
        stretch_limit=math.inf,  # the spring's coordinates are not slopes
        tolerance=1e-10,
        alpha_m=am,
        alpha_f=af,
        gamma=0.5 - am + af,
        beta=0.25 * (1 - am + af) ** 2,
        stability=2 * math.sqrt(2),
        stable_step=math.inf,
        q_scale=1.0,
        v_scale=1.0,
        divergence=1e6,
    )
    ones = np.ones(elements)
    arrays = [
        np.array([config[k] for k in names["config"]], dtype=np.int64),
        np.array([params[k] for k in names["params"]]),
        element_map,
        np.zeros((elements, 8)),  # offset: the pinned node sits at 0
        ones,  # length
        STIFFNESS * ones,  # youngs_modulus: k = E A / l
        ones,  # area
        ones,  # second_moment (unused)
        np.zeros(1),  # extra: none
        np.ascontiguousarray(np.tile(np.eye(8) * MASS / 2, (elements, 1, 1))),  # lumped mass
        np.zeros((1, n)),  # no gravity, no point forces
        np.zeros(1),  # profiles: none
        np.ascontiguousarray(x0, dtype=float),
        np.zeros(n),
        np.zeros(n),
        np.ones(n),  # error_scale
        np.zeros(len(names["kernels"]), dtype=np.int64),  # no machine kernels
        np.zeros(1),  # machine_data
        np.zeros(1),  # frames: no driven clamp
    ]
    handle = ctypes.c_void_p()
    assert lib.spring_create(*(a.ctypes.data for a in arrays), ctypes.byref(handle)) == 0
    filled = np.zeros(1, dtype=np.int64)
    t, work, dissipated = np.empty(steps), np.empty(steps), np.empty(steps)
    q, v = np.empty((steps, n)), np.empty((steps, n))
    stats = np.zeros(len(names["stats"]))
    status = lib.spring_run(
        handle,
        math.inf,
        steps,
        steps,
        *(a.ctypes.data for a in (filled, t, q, v, work, dissipated, stats)),
    )
    lib.spring_destroy(handle)
    assert names["status"][status] == "ok" and filled[0] == steps
    np.testing.assert_allclose(t, h * np.arange(1, steps + 1), rtol=1e-12)
    return q, v, dict(zip(names["stats"], stats, strict=True))


def chain_energy(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Kinetic + spring energy of each stored state of the pinned chain."""
    nodes = np.concatenate([np.zeros((len(q), 1, 4)), q.reshape(len(q), -1, 4)], axis=1)
    masses = np.full(nodes.shape[1] - 1, MASS)
    masses[-1] = MASS / 2  # the free end node belongs to one element
    kinetic = 0.5 * (masses[None, :, None] * v.reshape(nodes[:, 1:].shape) ** 2).sum(axis=(1, 2))
    return kinetic + 0.5 * STIFFNESS * (np.diff(nodes, axis=1) ** 2).sum(axis=(1, 2))


X0 = np.array([1.0, 0.5, -0.25, 2.0])  # the single oscillator's 4 coordinates
OMEGA = math.sqrt(2 * STIFFNESS / MASS)


def test_the_core_does_not_compile_without_the_stepper_abi(tmp_path: Path) -> None:
    result = _compile(tmp_path, "-fsyntax-only")
    assert result.returncode != 0 and "ANCF_STEPPER_ABI" in result.stderr


def test_the_layout_comes_from_the_x_macros(library: ctypes.CDLL) -> None:
    names = layout(library)
    assert list(names) == [
        *("config", "params", "stats", "integrators", "reasons", "status"),
        *("kernels", "follower", "line", "body", "moment", "servo", "profile", "profile_kinds"),
        "frame",
    ]
    assert names["integrators"] == ["generalized-alpha", "energy-conserving", "rk4"]
    assert names["status"] == ["ok", "failed"]
    assert library.spring_abi_version() == cstepper.STEPPER_ABI_VERSION


@pytest.mark.parametrize("integrator", ["generalized-alpha", "energy-conserving"])
@pytest.mark.parametrize("omega_h", [0.1, 1.5])
def test_implicit_schemes_are_the_trapezoidal_rule_on_a_linear_oscillator(
    library: ctypes.CDLL, integrator: str, omega_h: float
) -> None:
    """Exactly the discrete solution, even at a step far too coarse for accuracy: each step
    turns the phase by theta = 2 atan(omega h / 2) (a period error of (omega h)^2 / 12) and
    keeps the amplitude."""
    h, steps = omega_h / OMEGA, 400
    q, v, _ = run(library, integrator, X0, h, steps)
    theta = 2 * math.atan(omega_h / 2)
    n = np.arange(1, steps + 1)[:, None]
    np.testing.assert_allclose(q, X0 * np.cos(n * theta), rtol=0, atol=1e-12 * abs(X0).max())
    np.testing.assert_allclose(
        v, -X0 * OMEGA * np.sin(n * theta), rtol=0, atol=1e-12 * OMEGA * abs(X0).max()
    )


def test_generalized_alpha_converges_with_order_two(library: ctypes.CDLL) -> None:
    """rho_inf = 0.9: the error at t = 5 against x_0 cos(omega t) falls 4x per halved step."""
    errors = []
    for omega_h in (0.08, 0.04, 0.02):
        h = omega_h / OMEGA
        steps = round(5.0 / h)
        q, _, _ = run(library, "generalized-alpha", X0, h, steps, rho_inf=0.9)
        errors.append(abs(q[-1] - X0 * math.cos(OMEGA * steps * h)).max())
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((orders > 1.9) & (orders < 2.1)), (errors, orders)


def test_rk4_multiplies_by_its_stability_polynomial(library: ctypes.CDLL) -> None:
    """omega x - i v is multiplied by R(i omega h) each step: the amplitude decays by |R| < 1."""
    omega_h, steps = 0.5, 200
    q, v, _ = run(library, "rk4", X0, omega_h / OMEGA, steps)
    z = 1j * omega_h
    growth = sum(z**k / math.factorial(k) for k in range(5))
    y = (OMEGA * X0)[None, :] * growth ** np.arange(1, steps + 1)[:, None]
    scale = abs(X0).max()
    np.testing.assert_allclose(q, y.real / OMEGA, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(v, -y.imag, rtol=0, atol=1e-12 * OMEGA * scale)
    assert abs(growth) < 1  # and the amplitude after 200 steps is |R|^200 of the start:
    assert math.isclose(np.hypot(OMEGA * q[-1, 3], v[-1, 3]), OMEGA * 2.0 * abs(growth) ** 200)


def test_energy_conserving_scheme_keeps_a_chain_s_energy_to_round_off(
    library: ctypes.CDLL,
) -> None:
    """Six springs (24 unknowns, bandwidth 7: the banded LU with its pivoting at work), a random
    start and steps up to omega_max h = 3.4: the quadratic energy stays put to round-off."""
    x0 = np.random.default_rng(3).normal(0, 1, 24)
    q, v, _ = run(library, "energy-conserving", x0, h=0.9, steps=300)
    energy = chain_energy(q, v)
    initial = chain_energy(x0[None], np.zeros((1, 24)))[0]
    assert abs(energy - initial).max() < 1e-13 * initial


def test_generalized_alpha_on_a_chain_is_the_cayley_map(library: ctypes.CDLL) -> None:
    """rho_inf = 1 on the chain: [x, v] advances by (I - h A / 2)^-1 (I + h A / 2) with
    A = [[0, I], [-M^-1 K, 0]]; with modified Newton a linear system is factored once (h is
    a power of 2, so the last step is not end_time - t away from h by round-off)."""
    x0 = np.random.default_rng(5).normal(0, 1, 24)
    h, steps = 0.25, 120
    q, v, stats = run(library, "generalized-alpha", x0, h, steps, modified=True)
    stiffness = 2 * np.eye(6) - np.eye(6, k=1) - np.eye(6, k=-1)
    stiffness[-1, -1] = 1  # the free end
    masses = np.full(6, MASS)
    masses[-1] = MASS / 2
    a = np.kron(STIFFNESS * stiffness / masses[:, None], np.eye(4))
    generator = np.block([[np.zeros((24, 24)), np.eye(24)], [-a, np.zeros((24, 24))]])
    step = np.linalg.solve(np.eye(48) - h / 2 * generator, np.eye(48) + h / 2 * generator)
    state, expected = np.concatenate([x0, np.zeros(24)]), []
    for _ in range(steps):
        state = step @ state
        expected.append(state)
    expected = np.array(expected)
    np.testing.assert_allclose(np.hstack([q, v]), expected, rtol=0, atol=1e-11)
    assert stats["factorizations"] == 2  # the mass matrix and one Newton matrix
    # the step, then a zero increment that measures the rate; with that rate carried to the
    # next steps (as eta^0.8), some steps stop after their first iteration (measured: 184)
    assert steps < stats["newton_iterations"] < 2 * steps
