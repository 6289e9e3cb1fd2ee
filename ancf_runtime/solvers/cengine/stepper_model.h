/* The ANCF beams as the C stepper's model: the problem interface of stepper_state.h.
 *
 * It mirrors AncfProblem (ancf_runtime/solvers/dynamics/problem.py) operation by operation.
 *
 * Kernel interface: a file that includes this header (through stepper_core.h) defines the two
 * element kernels of its formulation first, printed from its KernelSpecs by codegen,
 *   static void element_force(n, e, length, youngs_modulus, area, second_moment, extra,
 *                             force, jacobian)
 *   static void element_energy(n, e, length, youngs_modulus, area, second_moment, extra, energy)
 * each over n elements in a row (e[n][8]; extra[n][extras]: the formulation's further
 * per-element inputs, such as a user formulation's parameters, none for the shipped variants;
 * force[n][8], jacobian[n][8][8] or NULL; energy[n][2]: axial, bending), with the prototypes
 * below.
 *
 * Coordinates: the reduced state x gives element coordinate d of element k as
 *   e[k][d] = (map[k][d] >= 0 ? x[map[k][d]] : 0) + offset[k][d],
 * that is q = D qbar + P b with D a 0/1 map (joints that fix or share nodal coordinates).
 * Driven clamps' nodes then turn with their drives, e = T(t) e_t (stepper_frames.h); without
 * one (frames NULL) every loop here is the one of a model without them.
 */
#ifndef ANCF_STEPPER_MODEL_H
#define ANCF_STEPPER_MODEL_H

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "band.h"
#include "dense.h"
#include "stepper_layout.h"
#include "stepper_state.h"

#define N_DOF 8
#define BLOCK 32 /* elements per kernel call */

#include "stepper_frames.h"

struct Machines; /* stepper_machines.h: damping, bodies, follower and distributed loads */

/* The kernel interface: defined by the including stepper file. */
static void element_force(const int64_t n, const double *restrict e,
                          const double *restrict length, const double *restrict youngs_modulus,
                          const double *restrict area, const double *restrict second_moment,
                          const double *restrict extra, double *restrict force,
                          double *restrict jacobian);
static void element_energy(const int64_t n, const double *restrict e,
                           const double *restrict length, const double *restrict youngs_modulus,
                           const double *restrict area, const double *restrict second_moment,
                           const double *restrict extra, double *restrict energy);

struct Model {
    int64_t ne, loads;
    int64_t *map;        /* ne x 8 reduced index of each element coordinate, or -1 */
    double *offset;      /* ne x 8 constant part (P b) of each element coordinate */
    double *length, *youngs_modulus, *area, *second_moment;
    int64_t extras;      /* further per-element kernel inputs per element */
    double *extra;       /* ne x extras, row per element (the kernel interface's extra) */
    double *element_mass; /* ne x 8 x 8 */
    double *mass, *mass_lu; /* the reduced mass matrix (band layout) and its LU */
    int64_t *mass_pivots;
    int64_t mass_upper;
    double *mass_inverse; /* config dense_mass: M^-1, dense (band_inverse); NULL: the LU solves */
    double *gravity;      /* reduced gravity force */
    double *load_vectors; /* loads x n reduced point forces at full value */
    double *profiles;     /* the time profile of each point force, then the machines' (profiles.h) */
    struct Machines *machines; /* NULL: none */
    double *energy0, *energy1; /* element strain energies at q0 and at the candidate q1 */
    double *energy_scratch;    /* ne element energies of the monitor */
    double *elastic, *applied, *power0, *power1; /* scratch vectors of n */
    Frames *frames;  /* the driven clamps' rotated nodes; NULL: none */
    double t_energy1; /* the time of energy1 (the energy-conserving candidate) */
};

/* ------------------------------------------------------------------------------------------ */
/* the reduced mass matrix */

/* y = M x. M is symmetric, so row i is read from column i (contiguous), summed in column order
 * like the CSR product of the Python loop. */
static void model_mass_times(const Stepper *s, const double *x, double *y)
{
    const double *mass = s->model->mass;
    for (int64_t i = 0; i < s->n; ++i) {
        const int64_t first = max64(0, i - s->band.ku), last = min64(s->n - 1, i + s->band.kl);
        const double *column = mass + s->band.kv - i + i * s->band.ldab;
        double sum = 0.0;
        for (int64_t j = first; j <= last; ++j) {
            sum += column[j] * x[j];
        }
        y[i] = sum;
    }
}

