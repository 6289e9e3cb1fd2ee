"""The assembled system: coordinates, elements, linear constraints eliminated as
q = T(t) (D qbar + P b).

Every beam has 4 (n + 1) absolute coordinates [r, r'] per node. Joints are linear equations
C qt = b in those coordinates (r(s) = S(Y) e is linear in e); they are eliminated by sparse
Gauss-Jordan elimination, so the independent coordinates qbar are a subset of qt and the
reduced matrices keep the sparsity of the chain. T(t) is the identity but on the slope pairs of
driven clamps' nodes, which it turns with their drives (frames.py): a model without a driven
clamp has T = I and runs exactly as before. Element loops are vectorized kernel calls.
"""

from __future__ import annotations

import contextlib
import functools
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sps

from .. import kernels
from .constraints import constraint_rows, eliminate
from .derived import Derived, model_state
from .element_inputs import group_inputs, kernel_inputs, module_extra_inputs
from .errors import ModelError
from .frames import RotatedNodes
from .linalg import MatrixLayout
from .model import N_DOF, Formulation, Joint, Model, Point


@functools.cache
def _cached_path(transform_shape: tuple[int, ...], block_shape: tuple[int, ...]) -> list:
    """The contraction path einsum(optimize=True) picks for these shapes, found once."""
    transform, blocks = np.empty(transform_shape), np.empty(block_shape)
    spec = "bia,sbij,bjc->sbac" if len(block_shape) == 4 else "bia,bij,bjc->bac"
    return np.einsum_path(spec, transform, blocks, transform, optimize=True)[0]


def _path(transform: np.ndarray, blocks: np.ndarray) -> list:
    return _cached_path(transform.shape, blocks.shape)


@dataclass(frozen=True)
class Location:
    """A beam point as (element, Y = x/l in [0, 1])."""

    element: int
    position: float


@dataclass
class _Group:
    """Elements that share a formulation and a kind of reference shape, hence a kernel module.

    inputs: the per-element inputs that the module's kernels take after the standard ones, by
    name, one row per element of the group (e.g. "reference": the stress-free coordinates of
    curved elements); the kernels are called with them in their signature's order.
    """

    formulation: Formulation
    elements: np.ndarray
    module: kernels.KernelModule
    #: Extra per-element kernel inputs by name, one row per element of the group
    #: (core/element_inputs.py): a user formulation's parameters, a curved element's reference.
    inputs: dict[str, np.ndarray] = field(default_factory=dict)
    #: kernel name -> its per-element inputs for all the group's elements, built on first use
    #: (element_inputs.kernel_inputs): the hot path of every force call looks them up once.
    call_inputs: dict[str, list[np.ndarray]] = field(default_factory=dict, repr=False)


def _elastic_module(formulation: Formulation, curved: bool, backend: str) -> kernels.KernelModule:
    """The elastic kernels of a formulation: a user formulation's file, or a variant (its
    curved-reference kernels for the elements of curved beams)."""
    f = formulation
    if f.file is not None:
        return kernels.load_formulation(f.file, f.quadrature, backend)
    reference = "curved" if curved else "straight"
    return kernels.load_variant(f.axial, f.bending, f.quadrature, backend, reference)


