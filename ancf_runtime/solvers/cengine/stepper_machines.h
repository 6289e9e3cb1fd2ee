/* Machines of the ANCF model in C: damping, bodies, follower and local distributed loads.
 *
 * It mirrors ancf_runtime/core/machines.py and solvers/dynamics/machines.py (MachineProblem)
 * operation by operation. Every force comes from a generated kernel, called through its
 * address (the kernels array of create(): the formulation's damping_force and the
 * element_machines kernels, compiled by the runtime's kernel loader); nothing here derives
 * math. The split is Python's:
 *   machines_configuration  follower and local distributed loads (times their profiles) and
 *                           the bodies' gravity: part of f(q, t)
 *   machines_dynamic        Kelvin-Voigt and mass-proportional damping and the bodies'
 *                           inertia: added to M a + f, with c_a, c_v, c_q blocks
 * Global distributed loads are constant vectors with profiles, among the point loads. Moment
 * loads and torque motors are concentrated moments (the common point_moment kernel, as
 * System.applied_force and core/motors.py call it) in the configuration forces; a servo's
 * spring is there too, its damper with the dynamic forces (core/motors.py).
 *
 * machine_data holds, in order: the axial and the bending retardation time of every element
 * (2 ne), then FOLLOWER_RECORD doubles per follower, LINE_RECORD per element under a local
 * distributed load, BODY_RECORD per body, MOMENT_RECORD per concentrated moment (the moment
 * loads, then the torque motors' moments) and
 * SERVO_RECORD per servo (the X-macros of stepper_layout.h).
 *
 * Driven clamps: on an element of a rotated node every machine takes the full state
 * (machine_state) and gives back T^T f and T^T B T (machine_deposit, servo_term), at the time
 * of its forces (t, or t + h/2 in the energy-conserving step), as MachineProblem does; the
 * mass-proportional damping is then alpha M V element by element, V = T D v + T' q_t; and the
 * works are F . (Q1 - Q0) and F . V in full coordinates (frames_work_gap, frames_power_gap).
 * The energies and works are in stepper_machines_work.h, included after the forces.
 * The matrices are the Python loop's, T^T (c_a M_b + c_v C + c_q K) T: like it, they leave out
 * what the frames' terms T' q_t and 2 T' v_t + T'' q_t of V and A add to the derivatives.
 */
#ifndef ANCF_STEPPER_MACHINES_H
#define ANCF_STEPPER_MACHINES_H

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "band.h"
#include "profiles.h"
#include "stepper_layout.h"
#include "stepper_state.h"

/* The generated kernels' prototypes (ABI 1: n, then the argument arrays in order). */
typedef void (*damping_kernel)(int64_t n, const double *e, const double *ed, const double *length,
                               const double *youngs_modulus, const double *area,
                               const double *second_moment, const double *axial_time,
                               const double *bending_time, double *force,
                               double *velocity_jacobian, double *jacobian);
typedef void (*follower_kernel)(int64_t n, const double *e, const double *position,
                                const double *length, const double *force_t,
                                const double *force_n, double *force, double *jacobian);
typedef void (*line_kernel)(int64_t n, const double *e, const double *length,
                            const double *load_t, const double *load_n, double *force,
                            double *jacobian);
typedef void (*inertia_kernel)(int64_t n, const double *e, const double *ed, const double *edd,
                               const double *position, const double *length, const double *mass,
                               const double *inertia, const double *offset_t,
                               const double *offset_n, const double *mass_damping, double *force,
                               double *mass_matrix, double *velocity_jacobian, double *jacobian);
typedef void (*gravity_kernel)(int64_t n, const double *e, const double *position,
                               const double *length, const double *mass, const double *offset_t,
                               const double *offset_n, const double *gravity_x,
                               const double *gravity_y, double *force, double *jacobian);
typedef void (*energy_kernel)(int64_t n, const double *e, const double *ed, const double *position,
                              const double *length, const double *mass, const double *inertia,
                              const double *offset_t, const double *offset_n,
                              const double *gravity_x, const double *gravity_y, double *energy);

typedef void (*moment_kernel)(int64_t n, const double *e, const double *position,
                              const double *length, const double *moment, double *force,
                              double *jacobian);