/* matrix = c M in the band rows; the fill-in rows above are band_factor's. */
static void scaled_mass(const Stepper *s, double c, double *matrix)
{
    for (int64_t j = 0; j < s->n; ++j) {
        const double *mass = s->model->mass + j * s->band.ldab;
        double *out = matrix + j * s->band.ldab;
        for (int64_t i = s->band.kl; i < s->band.ldab; ++i) {
            out[i] = c * mass[i];
        }
    }
}

/* ------------------------------------------------------------------------------------------ */
/* element loops */

/* Element coordinates of elements first .. first + count - 1 at the reduced state x. */
static void gather(const Model *m, int64_t first, int64_t count, const double *x, double *e)
{
    for (int64_t b = 0; b < count; ++b) {
        for (int64_t d = 0; d < N_DOF; ++d) {
            const int64_t slot = (first + b) * N_DOF + d;
            const int64_t row = m->map[slot];
            e[b * N_DOF + d] = (row >= 0 ? x[row] : 0.0) + m->offset[slot];
        }
    }
}

/* vector[rows] += values (8) and, with a matrix, matrix[rows, rows] += scale * block (8 x 8). */
static void scatter(const Stepper *s, const int64_t *rows, const double *values,
                    const double *block, double scale, double *vector, double *matrix)
{
    for (int64_t d = 0; d < N_DOF; ++d) {
        if (rows[d] >= 0) {
            vector[rows[d]] += values[d];
        }
    }
    if (!matrix) {
        return;
    }
    int64_t column[N_DOF]; /* band_slot(i, rows[c]) = i + column[c] */
    for (int64_t c = 0; c < N_DOF; ++c) {
        column[c] = rows[c] >= 0 ? band_slot(&s->band, 0, rows[c]) : -1;
    }
    for (int64_t d = 0; d < N_DOF; ++d) {
        if (rows[d] < 0) {
            continue;
        }
        for (int64_t c = 0; c < N_DOF; ++c) {
            if (column[c] >= 0) {
                matrix[rows[d] + column[c]] += scale * block[d * N_DOF + c];
            }
        }
    }
}

/* Reduced elastic force at x (time t) into f; with a matrix, its stiffness is added there. */
static void elastic_force(const Stepper *s, const double *x, double t, double *f,
                          double *matrix)
{
    const Model *m = s->model;
    Frames *fr = m->frames;
    double e[BLOCK * N_DOF], force[BLOCK * N_DOF], jacobian[BLOCK * N_DOF * N_DOF];
    memset(f, 0, (size_t)s->n * sizeof(double));
    if (fr) {
        frames_at(fr, m->profiles, t);
    }
    for (int64_t first = 0; first < m->ne; first += BLOCK) {
        const int64_t count = min64(BLOCK, m->ne - first);
        gather(m, first, count, x, e);
        if (fr) {
            frames_turn(fr, first, count, e);
        }
        element_force(count, e, m->length + first, m->youngs_modulus + first, m->area + first,
                      m->second_moment + first, m->extra + first * m->extras, force,
                      matrix ? jacobian : NULL);
        for (int64_t b = 0; b < count; ++b) {
            if (fr) {
                frames_project(fr, first + b, force + b * N_DOF,
                               matrix ? jacobian + b * N_DOF * N_DOF : NULL);
            }
            scatter(s, m->map + (first + b) * N_DOF, force + b * N_DOF,
                    jacobian + b * N_DOF * N_DOF, 1.0, f, matrix);
        }
    }
}

/* Strain energy (axial + bending) of every element at x (time t) into out[ne]. */
static void element_energies(const Model *m, const double *x, double t, double *out)
{
    double e[BLOCK * N_DOF], energy[BLOCK * 2];
    if (m->frames) {
        frames_at(m->frames, m->profiles, t);
    }
    for (int64_t first = 0; first < m->ne; first += BLOCK) {
        const int64_t count = min64(BLOCK, m->ne - first);
        gather(m, first, count, x, e);
        if (m->frames) {
            frames_turn(m->frames, first, count, e);
        }
        element_energy(count, e, m->length + first, m->youngs_modulus + first, m->area + first,
                       m->second_moment + first, m->extra + first * m->extras, energy);
        for (int64_t b = 0; b < count; ++b) {
            out[first + b] = energy[2 * b] + energy[2 * b + 1];
        }
    }
}

