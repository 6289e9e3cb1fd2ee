"""The C engine's share of the machines: which qualify, and their arrays for create().

Point loads (forces and global distributed loads) carry a time profile each (profiles.h);
damping, bodies, follower and local distributed loads, concentrated moments (moment loads and
torque motors, one kind of record) and servos are records in machine_data with the addresses
of their generated kernels (stepper_machines.h); a model whose only machine-like load is a
moment load gets machine_data with just its moments. Python
callables as profiles, and RK4 with bodies (its stability estimate weighs with the beams'
mass) run in the Python loop; :func:`unsupported` says why.
"""

from __future__ import annotations

import ctypes

import numpy as np

from ...core.profiles import Function, Profile
from ...core.system import System

#: The fields of a profile record, by kind (the X-macro ANCF_PROFILE of stepper_layout.h).
PROFILE_FIELDS = {
    "constant": ("value",),
    "ramp": ("duration", "value"),
    "spin-up": ("rate", "duration"),
    "harmonic": ("frequency", "amplitude", "phase", "mean"),
    "rest-to-rest": ("size", "duration", "start"),
}


#: The config entries of the machines (stepper_layout.h); a model without machines sets them 0.
MACHINE_CONFIG = (
    "machines",
    "damped",
    "followers",
    "line_elements",
    "bodies",
    "rigid",
    "moments",
    "servos",
)


def profiles_of(system: System) -> list[Profile | None]:
    """Every time profile the C engine evaluates (None: constant)."""
    profiles: list[Profile | None] = [ld.profile for ld in system.model.loads]
    return profiles + [m.angle if m.servo else m.torque for m in system.model.motors]


def unsupported(system: System, integrator: str) -> str:
    """Why the C engine cannot run the machines of this system ("" when it can)."""
    machines = system.machines
    if any(isinstance(p, Function) for p in profiles_of(system)):
        return "a time profile is a Python callable, which the C engine cannot call"
    if machines is None:
        return ""
    damping = machines.damping
    modules = [machines.kernels, *(m for m, _ in (damping.groups if damping else ()))]
    modules.append(system.common)
    if any(module.backend != "c" for module in modules):
        return "the machine kernels run on the NumPy backend (no C compiler)"
    if machines.bodies is not None and integrator == "rk4":
        return "rk4 with bodies runs in the Python loop (its stability estimate includes them)"
    return ""