typedef void (*servo_kernel)(int64_t n, const double *e_a, const double *ed_a,
                             const double *position_a, const double *length_a, const double *e_b,
                             const double *ed_b, const double *position_b, const double *length_b,
                             const double *stiffness, const double *damping, const double *angle,
                             const double *rate, double *force, double *state,
                             double *velocity_jacobian, double *jacobian);
typedef void (*servo_ground_kernel)(int64_t n, const double *e_b, const double *ed_b,
                                    const double *position_b, const double *length_b,
                                    const double *stiffness, const double *damping,
                                    const double *angle, const double *rate, double *force,
                                    double *state, double *velocity_jacobian, double *jacobian);

typedef struct Machines {
    int damped, rigid, midpoint_work, servo_dampers;
    int64_t followers, line_elements, bodies, moments, servos;
    moment_kernel moment;
    servo_kernel servo;
    servo_ground_kernel servo_ground;
    double *moment_data, *servo_data;     /* records */
    damping_kernel damping;
    follower_kernel follower;
    line_kernel line;
    inertia_kernel inertia;
    gravity_kernel gravity;
    energy_kernel energy;
    double mass_damping, gravity_x, gravity_y;
    double *axial_time, *bending_time;    /* ne each */
    double *follower_data, *line_data, *body_data; /* records */
    double *total_mass, *total_lu;        /* M + M_b(q) (band layout) and its LU */
    int64_t *total_pivots, total_upper;
    int total_valid;                      /* point masses only: factored once */
    double *q_mid, *v_mid, *a_mid, *zero, *work; /* scratch vectors of n */
} Machines;

/* ------------------------------------------------------------------------------------------ */
/* element rates and the records */

/* Element velocities (or accelerations) of elements first .. first + count - 1: the map
 * only, the constant part P b has no rate. */
static void gather_rates(const Model *m, int64_t first, int64_t count, const double *x,
                         double *out)
{
    for (int64_t b = 0; b < count; ++b) {
        for (int64_t d = 0; d < N_DOF; ++d) {
            const int64_t row = m->map[(first + b) * N_DOF + d];
            out[b * N_DOF + d] = row >= 0 ? x[row] : 0.0;
        }
    }
}

/* vector[rows] += weight * values; matrix as scatter() does (scale times block). */
static void scatter_weighted(const Stepper *s, const int64_t *rows, double weight,
                             double *values, const double *block, double scale, double *vector,
                             double *matrix)
{
    for (int64_t d = 0; d < N_DOF; ++d) {
        values[d] *= weight;
    }
    scatter(s, rows, values, block, scale, vector, matrix);
}

/* The full state of one element for its machines at t (e, and ed, edd unless NULL, from the
 * reduced x, v, a; v, a NULL: zero rates): gathered, then turned with the drives on an element
 * of a driven clamp's node (frames_full_state). */
static void machine_state(const Model *m, int64_t element, double t, const double *x,
                          const double *v, const double *a, double *e, double *ed, double *edd)
{
    gather(m, element, 1, x, e);
    if (ed) {
        gather_rates(m, element, 1, v ? v : m->machines->zero, ed);
    }
    if (edd) {
        gather_rates(m, element, 1, a ? a : m->machines->zero, edd);
    }
    if (m->frames) {
        frames_at(m->frames, m->profiles, t);
        frames_full_state(m->frames, element, e, ed, edd);
    }
}

/* vector += weight x an element's force (full coordinates) and matrix += scale x its block,
 * turned back into the drives' frames on an element of a driven clamp's node (T^T f, T^T B T,
 * at the frames' time of machine_state). */
static void machine_deposit(const Stepper *s, int64_t element, double weight, double *force,
                            double *block, double scale, double *vector, double *matrix)
{
    Frames *fr = s->model->frames;
    if (fr) {
        frames_collect(fr, &element, 1, weight, force);
        frames_project(fr, element, force, matrix ? block : NULL);
    }
    scatter_weighted(s, s->model->map + element * N_DOF, weight, force, block, scale, vector,
                     matrix);
}

/* ------------------------------------------------------------------------------------------ */
/* servos: a spring on the angle error, a damper on its rate (core/motors.py) */

/* Adds a servo's part to vector (weight x its force) and, with a matrix, c_v dF/dv + c_q dF/dq
 * over the rows of its one or two elements. spring: the spring (stiffness, no rate), else the
 * damper (damping, the profile's rate). */