#include "stepper_machines.h"

/* Reduced applied force at t: gravity (if asked) plus the point forces times their profiles. */
static void applied_force(const Stepper *s, double t, int with_gravity, double *out)
{
    const Model *m = s->model;
    for (int64_t i = 0; i < s->n; ++i) {
        out[i] = with_gravity ? m->gravity[i] : 0.0;
    }
    for (int64_t k = 0; k < m->loads; ++k) {
        const double factor = profile_at(m->profiles, k, t);
        const double *vector = m->load_vectors + k * s->n;
        for (int64_t i = 0; i < s->n; ++i) {
            out[i] = out[i] + factor * vector[i];
        }
    }
    if (m->frames) { /* the applied vectors' slope pairs at the rotated nodes */
        frames_applied(m->frames, m->profiles, m->loads, t, with_gravity ? 1.0 : 0.0, out);
    }
}

/* f(x, t) = elastic - applied; with a matrix, df/dx is added to it. */
static void force(Stepper *s, const double *x, double t, double *f, double *matrix)
{
    Model *m = s->model;
    s->stats[STAT_FORCE_EVALUATIONS] += 1.0;
    if (matrix) {
        s->stats[STAT_JACOBIAN_EVALUATIONS] += 1.0;
    }
    elastic_force(s, x, t, m->elastic, matrix);
    applied_force(s, t, 1, m->applied);
    for (int64_t i = 0; i < s->n; ++i) {
        f[i] = m->elastic[i] - m->applied[i];
    }
    if (m->machines) {
        machines_configuration(s, x, t, 1, f, matrix);
    }
}

/* One element's discrete gradient (Gonzalez 1996, the element mass as metric): with d = e1 - e0,
 * wd = M d, c = (E1 - E0 - g_mid . d) / (d . M d) (0 where d = 0), ge = g_mid + c wd, and, with
 * block, its Jacobian in e1: H_mid / 2 + c M + wd dc^T (AncfProblem.energy_residual). */
static void discrete_gradient(const double *mass, const double *d, const double *g_mid,
                              const double *h_mid, const double *g1, double energy_change,
                              double *wd, double *ge, double *block)
{
    double metric = 0.0, projected = 0.0;
    for (int64_t i = 0; i < N_DOF; ++i) {
        double sum = 0.0;
        for (int64_t j = 0; j < N_DOF; ++j) {
            sum += mass[i * N_DOF + j] * d[j];
        }
        wd[i] = sum;
    }
    for (int64_t i = 0; i < N_DOF; ++i) {
        metric += d[i] * wd[i];
        projected += g_mid[i] * d[i];
    }
    const int moving = metric > 0.0;
    const double c = moving ? (energy_change - projected) / metric : 0.0;
    for (int64_t i = 0; i < N_DOF; ++i) {
        ge[i] = g_mid[i] + c * wd[i];
    }
    if (!block) {
        return;
    }
    double dc[N_DOF];
    for (int64_t i = 0; i < N_DOF; ++i) {
        double hd = 0.0;
        for (int64_t j = 0; j < N_DOF; ++j) {
            hd += h_mid[i * N_DOF + j] * d[j];
        }
        dc[i] = moving ? (g1[i] - g_mid[i] - 0.5 * hd - 2.0 * c * wd[i]) / metric : 0.0;
    }
    for (int64_t i = 0; i < N_DOF; ++i) {
        for (int64_t j = 0; j < N_DOF; ++j) {
            block[i * N_DOF + j] =
                0.5 * h_mid[i * N_DOF + j] + c * mass[i * N_DOF + j] + wd[i] * dc[j];
        }
    }
}

#include "stepper_frames_model.h"

/* ------------------------------------------------------------------------------------------ */
/* the problem interface */

/* r = M a + f(q, t) (+ the machines' F(q, v, a)); with coefficients (c_a, c_v, c_q),
 * matrix = c_a M + c_q K (+ the machines' blocks). */