class System:
    """A model turned into arrays: what the analyses evaluate at every step."""

    def __init__(self, model: Model, backend: str = "auto") -> None:
        model.validate()
        self.model = model
        #: what runs derive from this System alone, kept (core/derived.py)
        self.derived = Derived()
        self.common = kernels.load_common(backend)
        self._layout_coordinates()
        self._load_groups(backend)
        self._eliminate_constraints()
        self.machines = None  # damping, bodies, motors, follower and distributed loads
        if model.has_machines:
            from .machines import Machines

            self.machines = Machines(self, backend)
        self._build_layout()
        self._prepare_loads()

    def model_state(self) -> tuple:
        """The key of what runs derive from this System (derived.model_state)."""
        return model_state(self.model)

    # ------------------------------------------------------------------ coordinates
    def _layout_coordinates(self) -> None:
        model = self.model
        offsets, first_element, n = {}, {}, 0
        dofs, lengths, props, beam_of = [], [], [], []
        reference = []
        for b, beam in enumerate(model.beams):
            offsets[beam.name] = n
            first_element[beam.name] = len(lengths)
            le = beam.length / beam.elements
            for k in range(beam.elements):
                dofs.append(n + 4 * k + np.arange(N_DOF))
                lengths.append(le)
                props.append((beam.density, beam.youngs_modulus, beam.area, beam.second_moment))
                beam_of.append(b)
            reference.extend(beam.reference_nodes().ravel())
            n += 4 * (beam.elements + 1)
        self.n_full = n
        self.beam_offsets = offsets
        self.beam_first_element = first_element
        self.element_dofs = np.array(dofs, dtype=np.intp)
        self.element_beam = np.array(beam_of, dtype=np.intp)
        self.length = np.array(lengths)
        props = np.array(props)
        self.density, self.youngs_modulus, self.area, self.second_moment = (
            np.ascontiguousarray(props[:, i]) for i in range(4)
        )
        self.n_elements = len(lengths)
        self.q_reference = np.array(reference)

    def _load_groups(self, backend: str) -> None:
        by_formulation: dict[tuple[Formulation, bool], list[int]] = {}
        for k, b in enumerate(self.element_beam):
            beam = self.model.beams[b]
            key = (self.model.formulation_of(beam), beam.curved)
            by_formulation.setdefault(key, []).append(k)
        self.groups = [
            _Group(f, np.array(ks, dtype=np.intp), _elastic_module(f, curved, backend))
            for (f, curved), ks in by_formulation.items()
        ]
        for group in self.groups:  # the beams' elements are consecutive, in beam order
            beams, counts = np.unique(self.element_beam[group.elements], return_counts=True)
            group.inputs = group_inputs(
                [self.model.beams[b] for b in beams],
                counts.tolist(),
                module_extra_inputs(group.module),
                group.module.parameter_units,
            )
        self.backend = self.common.backend

    def locate(self, point: Point) -> Location:
        """Element and Y of a beam point (an interior node is Y = 0 of the element after it);
        found once per point (every run's probes and reactions ask again)."""
        found = self.derived("locations", self.model_state(), dict)
        try:
            return found[point]
        except (KeyError, TypeError):  # new, or a point that does not hash
            pass
        self.model.check_point(point, "point")
        elements, positions = self.locate_arc(point.beam, np.array([point.arc_length]))
        location = Location(int(elements[0]), float(positions[0]))
        with contextlib.suppress(TypeError):  # a point that does not hash: not kept
            found[point] = location
        return location

    def locate_arc(self, beam_name: str, arc_length: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Elements and Y of many arc lengths (m) along one beam, vectorized; see locate."""
        beam = self.model.beam(beam_name)
        le = beam.length / beam.elements
        s = np.clip(np.asarray(arc_length, float), 0.0, beam.length)
        k = np.minimum(np.floor(s / le).astype(np.intp), beam.elements - 1)
        positions = np.clip(s / le - k, 0.0, 1.0)
        return self.beam_first_element[beam.name] + k, positions

    def shape_rows(self, location: Location) -> tuple[np.ndarray, np.ndarray]:
        """S(Y) and S'(Y) (2x8 each) of a location, evaluated by the point_state kernel."""
        identity = np.eye(N_DOF)
        state = np.zeros((N_DOF, 4))
        self.common.point_state(
            identity,
            np.full(N_DOF, location.position),
            np.full(N_DOF, self.length[location.element]),
            state,
        )
        return state[:, :2].T.copy(), state[:, 2:].T.copy()

    # ------------------------------------------------------------------ constraints
    def point_rows(self, point: Point) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(element dofs, S, S') of a beam point."""
        location = self.locate(point)
        s, sp = self.shape_rows(location)
        return self.element_dofs[location.element], s, sp

    def _eliminate_constraints(self) -> None:
        """Joint rows, eliminated as qt = D qbar + P b (see constraints), and the rotated
        nodes of the driven clamps (q = T(t) qt, see frames)."""
        self.constraint_rows = constraint_rows(self.model, self.point_rows, self.q_reference)
        elimination = eliminate(self.constraint_rows, self.n_full, self.model)
        self.elimination = elimination
        self.D, self.P = elimination.D, elimination.P
        self.DT = self.D.T.tocsr()
        self.offset = self.P @ elimination.b_constant  # P b
        self.independent, self.reduced_index = elimination.independent, elimination.reduced_index
        self.n = elimination.n
        self.selection = elimination.selection  # joints only fix or share coordinates
        self.frames = self._rotated_nodes()
        #: True when a driven clamp turns coordinates with time (q = T(t) qt)
        self.rotating = self.frames is not None

    def _rotated_nodes(self) -> RotatedNodes | None:
        """The slope pairs of the driven clamps' nodes; ModelError for a driven clamp between
        nodes, or another joint that uses such a pair (its row would turn with the drive)."""
        driven = [(j, jt) for j, jt in enumerate(self.model.joints) if jt.rotation is not None]
        if not driven:
            return None
        dofs = []
        for j, joint in driven:
            location = self.locate(joint.at)
            at_node = min(location.position, 1.0 - location.position) < 1e-12
            if not at_node:
                beam = self.model.beam(joint.at.beam)
                le = beam.length / beam.elements
                raise ModelError(
                    f"joint {j} ({joint.describe()}): a driven clamp must sit at a node (the "
                    f"beam's start or end or an element boundary, every {le:g} m along "
                    f"{beam.name}), not at s = {joint.at.arc_length:g} m",
                    ("joints", j),
                )
            first = 2 if location.position < 0.5 else 6
            dofs.append(self.element_dofs[location.element][first : first + 2])
        pairs = np.array(dofs, dtype=np.intp)
        owners = {int(d): j for (j, _), pair in zip(driven, pairs, strict=True) for d in pair}
        for row in self.constraint_rows:
            for d in row.coefficients:
                j = owners.get(int(d))
                if j is not None and row.joint != j:
                    other = self.model.joints[row.joint]
                    raise ModelError(
                        f"joint {row.joint} ({other.describe()}) uses the slope at the node of "
                        f"the driven clamp {j}, which turns with its drive; move the joint to "
                        "another node",
                        ("joints", row.joint),
                    )
        return RotatedNodes(
            pairs, tuple(jt.rotation for _, jt in driven), tuple(j for j, _ in driven)
        )

    def frame_coordinates(self, qbar: np.ndarray) -> np.ndarray:
        """qt = D qbar + P b: the full coordinates with driven nodes in their drives' frames."""
        return self.D @ qbar + self.offset

    def expand(self, qbar: np.ndarray, t: float = 0.0) -> np.ndarray:
        """Full coordinates q = T(t) (D qbar + P b)."""
        qt = self.D @ qbar + self.offset
        return qt if self.frames is None else self.frames.to_full(qt, t)

    def expand_rate(
        self, vbar: np.ndarray, t: float = 0.0, qbar: np.ndarray | None = None
    ) -> np.ndarray:
        """Full rates q' = T D vbar + T' qt (qbar is needed when a driven clamp turns)."""
        vt = self.D @ vbar
        if self.frames is None:
            return vt
        if qbar is None:
            raise ValueError("the rates of a model with a driven clamp need the coordinates too")
        qt = self.D @ qbar + self.offset
        return self.frames.to_full(vt, t) + self.frames.frame_velocity(qt, t)

    def frame_acceleration(self, qbar: np.ndarray, vbar: np.ndarray, t: float) -> np.ndarray:
        """2 T' D vbar + T'' qt: the part of q'' that the turning frames make (full)."""
        return self.frames.frame_acceleration(self.D @ qbar + self.offset, self.D @ vbar, t)

    def reduce(self, full_vector: np.ndarray, t: float | np.ndarray = 0.0) -> np.ndarray:
        """D^T T(t)^T v: a full generalized force in the independent coordinates (sample rows
        (samples, n_full) at times t: one row each)."""
        if self.frames is not None:
            full_vector = self.frames.to_frame(full_vector, t)
        if full_vector.ndim == 2:
            return (self.DT @ full_vector.T).T
        return self.DT @ full_vector

    # ------------------------------------------------------------------ matrices
    def _build_layout(self) -> None:
        """Assembly map from element (and moment-load) blocks, and the 16 x 16 blocks of
        machines between two elements, to reduced matrix storage."""
        self.moment_loads = [ld for ld in self.model.loads if ld.type == "moment"]
        self.moment_locations = [self.locate(ld.at) for ld in self.moment_loads]
        block_dofs = [self.element_dofs] + [
            self.element_dofs[[loc.element]] for loc in self.moment_locations
        ]
        self.block_dofs = np.concatenate(block_dofs) if len(block_dofs) > 1 else self.element_dofs
        self.pair_dofs = None if self.machines is None else self.machines.pair_dofs
        cols, self._transform = self._block_columns(self.block_dofs)
        self.block_cols = cols
        rows_idx, cols_idx = self._block_entries(cols)
        self._pair_transform = None
        if self.pair_dofs is not None:
            pair_cols, self._pair_transform = self._block_columns(self.pair_dofs)
            pair_rows, pair_cols = self._block_entries(pair_cols)
            rows_idx, cols_idx = np.r_[rows_idx, pair_rows], np.r_[cols_idx, pair_cols]
        self.layout = MatrixLayout(self.n, rows_idx, cols_idx)
        self._hits = self._pair_hits = None
        if self.frames is not None:
            self._hits = self.frames.hits(self.block_dofs)
            if self.pair_dofs is not None:
                self._pair_hits = self.frames.hits(self.pair_dofs)
        mass = np.zeros((self.n_elements, N_DOF, N_DOF))
        self.common.mass_matrix(self.length, self.density, self.area, mass)
        self.element_mass = mass
        self.mass_storage = self.assemble_matrix(mass)  # at t = 0 (static and modal analyses)
        self.mass = self.layout.to_sparse(self.mass_storage).tocsr()  # reduced M (sparse)
        r = np.repeat(self.element_dofs, N_DOF, axis=1).ravel()
        c = np.tile(self.element_dofs, (1, N_DOF)).ravel()
        self.full_mass = sps.csr_matrix((mass.ravel(), (r, c)), shape=(self.n_full, self.n_full))

    def _block_columns(self, dofs: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """Reduced columns of every block of full dofs (n marks a dropped one) and, when D is
        not a selection, the dense transform of each block's rows of D."""
        if self.selection:
            cols = np.where(self.reduced_index[dofs] >= 0, self.reduced_index[dofs], self.n)
            return cols, None
        d = self.D.tocsr()
        width = max(len(np.unique(d[block].indices)) for block in dofs)
        cols = np.full((len(dofs), width), self.n, dtype=np.intp)
        transform = np.zeros((len(dofs), dofs.shape[1], width))
        for b, block in enumerate(dofs):
            sub = d[block]
            unique = np.unique(sub.indices)
            cols[b, : len(unique)] = unique
            transform[b, :, : len(unique)] = sub[:, unique].toarray()
        return cols, transform

    @staticmethod
    def _block_entries(cols: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        n_blocks, m = cols.shape
        rows_idx = np.repeat(cols, m, axis=1).reshape(n_blocks, m, m)
        cols_idx = np.tile(cols, (1, m)).reshape(n_blocks, m, m)
        return rows_idx.ravel(), cols_idx.ravel()

    def _pad_blocks(
        self, element_blocks: np.ndarray, moment_blocks: np.ndarray | None = None
    ) -> np.ndarray:
        n_extra = len(self.block_dofs) - self.n_elements
        if n_extra == 0:
            return element_blocks
        if moment_blocks is None:
            moment_blocks = np.zeros((*element_blocks.shape[:-3], n_extra, N_DOF, N_DOF))
        return np.concatenate([element_blocks, moment_blocks], axis=-3)

    @staticmethod
    def _reduce(blocks: np.ndarray, transform: np.ndarray | None) -> np.ndarray:
        if transform is None:
            return blocks
        spec = "bia,sbij,bjc->sbac" if blocks.ndim == 4 else "bia,bij,bjc->bac"  # 4: samples
        return np.einsum(spec, transform, blocks, transform, optimize=_path(transform, blocks))

    def _reduce_blocks(self, blocks: np.ndarray) -> np.ndarray:
        return self._reduce(blocks, self._transform)

    def assemble_matrix(
        self,
        element_blocks: np.ndarray,
        moment_blocks: np.ndarray | None = None,
        pair_blocks: np.ndarray | None = None,
        t: float | np.ndarray = 0.0,
        right: np.ndarray | None = None,
        right_only: bool = False,
    ) -> np.ndarray:
        """Reduced storage of D^T T(t)^T (sum of blocks) T(t) D; pair_blocks: the 16 x 16
        blocks of machines between two elements (zero when None). right, right_only: the
        blocks are first multiplied by a pair factor on the right (RotatedNodes.project_blocks);
        only with driven clamps. t an array of times: element_blocks (samples, n_elements, 8,
        8), the storages (samples, size) of every sample at its time."""
        samples = isinstance(t, np.ndarray) and t.ndim > 0
        if samples:
            element_blocks = np.broadcast_to(element_blocks, (len(t), *element_blocks.shape[-3:]))
        lead = element_blocks.shape[:-3]
        blocks = self._pad_blocks(element_blocks, moment_blocks)
        if self.frames is not None:
            blocks = self.frames.project_blocks(blocks, self._hits, t, right, right_only)
        values = self._reduce_blocks(blocks)
        if self.pair_dofs is not None:
            if pair_blocks is None:
                pair_blocks = np.zeros((*lead, len(self.pair_dofs), 2 * N_DOF, 2 * N_DOF))
            if self.frames is not None:
                pair_blocks = self.frames.project_blocks(
                    pair_blocks, self._pair_hits, t, right, right_only
                )
            pairs = self._reduce(pair_blocks, self._pair_transform)
            values = np.concatenate([values.reshape(*lead, -1), pairs.reshape(*lead, -1)], axis=-1)
        if samples:
            return self.layout.assemble_samples(values.reshape(len(t), -1))
        return self.layout.assemble(values)

    def scatter(self, element_vectors: np.ndarray, dofs: np.ndarray | None = None) -> np.ndarray:
        """Sum of element vectors into a full-coordinate vector; element vectors with a leading
        sample axis (samples, blocks, m): one full vector per sample (samples, n_full)."""
        dofs = self.element_dofs if dofs is None else dofs
        if element_vectors.ndim == dofs.ndim:
            return np.bincount(dofs.ravel(), weights=element_vectors.ravel(), minlength=self.n_full)
        samples = len(element_vectors)
        flat = (np.arange(samples)[:, None, None] * self.n_full + dofs[None]).ravel()
        total = np.bincount(flat, weights=element_vectors.ravel(), minlength=samples * self.n_full)
        return total.reshape(samples, self.n_full)

    # ------------------------------------------------------------------ forces
    def _prepare_loads(self) -> None:
        model = self.model
        gravity = np.zeros((self.n_elements, N_DOF))
        gx, gy = (np.full(self.n_elements, g) for g in model.gravity)
        self.common.gravity_force(self.length, self.density, self.area, gx, gy, gravity)
        self.gravity_force = self.scatter(gravity)
        self.point_forces = []  # (load, full vector)
        for load in model.loads:
            if load.type != "force":
                continue
            location = self.locate(load.at)
            out = np.zeros((1, N_DOF))
            self.common.point_force(
                np.array([location.position]),
                self.length[[location.element]],
                np.array([load.value[0]]),
                np.array([load.value[1]]),
                out,
            )
            self.point_forces.append(
                (load, self.scatter(out, self.element_dofs[[location.element]]))
            )
        self._moment_elements = np.array(
            [loc.element for loc in self.moment_locations], dtype=np.intp
        )
        self._moment_positions = np.array([loc.position for loc in self.moment_locations])
        self._moment_values = np.array([ld.value for ld in self.moment_loads], dtype=float)

    def load_factors(self, t: float) -> np.ndarray:
        """Ramp factor of every load (in model order) at time t."""
        return np.array([ld.factor(t) for ld in self.model.loads])

    def elastic_forces(self, q: np.ndarray, jacobian: bool) -> tuple[np.ndarray, np.ndarray | None]:
        """Element elastic forces (n_elem, 8) and, optionally, Jacobians (n_elem, 8, 8)."""
        coordinates = q[self.element_dofs]
        forces = np.empty((self.n_elements, N_DOF))
        jacobians = np.empty((self.n_elements, N_DOF, N_DOF)) if jacobian else None
        for group in self.groups:
            k = group.elements
            if len(self.groups) == 1:
                e, f, j = coordinates, forces, jacobians
            else:
                e, f = np.ascontiguousarray(coordinates[k]), np.empty((len(k), N_DOF))
                j = np.empty((len(k), N_DOF, N_DOF)) if jacobian else None
            kernel = group.module.elastic_force
            kernel(e, *kernel_inputs(self, group, kernel), f, j)
            if len(self.groups) > 1:
                forces[k] = f
                if jacobian:
                    jacobians[k] = j
        return forces, jacobians

    def applied_force(
        self, q: np.ndarray, factors: np.ndarray, jacobian: bool, gravity_factor: float = 1.0
    ) -> tuple[np.ndarray, np.ndarray | None]:
        """Full external generalized force (gravity, point forces, moments) and moment
        Jacobians; sample rows of q with factors (samples, loads) and a gravity factor (or one
        per sample) give a force per sample (no Jacobians)."""
        samples = len(q) if q.ndim == 2 else 0
        per_load = factors.T if samples else factors  # a factor per load (one per sample)
        if samples:
            gravity_factor = np.asarray(gravity_factor, float)[..., None]
        total = (
            gravity_factor * self.gravity_force
            if self.model.gravity != (0.0, 0.0)
            else np.zeros(self.n_full)
        )
        if samples:
            total = total + np.zeros((samples, self.n_full))
        force_factors = [
            f for ld, f in zip(self.model.loads, per_load, strict=True) if ld.type == "force"
        ]
        for (_, vector), factor in zip(self.point_forces, force_factors, strict=True):
            total = total + (factor[:, None] if samples else factor) * vector
        moment_jacobians = None
        if self.moment_loads:
            moment_factors = np.array(
                [f for ld, f in zip(self.model.loads, per_load, strict=True) if ld.type == "moment"]
            )  # (moments,) or (moments, samples)
            dofs = self.element_dofs[self._moment_elements]
            e = q[dofs] if not samples else q[:, dofs].reshape(-1, N_DOF)
            e = np.ascontiguousarray(e)
            out = np.zeros((len(e), N_DOF))
            moment_jacobians = np.zeros((len(e), N_DOF, N_DOF)) if jacobian else None
            positions, lengths = self._moment_positions, self.length[self._moment_elements]
            if samples:
                positions, lengths = np.tile(positions, samples), np.tile(lengths, samples)
            self.common.point_moment(
                e,
                positions,
                lengths,
                (self._moment_values * moment_factors.T).ravel(),
                out,
                moment_jacobians,
            )
            total = total + self.scatter(
                out.reshape(samples, *dofs.shape) if samples else out, dofs
            )
        return total, moment_jacobians

    def residual(
        self,
        qbar: np.ndarray,
        t: float,
        load_factor: float | None = None,
        jacobian: bool = False,
    ) -> tuple[np.ndarray, np.ndarray | None]:
        """f(qbar, t) = D^T T(t)^T (Q_elastic - Q_applied) and its Jacobian storage.

        load_factor None: dynamic ramps at time t; a number: every load (and gravity) scaled by it.
        The equations of motion are Mbar qbar'' + f = 0 (with driven clamps, plus the inertia
        of the turning frames, AncfProblem.frame_force).
        """
        q = self.expand(qbar, t)
        if load_factor is None:
            factors, gravity_factor = self.load_factors(t), 1.0
        else:
            factors, gravity_factor = self.static_factors(load_factor), load_factor
        forces, jacobians = self.elastic_forces(q, jacobian)
        applied, moment_jacobians = self.applied_force(q, factors, jacobian, gravity_factor)
        full = self.scatter(forces) - applied
        pairs = None
        if self.machines is not None:
            extra, blocks, pairs = self.machines.configuration(
                q, t, load_factor, factors, gravity_factor, jacobian
            )
            full = full + extra
            if jacobian:
                jacobians = jacobians + blocks
        storage = None
        if jacobian:
            storage = self.assemble_matrix(
                jacobians, None if moment_jacobians is None else -moment_jacobians, pairs, t
            )
        return self.reduce(full, t), storage

    def mass_at(self, t: float) -> tuple[object, np.ndarray]:
        """The reduced mass D^T T^T M T D at t: (sparse, storage); constant without driven
        clamps (then mass and mass_storage)."""
        if self.frames is None:
            return self.mass, self.mass_storage
        cached = getattr(self, "_mass_cache", None)
        if cached is None or cached[0] != t:
            storage = self.assemble_matrix(self.element_mass, t=t)
            cached = (t, self.layout.to_sparse(storage).tocsr(), storage)
            self._mass_cache = cached
        return cached[1], cached[2]

    def static_factors(self, load_factor: float) -> np.ndarray:
        """Factor of every load in a static run: the load factor times the settled value of
        the load's time profile (1 for a constant or ramped load)."""
        return load_factor * np.array([ld.static_factor() for ld in self.model.loads])

    # ------------------------------------------------------------------ states
    def initial_state(self) -> tuple[np.ndarray, np.ndarray]:
        """Reference shape at rest, or rotating rigidly about the first pin or clamp (the
        reference is the state in the drives' frames, so a driven node starts at theta(0))."""
        qbar = self.q_reference[self.independent].copy()
        omega = self.model.initial_angular_velocity
        vbar = np.zeros(self.n)
        if omega != 0.0:
            grounded = [j for j in self.model.joints if j.pivot]
            if not grounded:
                raise ValueError("initial angular_velocity needs a pin or clamp to rotate about")
            location = self.locate(grounded[0].at)
            s, _ = self.shape_rows(location)
            centre = s @ self.q_reference[self.element_dofs[location.element]]
            nodes = self.q_reference.reshape(-1, 4)
            rate = np.empty_like(nodes)
            rate[:, 0] = -omega * (nodes[:, 1] - centre[1])
            rate[:, 1] = omega * (nodes[:, 0] - centre[0])
            rate[:, 2] = -omega * nodes[:, 3]
            rate[:, 3] = omega * nodes[:, 2]
            rate = rate.ravel()
            if self.frames is not None:  # w' = R^T (r'' - R' w) on a driven node
                qt = self.frame_coordinates(qbar)
                rate = self.frames.to_frame(rate - self.frames.frame_velocity(qt, 0.0), 0.0)
            vbar = rate[self.independent]
        return qbar, vbar

    def reduce_state(
        self, q: np.ndarray, qd: np.ndarray, t: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """(qbar, vbar) of a full state at t (the inverse of expand and expand_rate)."""
        if self.frames is None:
            return q[self.independent].copy(), qd[self.independent].copy()
        qt = self.frames.to_frame(q, t)
        vt = self.frames.to_frame(qd - self.frames.frame_velocity(qt, t), t)
        return qt[self.independent].copy(), vt[self.independent].copy()

    def constraint_residual(self, q: np.ndarray, t: float = 0.0) -> np.ndarray:
        """C qt - b of every joint equation, qt = T(t)^T q (zero up to round-off)."""
        b = self.elimination.b_constant
        if self.frames is not None:
            q = self.frames.to_frame(q, t)
        return (
            np.array(
                [sum(c * q[k] for k, c in row.coefficients.items()) for row in self.constraint_rows]
            )
            - b
        )

    def joint_of(self, joint: Joint) -> int:
        return self.model.joints.index(joint)