static void servo_term(const Stepper *s, const double *record, const double *x, const double *v,
                       double t, int spring, double weight, double c_v, double c_q, double *vector,
                       double *matrix)
{
    const Model *m = s->model;
    const Machines *ms = m->machines;
    enum { PAIR = 2 * N_DOF };
    const int64_t element_a = (int64_t)record[SERVO_ELEMENT_A];
    const int64_t element_b = (int64_t)record[SERVO_ELEMENT_B];
    const int64_t profile = (int64_t)record[SERVO_PROFILE];
    const double stiffness = spring ? record[SERVO_STIFFNESS] : 0.0;
    const double damping = spring ? 0.0 : record[SERVO_DAMPING];
    const double angle = record[SERVO_REFERENCE] + profile_at(m->profiles, profile, t);
    const double rate = spring ? 0.0 : profile_rate_at(m->profiles, profile, t);
    double e[PAIR], ed[PAIR], force[PAIR], state[2], velocity[PAIR * PAIR], jacobian[PAIR * PAIR];
    const int pair = element_a >= 0;
    const int64_t size = pair ? PAIR : N_DOF;
    const int64_t *rows[2] = {m->map + (pair ? element_a : element_b) * N_DOF,
                              m->map + element_b * N_DOF};
    if (pair) {
        machine_state(m, element_a, t, x, v, NULL, e, ed, NULL);
        machine_state(m, element_b, t, x, v, NULL, e + N_DOF, ed + N_DOF, NULL);
        ms->servo(1, e, ed, record + SERVO_POSITION_A, m->length + element_a, e + N_DOF,
                  ed + N_DOF, record + SERVO_POSITION_B, m->length + element_b, &stiffness,
                  &damping, &angle, &rate, force, state, matrix ? velocity : NULL,
                  matrix ? jacobian : NULL);
    } else {
        machine_state(m, element_b, t, x, v, NULL, e, ed, NULL);
        ms->servo_ground(1, e, ed, record + SERVO_POSITION_B, m->length + element_b, &stiffness,
                         &damping, &angle, &rate, force, state, matrix ? velocity : NULL,
                         matrix ? jacobian : NULL);
    }
    const int64_t parts = pair ? 2 : 1;
    if (m->frames) { /* a servo on an element of a driven clamp's node */
        const int64_t elements[2] = {pair ? element_a : element_b, element_b};
        frames_collect(m->frames, elements, parts, weight, force);
        if (matrix) {
            for (int64_t k = 0; k < size * size; ++k) {
                velocity[k] = c_v * velocity[k] + c_q * jacobian[k];
            }
        }
        frames_project_parts(m->frames, elements, parts, force, matrix ? velocity : NULL);
    }
    for (int64_t p = 0; p < parts; ++p) {
        for (int64_t d = 0; d < N_DOF; ++d) {
            const int64_t row = rows[p][d];
            if (row >= 0) {
                vector[row] += weight * force[p * N_DOF + d];
            }
        }
    }
    if (!matrix) {
        return;
    }
    for (int64_t p = 0; p < parts; ++p) {
        for (int64_t d = 0; d < N_DOF; ++d) {
            const int64_t row = rows[p][d];
            if (row < 0) {
                continue;
            }
            for (int64_t r = 0; r < parts; ++r) {
                for (int64_t c = 0; c < N_DOF; ++c) {
                    const int64_t col = rows[r][c];
                    if (col >= 0) {
                        const int64_t k = (p * N_DOF + d) * size + r * N_DOF + c;
                        matrix[band_slot(&s->band, row, col)] +=
                            weight * (m->frames ? velocity[k]
                                                : c_v * velocity[k] + c_q * jacobian[k]);
                    }
                }
            }
        }
    }
}

/* ------------------------------------------------------------------------------------------ */
/* the configuration forces: follower and local distributed loads, body gravity, torque
 * motors and servo springs */

static void machines_body_gravity(Stepper *s, const double *x, double t, double *f,
                                  double *matrix);

/* Adds to f the loads' contribution (minus their generalized forces) at x, t; with a matrix,
 * minus their Jacobians. with_gravity: the bodies' gravity too. */