static void model_residual(Stepper *s, const double *q, const double *v, const double *a,
                           double t, const double *coefficients, double *r, double *matrix)
{
    Frames *fr = s->model->frames;
    if (coefficients && fr) {
        frames_scaled_mass(s, t, coefficients[0], matrix);
    } else if (coefficients) {
        scaled_mass(s, coefficients[0], matrix);
    }
    force(s, q, t, s->f, coefficients ? matrix : NULL);
    if (fr) {
        frames_mass_times(s, t, a, s->mv);
    } else {
        model_mass_times(s, a, s->mv);
    }
    for (int64_t i = 0; i < s->n; ++i) {
        r[i] = s->mv[i] + s->f[i];
    }
    if (fr) { /* the inertia of the turning frames */
        frames_force(s, q, v, t, coefficients, r, coefficients ? matrix : NULL);
    }
    if (s->model->machines) {
        machines_dynamic(s, q, v, a, t, coefficients, 1.0, r, coefficients ? matrix : NULL);
    }
}

/* out = -M^-1 f(q, t), with the mass matrix factored (or inverted) at creation. */
static void model_acceleration(Stepper *s, const double *q, const double *v, double t,
                               double *out)
{
    const Model *m = s->model;
    double *f = m->mass_inverse ? s->f : out; /* f beside out for the product with M^-1 */
    force(s, q, t, f, NULL);
    if (m->machines) { /* F(q, v, 0), and M + M_b(q) with bodies */
        machines_dynamic(s, q, v, m->machines->zero, t, NULL, 1.0, f, NULL);
    }
    if (m->frames) { /* the frames' inertia, and the mass at t */
        frames_force(s, q, v, t, NULL, f, NULL);
        frames_mass(s, t);
    }
    if (m->machines && m->machines->bodies > 0) {
        const Machines *ms = m->machines;
        if (machines_factor_mass(s, q, t) != 0) {
            for (int64_t i = 0; i < s->n; ++i) {
                out[i] = NAN; /* a singular mass matrix: the callers see a non-finite state */
            }
            return;
        }
        band_solve(&s->band, ms->total_lu, ms->total_pivots, ms->total_upper, out);
    } else if (m->frames) {
        Frames *fr = m->frames;
        if (frames_mass_lu(s, t) != 0) {
            for (int64_t i = 0; i < s->n; ++i) {
                out[i] = NAN;
            }
            return;
        }
        band_solve(&s->band, fr->mass_lu, fr->mass_pivots, fr->mass_upper, out);
    } else if (m->mass_inverse) {
        minus_dense_times(s->n, m->mass_inverse, f, out);
        return;
    } else {
        band_solve(&s->band, m->mass_lu, m->mass_pivots, m->mass_upper, out);
    }
    for (int64_t i = 0; i < s->n; ++i) {
        out[i] = -out[i];
    }
}

/* The energy-conserving step equations with the element-wise discrete gradient
 * (AncfProblem.energy_residual):
 *   r = 2 [ (2/h^2) M (q1 - q0 - h v0) + g - Q_applied(t + h/2) ],
 *   g_e = grad U(m) + c W d,  c = (U(e1) - U(e0) - grad U(m).d) / (d.W d),  W = M_e,
 *   dg_e/de1 = H(m)/2 + c W + W d (x) (grad U(e1) - grad U(m) - H(m) d/2 - 2 c W d) / (d.W d).
 * energy1 holds the element energies at q1 (those of the last iterate). */