class Packer:
    """The arrays of one system's loads and machines, in the names of a library's layout."""

    def __init__(self, system: System, layout: dict[str, tuple[str, ...]]) -> None:
        self.system, self.layout = system, layout
        self.records: list[np.ndarray] = []
        self.tables: list[float] = []

    def profile(self, profile: Profile | None) -> int:
        """Index of a new profile record."""
        fields = self.layout["profile"]
        record = np.zeros(len(fields))
        kind = "none" if profile is None else profile.kind
        record[fields.index("kind")] = self.layout["profile_kinds"].index(kind)
        if kind == "table":
            record[fields.index("offset")] = len(self.tables)  # made absolute in profiles()
            record[fields.index("count")] = len(profile.points)
            self.tables += [x for point in profile.points for x in point]
        elif profile is not None:
            for slot, name in zip("abcd", PROFILE_FIELDS[kind], strict=False):
                record[fields.index(slot)] = getattr(profile, name)
        self.records.append(record)
        return len(self.records) - 1

    def profiles(self) -> np.ndarray:
        """The profiles array: the records, then the tables' points (one empty record
        without any: the same array without the array operations, about 0.08 ms of a fresh
        System's first run)."""
        fields = self.layout["profile"]
        if not self.records and not self.tables:
            return np.zeros(len(fields))
        records = np.array(self.records or [np.zeros(len(fields))])
        start = records.size
        table = records[:, fields.index("kind")] == self.layout["profile_kinds"].index("table")
        records[table, fields.index("offset")] += start
        tables = np.asarray(self.tables, dtype=float)
        return np.ascontiguousarray(np.concatenate([records.ravel(), tables]), dtype=float)

    def point_loads(self) -> list[tuple[np.ndarray, int]]:
        """(full vector, profile) of every point force and global distributed load, in order;
        their profile records come first (record k of load vector k)."""
        system = self.system
        loads = system.model.loads
        vectors = [(loads.index(ld), v) for ld, v in system.point_forces]
        if system.machines is not None and system.machines.line_loads is not None:
            vectors += system.machines.line_loads.global_vectors
        return [(v, self.profile(loads[i].profile)) for i, v in vectors]

    def machines(self) -> tuple[dict[str, int], np.ndarray, np.ndarray]:
        """(config entries, kernel addresses, machine_data) of the system's machines."""
        system = self.system
        machines = system.machines
        kernels = np.zeros(len(self.layout["kernels"]), dtype=np.int64)
        config = dict.fromkeys(MACHINE_CONFIG, 0)
        if machines is None and not system.moment_loads:
            return config, kernels, np.zeros(1)
        data = [np.zeros(2 * system.n_elements)]
        config["machines"] = 1
        kernels[self.layout["kernels"].index("point_moment")] = _address(
            system.common.kernels["point_moment"]
        )
        moments = self._load_moments()
        if machines is None:
            config["moments"] = len(moments)
            return config, kernels, np.ascontiguousarray(np.concatenate(data + moments))
        damping = machines.damping
        if damping is not None and damping.groups:
            config["damped"] = 1
            data[0] = np.r_[damping.axial_time, damping.bending_time]
            module = damping.groups[0][0]  # one formulation: the C engine holds one
            kernels[self.layout["kernels"].index("damping_force")] = _address(
                module.kernels["damping_force"]
            )
        for name in (
            "follower_force",
            "distributed_local_force",
            "body_inertia",
            "body_gravity",
            "body_energy",
            "servo",
            "servo_ground",
        ):
            kernels[self.layout["kernels"].index(name)] = _address(machines.kernels.kernels[name])
        lines = machines.line_loads
        if lines is not None:
            part = lines.followers
            config["followers"] = len(part.elements)
            data += [
                self._record(
                    "follower",
                    element=k,
                    position=y,
                    force_t=f[0],
                    force_n=f[1],
                    profile=self.profile(system.model.loads[i].profile),
                )
                for i, k, y, f in zip(
                    part.loads, part.elements, part.positions, part.values, strict=True
                )
            ]
            part = lines.local
            config["line_elements"] = len(part.elements)
            data += [
                self._record(
                    "line",
                    element=k,
                    load_t=f[0],
                    load_n=f[1],
                    profile=self.profile(system.model.loads[i].profile),
                )
                for i, k, f in zip(part.loads, part.elements, part.values, strict=True)
            ]
        bodies = machines.bodies
        if bodies is not None:
            config["bodies"], config["rigid"] = bodies.count, int(bodies.rigid)
            data += [
                self._record(
                    "body",
                    element=bodies.elements[b],
                    position=bodies.position[b],
                    mass=bodies.mass[b],
                    inertia=bodies.inertia[b],
                    offset_t=bodies.offset_t[b],
                    offset_n=bodies.offset_n[b],
                )
                for b in range(bodies.count)
            ]
        motors = machines.motors
        if motors is not None:  # torque motors: moments of +-1 x the torque profile
            moments += [
                self._record(
                    "moment",
                    element=motors.moment_elements[k],
                    position=motors.moment_positions[k],
                    scale=motors.moment_signs[k],
                    profile=self.profile(motors.motors[i].torque),
                )
                for k, i in enumerate(motors.moment_motor)
            ]
        config["moments"] = len(moments)
        data += moments
        if motors is not None:
            for servos in (motors.pairs, motors.grounded):  # the Python loop's order
                pair = servos is motors.pairs
                for k, i in enumerate(servos.indices):
                    config["servos"] += 1
                    data.append(
                        self._record(
                            "servo",
                            element_a=servos.elements[0][k] if pair else -1,
                            position_a=servos.position[0][k] if pair else 0.0,
                            element_b=servos.elements[-1][k],
                            position_b=servos.position[-1][k],
                            stiffness=servos.stiffness[k],
                            damping=servos.damping[k],
                            reference=servos.reference[k],
                            profile=self.profile(motors.motors[i].angle),
                        )
                    )
        return config, kernels, np.ascontiguousarray(np.concatenate(data), dtype=float)

    def _load_moments(self) -> list[np.ndarray]:
        """The moment records of the moment loads: M x the load's profile, at its point (the
        torque motors' records, evaluated by the same point_moment kernel)."""
        system = self.system
        return [
            self._record(
                "moment",
                element=location.element,
                position=location.position,
                scale=load.value,
                profile=self.profile(load.profile),
            )
            for load, location in zip(system.moment_loads, system.moment_locations, strict=True)
        ]

    def _record(self, group: str, **values: float) -> np.ndarray:
        fields = self.layout[group]
        return np.array([float(values[name]) for name in fields])


def coupled_rows(system: System, full_map: np.ndarray) -> list[np.ndarray]:
    """The reduced rows that one machine couples beyond an element: each servo between two
    points (its two elements), for the band of the C engine's matrices."""
    motors = None if system.machines is None else system.machines.motors
    if motors is None or not motors.pairs.indices:
        return []
    return list(full_map[motors.pair_dofs])


def _address(kernel) -> int:
    """The address of a C kernel's symbol (the runtime loaded its library)."""
    return int(ctypes.cast(kernel.impl, ctypes.c_void_p).value)