static void machines_configuration(Stepper *s, const double *x, double t, int with_gravity,
                                   double *f, double *matrix)
{
    const Model *m = s->model;
    const Machines *ms = m->machines;
    double e[N_DOF], force[N_DOF], jacobian[N_DOF * N_DOF];
    for (int64_t k = 0; k < ms->followers; ++k) {
        const double *record = ms->follower_data + k * FOLLOWER_RECORD;
        const int64_t element = (int64_t)record[FOLLOWER_ELEMENT];
        const double factor = profile_at(m->profiles, (int64_t)record[FOLLOWER_PROFILE], t);
        const double ft = factor * record[FOLLOWER_FORCE_T], fn = factor * record[FOLLOWER_FORCE_N];
        machine_state(m, element, t, x, NULL, NULL, e, NULL, NULL);
        ms->follower(1, e, record + FOLLOWER_POSITION, m->length + element, &ft, &fn, force,
                     matrix ? jacobian : NULL);
        machine_deposit(s, element, -1.0, force, jacobian, -1.0, f, matrix);
    }
    for (int64_t k = 0; k < ms->line_elements; ++k) {
        const double *record = ms->line_data + k * LINE_RECORD;
        const int64_t element = (int64_t)record[LINE_ELEMENT];
        const double factor = profile_at(m->profiles, (int64_t)record[LINE_PROFILE], t);
        const double qt = factor * record[LINE_LOAD_T], qn = factor * record[LINE_LOAD_N];
        machine_state(m, element, t, x, NULL, NULL, e, NULL, NULL);
        ms->line(1, e, m->length + element, &qt, &qn, force, matrix ? jacobian : NULL);
        machine_deposit(s, element, -1.0, force, jacobian, -1.0, f, matrix);
    }
    if (with_gravity && (ms->gravity_x != 0.0 || ms->gravity_y != 0.0)) {
        machines_body_gravity(s, x, t, f, matrix);
    }
    for (int64_t k = 0; k < ms->moments; ++k) { /* moment loads, torque motors: minus them */
        const double *record = ms->moment_data + k * MOMENT_RECORD;
        const int64_t element = (int64_t)record[MOMENT_ELEMENT];
        const double moment =
            record[MOMENT_SCALE] * profile_at(m->profiles, (int64_t)record[MOMENT_PROFILE], t);
        machine_state(m, element, t, x, NULL, NULL, e, NULL, NULL);
        ms->moment(1, e, record + MOMENT_POSITION, m->length + element, &moment, force,
                   matrix ? jacobian : NULL);
        machine_deposit(s, element, -1.0, force, jacobian, -1.0, f, matrix);
    }
    for (int64_t k = 0; k < ms->servos; ++k) {
        servo_term(s, ms->servo_data + k * SERVO_RECORD, x, NULL, t, 1, 1.0, 0.0, 1.0, f, matrix);
    }
}

/* Adds to f minus the bodies' gravity forces at x, t; with a matrix, minus their Jacobians. */
static void machines_body_gravity(Stepper *s, const double *x, double t, double *f,
                                  double *matrix)
{
    const Model *m = s->model;
    const Machines *ms = m->machines;
    double e[N_DOF], force[N_DOF], jacobian[N_DOF * N_DOF];
    for (int64_t k = 0; k < ms->bodies; ++k) {
        const double *record = ms->body_data + k * BODY_RECORD;
        const int64_t element = (int64_t)record[BODY_ELEMENT];
        machine_state(m, element, t, x, NULL, NULL, e, NULL, NULL);
        ms->gravity(1, e, record + BODY_POSITION, m->length + element, record + BODY_MASS,
                    record + BODY_OFFSET_T, record + BODY_OFFSET_N, &ms->gravity_x,
                    &ms->gravity_y, force, matrix ? jacobian : NULL);
        machine_deposit(s, element, -1.0, force, jacobian, -1.0, f, matrix);
    }
}

/* ------------------------------------------------------------------------------------------ */
/* the dynamic forces: damping and the bodies' inertia */

/* matrix += c M (the beams' mass, band rows). */
static void add_scaled_mass(const Stepper *s, double c, double *matrix)
{
    for (int64_t j = 0; j < s->n; ++j) {
        const double *mass = s->model->mass + j * s->band.ldab;
        double *out = matrix + j * s->band.ldab;
        for (int64_t i = s->band.kl; i < s->band.ldab; ++i) {
            out[i] += c * mass[i];
        }
    }
}