static void model_energy_residual(Stepper *s, const double *q0, const double *v0,
                                  const double *q1, double t, double h, double *r,
                                  double *matrix)
{
    Model *m = s->model;
    if (m->frames) {
        frames_energy_residual(s, q0, v0, q1, t, h, r, matrix);
        return;
    }
    const int64_t n = s->n;
    double e0[BLOCK * N_DOF], e1[BLOCK * N_DOF], mid[BLOCK * N_DOF];
    double g_mid[BLOCK * N_DOF], g1[BLOCK * N_DOF], h_mid[BLOCK * N_DOF * N_DOF];
    double energy[BLOCK * 2];
    s->stats[STAT_FORCE_EVALUATIONS] += 1.0;
    if (matrix) {
        s->stats[STAT_JACOBIAN_EVALUATIONS] += 1.0;
        scaled_mass(s, 4.0 / (h * h), matrix);
    }
    double *g = s->f;
    memset(g, 0, (size_t)n * sizeof(double));
    for (int64_t first = 0; first < m->ne; first += BLOCK) {
        const int64_t count = min64(BLOCK, m->ne - first);
        gather(m, first, count, q0, e0);
        gather(m, first, count, q1, e1);
        for (int64_t k = 0; k < count * N_DOF; ++k) {
            mid[k] = 0.5 * (e0[k] + e1[k]);
        }
        const double *length = m->length + first, *youngs = m->youngs_modulus + first;
        const double *area = m->area + first, *inertia = m->second_moment + first;
        const double *extra = m->extra + first * m->extras;
        element_force(count, mid, length, youngs, area, inertia, extra, g_mid,
                      matrix ? h_mid : NULL);
        element_force(count, e1, length, youngs, area, inertia, extra, g1, NULL);
        element_energy(count, e1, length, youngs, area, inertia, extra, energy);
        for (int64_t b = 0; b < count; ++b) {
            const int64_t k = first + b;
            const double *mass = m->element_mass + k * N_DOF * N_DOF;
            const double *gm = g_mid + b * N_DOF, *hm = h_mid + b * N_DOF * N_DOF;
            double d[N_DOF], wd[N_DOF], ge[N_DOF], block[N_DOF * N_DOF];
            m->energy1[k] = energy[2 * b] + energy[2 * b + 1];
            for (int64_t i = 0; i < N_DOF; ++i) {
                d[i] = e1[b * N_DOF + i] - e0[b * N_DOF + i];
            }
            discrete_gradient(mass, d, gm, hm, g1 + b * N_DOF, m->energy1[k] - m->energy0[k], wd,
                              ge, matrix ? block : NULL);
            scatter(s, m->map + k * N_DOF, ge, matrix ? block : NULL, 2.0, g, matrix);
        }
    }
    if (m->machines) { /* the machines at the midpoint (MachineProblem.energy_residual) */
        Machines *ms = m->machines;
        for (int64_t i = 0; i < n; ++i) {
            ms->q_mid[i] = 0.5 * (q0[i] + q1[i]);
            ms->v_mid[i] = (q1[i] - q0[i]) / h;
            ms->a_mid[i] = (2.0 / (h * h)) * (q1[i] - q0[i] - h * v0[i]);
        }
        const double coefficients[3] = {4.0 / (h * h), 2.0 / h, 1.0};
        machines_configuration(s, ms->q_mid, t + 0.5 * h, 1, g, matrix);
        machines_dynamic(s, ms->q_mid, ms->v_mid, ms->a_mid, t + 0.5 * h,
                         matrix ? coefficients : NULL, 1.0, g, matrix);
    }
    applied_force(s, t + 0.5 * h, 1, m->applied);
    for (int64_t i = 0; i < n; ++i) {
        g[i] = g[i] - m->applied[i];
        s->x[i] = (q1[i] - q0[i]) - h * v0[i];
    }
    model_mass_times(s, s->x, s->mv);
    for (int64_t i = 0; i < n; ++i) {
        r[i] = 2.0 * ((2.0 / (h * h)) * s->mv[i] + g[i]);
    }
}

/* The element energies of the accepted state (s->q, committed) start the next step: those in
 * energy1 were taken at the last residual, before Newton's last increment (as in
 * EnergyConserving.accept). */
static void model_accept_energy(Stepper *s)
{
    element_energies(s->model, s->q, s->model->t_energy1, s->model->energy0);
}

/* Kinetic energy, potential (elastic + gravity) and elastic energy of (q, v). The gravity
 * potential -G . q differs from the Python loop's by a constant, which no test of the monitor
 * sees (it compares energies with their start). With driven clamps the monitor does not watch
 * the energy (the drive does work), and the kinetic energy here leaves out the frames. */
static void model_energies(Stepper *s, const double *q, const double *v, double t,
                           double *kinetic, double *potential, double *elastic)
{
    Model *m = s->model;
    model_mass_times(s, v, s->mv);
    *kinetic = 0.5 * dot(v, s->mv, s->n);
    element_energies(m, q, t, m->energy_scratch);
    double strain = 0.0;
    for (int64_t k = 0; k < m->ne; ++k) {
        strain += m->energy_scratch[k];
    }
    *elastic = strain;
    *potential = strain - dot(m->gravity, q, s->n);
    if (m->machines && m->machines->bodies > 0) {
        double body_kinetic, body_gravity;
        machines_energies(s, q, v, t, &body_kinetic, &body_gravity);
        *kinetic += body_kinetic;
        *potential += body_gravity;
    }
}