/* r += weight F(x, v, a, t); with coefficients (c_a, c_v, c_q), matrix += their blocks.
 * a NULL: no inertia of the bodies, only their mass damping (the damping's work). */
static void machines_dynamic(Stepper *s, const double *x, const double *v, const double *a,
                             double t, const double *coefficients, double weight, double *r,
                             double *matrix)
{
    const Model *m = s->model;
    const Machines *ms = m->machines;
    const double c_a = coefficients ? coefficients[0] : 0.0;
    const double c_v = coefficients ? coefficients[1] : 0.0;
    const double c_q = coefficients ? coefficients[2] : 0.0;
    double *block_matrix = coefficients ? matrix : NULL;
    Frames *fr = m->frames;
    if (fr) {
        frames_at(fr, m->profiles, t);
    }
    if (ms->damped) {
        double e[BLOCK * N_DOF], ed[BLOCK * N_DOF], force[BLOCK * N_DOF];
        double damping[BLOCK * N_DOF * N_DOF], stiffness[BLOCK * N_DOF * N_DOF];
        for (int64_t first = 0; first < m->ne; first += BLOCK) {
            const int64_t count = min64(BLOCK, m->ne - first);
            gather(m, first, count, x, e);
            gather_rates(m, first, count, v, ed);
            for (int64_t b = 0; fr && b < count; ++b) {
                frames_full_state(fr, first + b, e + b * N_DOF, ed + b * N_DOF, NULL);
            }
            ms->damping(count, e, ed, m->length + first, m->youngs_modulus + first,
                        m->area + first, m->second_moment + first, ms->axial_time + first,
                        ms->bending_time + first, force, block_matrix ? damping : NULL,
                        block_matrix ? stiffness : NULL);
            for (int64_t b = 0; b < count; ++b) {
                double block[N_DOF * N_DOF];
                if (block_matrix) {
                    for (int64_t i = 0; i < N_DOF * N_DOF; ++i) {
                        block[i] = c_v * damping[b * N_DOF * N_DOF + i] +
                                   c_q * stiffness[b * N_DOF * N_DOF + i];
                    }
                }
                machine_deposit(s, first + b, weight, force + b * N_DOF, block, 1.0, r,
                                block_matrix);
            }
        }
    }
    if (ms->servo_dampers) {
        for (int64_t k = 0; k < ms->servos; ++k) {
            servo_term(s, ms->servo_data + k * SERVO_RECORD, x, v, t, 0, weight, c_v, c_q, r,
                       block_matrix);
        }
    }
    if (ms->mass_damping > 0.0 && fr) { /* alpha M V, V = T D v + T' q_t, element by element */
        for (int64_t k = 0; k < m->ne; ++k) {
            const double *mass = m->element_mass + k * N_DOF * N_DOF;
            double e[N_DOF], ed[N_DOF], force[N_DOF], block[N_DOF * N_DOF];
            machine_state(m, k, t, x, v, NULL, e, ed, NULL);
            for (int64_t i = 0; i < N_DOF; ++i) {
                double sum = 0.0;
                for (int64_t j = 0; j < N_DOF; ++j) {
                    sum += mass[i * N_DOF + j] * ed[j];
                }
                force[i] = ms->mass_damping * sum;
            }
            if (block_matrix) {
                for (int64_t i = 0; i < N_DOF * N_DOF; ++i) {
                    block[i] = c_v * ms->mass_damping * mass[i];
                }
            }
            machine_deposit(s, k, weight, force, block, 1.0, r, block_matrix);
        }
    } else if (ms->mass_damping > 0.0) {
        model_mass_times(s, v, ms->work);
        for (int64_t i = 0; i < s->n; ++i) {
            r[i] += weight * ms->mass_damping * ms->work[i];
        }
        if (block_matrix) {
            add_scaled_mass(s, c_v * ms->mass_damping, block_matrix);
        }
    }
    for (int64_t k = 0; k < ms->bodies; ++k) {
        const double *record = ms->body_data + k * BODY_RECORD;
        const int64_t element = (int64_t)record[BODY_ELEMENT];
        double e[N_DOF], ed[N_DOF], edd[N_DOF], force[N_DOF], block[N_DOF * N_DOF];
        double mass[N_DOF * N_DOF], damping[N_DOF * N_DOF], stiffness[N_DOF * N_DOF];
        machine_state(m, element, t, x, v, a, e, ed, a ? edd : NULL);
        if (!a) {
            memset(edd, 0, sizeof edd);
        }
        const int want = block_matrix != NULL || a == NULL;
        ms->inertia(1, e, ed, edd, record + BODY_POSITION, m->length + element,
                    record + BODY_MASS, record + BODY_INERTIA, record + BODY_OFFSET_T,
                    record + BODY_OFFSET_N, &ms->mass_damping, force, want ? mass : NULL,
                    block_matrix ? damping : NULL, block_matrix ? stiffness : NULL);
        if (a == NULL) { /* the mass damping alpha M_b v alone */
            for (int64_t i = 0; i < N_DOF; ++i) {
                double sum = 0.0;
                for (int64_t j = 0; j < N_DOF; ++j) {
                    sum += mass[i * N_DOF + j] * ed[j];
                }
                force[i] = ms->mass_damping * sum;
            }
        }
        if (block_matrix) {
            for (int64_t i = 0; i < N_DOF * N_DOF; ++i) {
                block[i] = c_a * mass[i] + c_v * damping[i] + c_q * stiffness[i];
            }
        }
        machine_deposit(s, element, weight, force, block, 1.0, r, block_matrix);
    }
}

/* The LU of M + M_b(x) at t into total_lu (kept for point masses, whose M_b is constant,
 * without driven clamps; with them the beams' mass at t, frames_mass, is assembled first). */
static int machines_factor_mass(Stepper *s, const double *x, double t)
{
    const Model *m = s->model;
    Machines *ms = m->machines;
    if (ms->total_valid && !ms->rigid && !m->frames) {
        return 0;
    }
    const int64_t band = s->band.ldab * s->n; /* the beams' mass: at t with driven clamps */
    memcpy(ms->total_mass, m->frames ? m->frames->mass : m->mass, (size_t)band * sizeof(double));
    for (int64_t k = 0; k < ms->bodies; ++k) {
        const double *record = ms->body_data + k * BODY_RECORD;
        const int64_t element = (int64_t)record[BODY_ELEMENT];
        double e[N_DOF], force[N_DOF], mass[N_DOF * N_DOF], zero[N_DOF] = {0.0};
        machine_state(m, element, t, x, NULL, NULL, e, NULL, NULL);
        const double no_damping = 0.0;
        ms->inertia(1, e, zero, zero, record + BODY_POSITION, m->length + element,
                    record + BODY_MASS, record + BODY_INERTIA, record + BODY_OFFSET_T,
                    record + BODY_OFFSET_N, &no_damping, force, mass, NULL, NULL);
        if (m->frames) {
            frames_project(m->frames, element, NULL, mass);
        }
        const int64_t *rows = m->map + element * N_DOF;
        for (int64_t d = 0; d < N_DOF; ++d) {
            for (int64_t c = 0; c < N_DOF; ++c) {
                if (rows[d] >= 0 && rows[c] >= 0) {
                    ms->total_mass[band_slot(&s->band, rows[d], rows[c])] += mass[d * N_DOF + c];
                }
            }
        }
    }
    memcpy(ms->total_lu, ms->total_mass, (size_t)band * sizeof(double));
    s->stats[STAT_FACTORIZATIONS] += 1.0;
    ms->total_valid = band_factor(&s->band, ms->total_lu, ms->total_pivots, &ms->total_upper) == 0;
    return ms->total_valid ? 0 : 1;
}

#include "stepper_machines_work.h" /* energies and works */

/* ------------------------------------------------------------------------------------------ */
/* life cycle */

static void machines_destroy(Machines *ms)
{
    if (!ms) {
        return;
    }
    double *vectors[] = {ms->axial_time, ms->bending_time, ms->follower_data, ms->line_data,
                         ms->body_data, ms->moment_data, ms->servo_data, ms->total_mass, ms->total_lu, ms->q_mid, ms->v_mid,
                         ms->a_mid, ms->zero, ms->work};
    for (size_t k = 0; k < sizeof vectors / sizeof vectors[0]; ++k) {
        free(vectors[k]);
    }
    free(ms->total_pivots);
    free(ms);
}

static double *machines_copy(const double *source, int64_t count)
{
    double *out = calloc((size_t)(count > 0 ? count : 1), sizeof(double));
    if (out && source && count > 0) {
        memcpy(out, source, (size_t)count * sizeof(double));
    }
    return out;
}