/* Work of the point forces over a step (trapezoidal rule), as the Python loop sums it. */
static double model_applied_work(Stepper *s, const double *q0, double t0, const double *q1,
                                 double t1)
{
    Model *m = s->model;
    const double machines = m->machines ? machines_work(s, q0, t0, q1, t1) : 0.0;
    if (m->loads == 0) {
        return machines;
    }
    frames_gather_start(m);
    applied_force(s, t0, 0, m->power0);
    double sum = frames_work_gap(m, q0, t0, q1, t1, t0);
    frames_gather_start(m);
    applied_force(s, t1, 0, m->power1);
    sum += frames_work_gap(m, q0, t0, q1, t1, t1);
    for (int64_t i = 0; i < s->n; ++i) {
        sum += (m->power0[i] + m->power1[i]) * (q1[i] - q0[i]);
    }
    return 0.5 * sum + machines;
}

/* Work of the damping forces over a step (0 without damping). */
static double model_dissipated_work(Stepper *s, const double *q0, const double *v0,
                                    const double *q1, const double *v1, double t0, double t1)
{
    return s->model->machines ? machines_dissipated(s, q0, v0, q1, v1, t0, t1) : 0.0;
}

/* REASON_NONE, or why (q, v) is unphysical: NaN/inf, or a stretch |r'| above the limit at an
 * element end (stats fail_element, fail_end, fail_value). */
static int model_check(Stepper *s, const double *q, const double *v, double t)
{
    (void)t;
    const Model *m = s->model;
    if (!all_finite(q, s->n) || !all_finite(v, s->n)) {
        return REASON_NOT_FINITE_STATE;
    }
    double e[N_DOF], largest = -1.0;
    int64_t where = 0, end = 0;
    for (int64_t k = 0; k < m->ne; ++k) {
        gather(m, k, 1, q, e);
        for (int64_t side = 0; side < 2; ++side) {
            const double stretch = hypot(e[4 * side + 2], e[4 * side + 3]);
            if (stretch > largest) {
                largest = stretch;
                where = k;
                end = side;
            }
        }
    }
    if (largest > s->p[PARAM_STRETCH_LIMIT]) {
        s->stats[STAT_FAIL_ELEMENT] = (double)where;
        s->stats[STAT_FAIL_END] = (double)end;
        s->stats[STAT_FAIL_VALUE] = largest;
        return REASON_STRETCH;
    }
    return REASON_NONE;
}

/* ------------------------------------------------------------------------------------------ */
/* life cycle */

static void model_destroy(Model *m)
{
    if (!m) {
        return;
    }
    double *vectors[] = {m->offset,  m->length,   m->youngs_modulus, m->area,
                         m->second_moment, m->extra, m->element_mass, m->mass, m->mass_lu,
                         m->mass_inverse,
                         m->gravity, m->load_vectors, m->profiles, m->energy0,
                         m->energy1, m->energy_scratch, m->elastic, m->applied,
                         m->power0, m->power1};
    for (size_t k = 0; k < sizeof vectors / sizeof vectors[0]; ++k) {
        free(vectors[k]);
    }
    free(m->map);
    free(m->mass_pivots);
    machines_destroy(m->machines);
    frames_destroy(m->frames);
    free(m);
}

static double *copy_of(const double *source, int64_t count)
{
    double *out = calloc((size_t)max64(count, 1), sizeof(double));
    if (out && source && count > 0) {
        memcpy(out, source, (size_t)count * sizeof(double));
    }
    return out;
}

/* The model of the create() arrays; NULL when out of memory. *singular: the mass matrix. */
static Model *model_create(const Stepper *s, const int64_t *config, const double *params,
                           const int64_t *map, const double *offset, const double *length,
                           const double *youngs_modulus, const double *area,
                           const double *second_moment, const double *extra,
                           const double *element_mass, const double *applied,
                           const double *profiles, const int64_t *kernels,
                           const double *machine_data, const double *frames, int *singular)
{
    const int64_t ne = config[CONFIG_ELEMENTS], loads = config[CONFIG_LOADS];
    const int64_t extras = config[CONFIG_EXTRAS];
    const int64_t n = s->n, blocks = ne * N_DOF, band = s->band.ldab * n;
    Model *m = calloc(1, sizeof(Model));
    if (!m) {
        return NULL;
    }
    m->ne = ne;
    m->loads = loads;
    m->map = calloc((size_t)max64(blocks, 1), sizeof(int64_t));
    m->mass_pivots = calloc((size_t)max64(n, 1), sizeof(int64_t));
    m->offset = copy_of(offset, blocks);
    m->length = copy_of(length, ne);
    m->youngs_modulus = copy_of(youngs_modulus, ne);
    m->area = copy_of(area, ne);
    m->second_moment = copy_of(second_moment, ne);
    m->extras = extras;
    m->extra = copy_of(extra, ne * extras);
    m->element_mass = copy_of(element_mass, ne * N_DOF * N_DOF);
    m->mass = copy_of(NULL, band);
    m->mass_lu = copy_of(NULL, band);
    m->gravity = copy_of(applied, n);
    m->load_vectors = copy_of(applied + n, loads * n);
    m->profiles = copy_of(profiles, config[CONFIG_PROFILE_VALUES]);
    m->energy0 = copy_of(NULL, ne);
    m->energy1 = copy_of(NULL, ne);
    m->energy_scratch = copy_of(NULL, ne);
    m->elastic = copy_of(NULL, n);
    m->applied = copy_of(NULL, n);
    m->power0 = copy_of(NULL, n);
    m->power1 = copy_of(NULL, n);
    if (!m->map || !m->mass_pivots || !m->offset || !m->length || !m->youngs_modulus ||
        !m->area || !m->second_moment || !m->extra || !m->element_mass || !m->mass ||
        !m->mass_lu || !m->gravity || !m->load_vectors || !m->profiles || !m->energy0 ||
        !m->energy1 ||
        !m->energy_scratch ||
        !m->elastic || !m->applied || !m->power0 || !m->power1) {
        model_destroy(m);
        return NULL;
    }
    memcpy(m->map, map, (size_t)blocks * sizeof(int64_t));
    if (config[CONFIG_FRAMES] > 0) {
        m->frames = frames_create(s, config[CONFIG_FRAMES], ne, loads, frames);
        if (!m->frames) {
            model_destroy(m);
            return NULL;
        }
    }
    if (config[CONFIG_MACHINES]) {
        m->machines = machines_create(s, config, params, kernels, machine_data);
        if (!m->machines) {
            model_destroy(m);
            return NULL;
        }
    }
    /* the reduced mass matrix, summed in element order as the Python assembly does */
    for (int64_t k = 0; k < ne; ++k) {
        const int64_t *rows = m->map + k * N_DOF;
        for (int64_t d = 0; d < N_DOF; ++d) {
            for (int64_t c = 0; c < N_DOF; ++c) {
                if (rows[d] >= 0 && rows[c] >= 0) {
                    m->mass[band_slot(&s->band, rows[d], rows[c])] +=
                        element_mass[(k * N_DOF + d) * N_DOF + c];
                }
            }
        }
    }
    memcpy(m->mass_lu, m->mass, (size_t)band * sizeof(double));
    *singular = band_factor(&s->band, m->mass_lu, m->mass_pivots, &m->mass_upper) != 0;
    /* RK4's stages on a small model: one product with M^-1 instead of the LU's two triangular
     * solves, whose chain of dependent rows bounds their speed (the mass turns with driven
     * clamps, and bodies add to it: those keep their LU) */
    const int bodies = m->machines && m->machines->bodies > 0;
    if (config[CONFIG_DENSE_MASS] && !*singular && !m->frames && !bodies) {
        m->mass_inverse = copy_of(NULL, n * n);
        if (!m->mass_inverse) {
            model_destroy(m);
            return NULL;
        }
        band_inverse(&s->band, m->mass_lu, m->mass_pivots, m->mass_upper, m->mass_inverse);
    }
    return m;
}

/* The element energies at the start state q0 (for the energy-conserving scheme). */
static void model_start_energy(Stepper *s, const double *q0)
{
    s->model->t_energy1 = s->stats[STAT_T]; /* t0: the start's time, set before */
    element_energies(s->model, q0, s->stats[STAT_T], s->model->energy0);
}

#endif /* ANCF_STEPPER_MODEL_H */