/* The machines of the create() arrays (config, params, kernel addresses, machine_data);
 * NULL when out of memory. */
static Machines *machines_create(const Stepper *s, const int64_t *config, const double *params,
                                 const int64_t *kernels, const double *data)
{
    Machines *ms = calloc(1, sizeof(Machines));
    if (!ms) {
        return NULL;
    }
    const int64_t ne = config[CONFIG_ELEMENTS], n = s->n, band = s->band.ldab * n;
    ms->damped = config[CONFIG_DAMPED] != 0;
    ms->rigid = config[CONFIG_RIGID] != 0;
    ms->midpoint_work = config[CONFIG_MIDPOINT_WORK] != 0;
    ms->followers = config[CONFIG_FOLLOWERS];
    ms->line_elements = config[CONFIG_LINE_ELEMENTS];
    ms->bodies = config[CONFIG_BODIES];
    ms->moments = config[CONFIG_MOMENTS];
    ms->servos = config[CONFIG_SERVOS];
    ms->mass_damping = params[PARAM_MASS_DAMPING];
    ms->gravity_x = params[PARAM_GRAVITY_X];
    ms->gravity_y = params[PARAM_GRAVITY_Y];
    ms->damping = (damping_kernel)(intptr_t)kernels[KERNEL_DAMPING_FORCE];
    ms->follower = (follower_kernel)(intptr_t)kernels[KERNEL_FOLLOWER_FORCE];
    ms->line = (line_kernel)(intptr_t)kernels[KERNEL_DISTRIBUTED_LOCAL_FORCE];
    ms->inertia = (inertia_kernel)(intptr_t)kernels[KERNEL_BODY_INERTIA];
    ms->gravity = (gravity_kernel)(intptr_t)kernels[KERNEL_BODY_GRAVITY];
    ms->energy = (energy_kernel)(intptr_t)kernels[KERNEL_BODY_ENERGY];
    ms->moment = (moment_kernel)(intptr_t)kernels[KERNEL_POINT_MOMENT];
    ms->servo = (servo_kernel)(intptr_t)kernels[KERNEL_SERVO];
    ms->servo_ground = (servo_ground_kernel)(intptr_t)kernels[KERNEL_SERVO_GROUND];
    const double *follower = data + 2 * ne;
    const double *line = follower + ms->followers * FOLLOWER_RECORD;
    const double *body = line + ms->line_elements * LINE_RECORD;
    const double *moment = body + ms->bodies * BODY_RECORD;
    const double *servo = moment + ms->moments * MOMENT_RECORD;
    ms->axial_time = machines_copy(data, ne);
    ms->bending_time = machines_copy(data + ne, ne);
    ms->follower_data = machines_copy(follower, ms->followers * FOLLOWER_RECORD);
    ms->line_data = machines_copy(line, ms->line_elements * LINE_RECORD);
    ms->body_data = machines_copy(body, ms->bodies * BODY_RECORD);
    ms->moment_data = machines_copy(moment, ms->moments * MOMENT_RECORD);
    ms->servo_data = machines_copy(servo, ms->servos * SERVO_RECORD);
    for (int64_t k = 0; ms->servo_data && k < ms->servos; ++k) {
        ms->servo_dampers |= ms->servo_data[k * SERVO_RECORD + SERVO_DAMPING] > 0.0;
    }
    ms->total_mass = machines_copy(NULL, band);
    ms->total_lu = machines_copy(NULL, band);
    ms->total_pivots = calloc((size_t)(n > 0 ? n : 1), sizeof(int64_t));
    double **vectors[] = {&ms->q_mid, &ms->v_mid, &ms->a_mid, &ms->zero, &ms->work};
    int missing = !ms->axial_time || !ms->bending_time || !ms->follower_data ||
                  !ms->line_data || !ms->body_data || !ms->moment_data || !ms->servo_data ||
                  !ms->total_mass || !ms->total_lu ||
                  !ms->total_pivots;
    for (size_t k = 0; k < sizeof vectors / sizeof vectors[0]; ++k) {
        *vectors[k] = machines_copy(NULL, n);
        missing |= !*vectors[k];
    }
    if (missing) {
        machines_destroy(ms);
        return NULL;
    }
    return ms;
}

#endif /* ANCF_STEPPER_MACHINES_H */
