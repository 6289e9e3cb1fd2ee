/* The floating-frame beam as the C stepper's model: the problem interface of stepper_state.h.
 *
 * It mirrors FloatingFrameProblem (ancf_runtime/floating_frame/problem.py) operation by
 * operation: the free coordinates of x = [theta, q_1..q_n] (all of them for a pinned root, the
 * modes for a clamp whose angle theta(t) is prescribed), the acceleration form
 * r = a - A(x, x', t) with the iteration matrix c_a I - c_v dA/dx' - c_q dA/dx (dense, in the
 * band layout with kl = ku = n - 1), and the energy-conserving step in momenta with the exact
 * Jacobian of its discrete gradient (see problem.py for the equations).
 *
 * Kernel interface: the including file (the generated stepper_floating_frame.c) defines the
 * modal_<k> and hamiltonian_<k> kernels of k = 1..FF_MAX_MODES modes, printed by codegen from
 * their KernelSpecs, and their tables FF_MODAL_KERNELS and FF_HAMILTONIAN_KERNELS (index: k).
 * Each is called for one row with the arguments of the typedefs below.
 *
 * create() arrays of the model (floating_frame_core.h):
 *   constants  the kernels' constant inputs in their order: root[2], beam_length, rigid[3],
 *              frequencies_squared[n], coupling[n], gravity_modes[n], tip_modes[n], spin[n n],
 *              gravity_stiffness[n n], foreshortening[n n]   (n: modes)
 *   model      [modes, root (0 pin, 1 clamp), profile (0 fixed, 1 constant, 2 spin-up),
 *               reference angle, angular velocity, ramp time, divergence limit, g_x, g_y]
 *   forces     [F_x, F_y, ramp time] of each tip force (config loads of them)
 *   metric     D of the discrete gradient (free coordinates)
 *   mass0      M of the free coordinates at the start (row-major): RK4's stability metric
 */
#ifndef ANCF_FLOATING_FRAME_MODEL_H
#define ANCF_FLOATING_FRAME_MODEL_H

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "band.h"
#include "stepper_layout.h"
#include "stepper_state.h"

#ifndef FF_MAX_MODES
#error "define FF_MAX_MODES and the kernel tables before including floating_frame_model.h"
#endif

#define FF_M (FF_MAX_MODES + 1) /* coordinates theta, q_1..q_n at most */
#define FF_CONSTANTS (6 + 4 * FF_MAX_MODES + 3 * FF_MAX_MODES * FF_MAX_MODES)
#define FF_PI 3.141592653589793 /* math.pi */

typedef void (*ff_modal_kernel)(const int64_t, const double *, const double *, const double *,
                                const double *, const double *, const double *, const double *,
                                const double *, const double *, const double *, const double *,
                                const double *, const double *, const double *, double *,
                                double *, double *, double *, double *, double *, double *);
typedef void (*ff_hamiltonian_kernel)(const int64_t, const double *, const double *,
                                      const double *, const double *, const double *,
                                      const double *, const double *, const double *,
                                      const double *, const double *, const double *,
                                      const double *, const double *, const double *, double *,
                                      double *, double *, double *, double *, double *);

static const ff_modal_kernel MODAL_KERNELS[FF_MAX_MODES + 1] = FF_MODAL_KERNELS;
static const ff_hamiltonian_kernel HAMILTONIAN_KERNELS[FF_MAX_MODES + 1] = FF_HAMILTONIAN_KERNELS;

/* H, the free momentum and rate at one state, and their derivatives in the free (x, x'). */
typedef struct {
    double energy;
    double momentum[FF_M], rate[FF_M], energy_x[FF_M], energy_v[FF_M];
    double momentum_x[FF_M * FF_M], momentum_v[FF_M * FF_M];
    double rate_x[FF_M * FF_M], rate_v[FF_M * FF_M];
} EnergyTerms;

struct Model {
    int64_t modes, m, first, forces; /* first: 0 (pin, theta free) or 1 (clamp, driven) */
    int profile;
    double angle, angular_velocity, ramp_time, limit;
    ff_modal_kernel modal;
    ff_hamiltonian_kernel hamiltonian;
    double *force_values, *ramps; /* forces x 2 at full value, their ramp times */
    double metric[FF_M], mass0[FF_M * FF_M];
    /* the kernel inputs of one row; constants points into the constant inputs */
    double state[FF_M], rate[FF_M], direction[2], loads[4], constants[FF_CONSTANTS];
    const double *root, *beam_length, *rigid, *frequencies_squared, *coupling, *gravity_modes;
    const double *tip_modes, *spin, *gravity_stiffness, *foreshortening;
    /* the kernel outputs */
    double mass[FF_M * FF_M], rhs[FF_M], acceleration[FF_M], momentum_rate[FF_M], energy[3];
    double tip[4], jacobian[2 * FF_M * 2 * FF_M];
    double total_energy[1], momentum[FF_M], rate_out[FF_M], energy_gradient[2 * FF_M];
    double momentum_jacobian[FF_M * 2 * FF_M], rate_jacobian[FF_M * 2 * FF_M];
    /* the energy-conserving step: its start, valid for (start_t, start_h) until an accept */
    int start_valid;
    double start_t, start_h, theta, omega, energy0;
    double shift0[FF_M], shift1[FF_M], momentum0[FF_M];
    EnergyTerms one, mid;
    double vf0[FF_M], vf1[FF_M], v_mid[FF_M], q_mid[FF_M], dx[FF_M], dp[FF_M];
    double weighted[FF_M], dp1[FF_M * FF_M], drate[FF_M * FF_M], zero[FF_M];
};

/* ------------------------------------------------------------------------------------------ */
/* time functions: the drive of a clamp and the tip force */

/* (theta, theta', theta'') of the root at t; theta is absolute (reference + rotation). */
static void drive(const Model *m, double t, double *theta, double *rate, double *acceleration)
{
    double angle = 0.0, w = 0.0, a = 0.0;
    if (m->profile != 0) {
        const double speed = m->angular_velocity, period = m->ramp_time;
        if (m->profile == 1 || t >= period) {
            const double offset = m->profile == 1 ? 0.0 : period / 2;
            angle = speed * (t - offset);
            w = speed;
        } else {
            const double c = 2 * FF_PI / period;
            angle = (speed / period) * (t * t / 2 + (cos(c * t) - 1) / pow(c, 2.0));
            w = (speed / period) * (t - sin(c * t) / c);
            a = (speed / period) * (1 - cos(c * t));
        }
    }
    *theta = m->profile != 0 ? m->angle + angle : m->angle;
    *rate = w;
    *acceleration = a;
}

/* The tip force at t into force[2]: each force at its ramp factor. */
static void tip_force(const Model *m, double t, double *force)
{
    force[0] = 0.0;
    force[1] = 0.0;
    for (int64_t k = 0; k < m->forces; ++k) {
        const double ramp = m->ramps[k];
        const double factor = ramp <= 0.0 ? 1.0 : fmin(fmax(t / ramp, 0.0), 1.0);
        force[0] = force[0] + factor * m->force_values[2 * k];
        force[1] = force[1] + factor * m->force_values[2 * k + 1];
    }
}

/* ------------------------------------------------------------------------------------------ */
/* kernel calls */

/* The full state of the free (q, v) at t into the kernel inputs; returns theta''. */
static double full_state(Model *m, double t, const double *q, const double *v, int64_t n)
{
    double acceleration = 0.0;
    if (m->first) {
        drive(m, t, &m->state[0], &m->rate[0], &acceleration);
    }
    for (int64_t i = 0; i < n; ++i) {
        m->state[m->first + i] = q[i];
        m->rate[m->first + i] = v[i];
    }
    return acceleration;
}

/* Direction and tip force of the kernel inputs at t (the state is set). */
static void kernel_inputs(Model *m, double t)
{
    m->direction[0] = cos(m->state[0]);
    m->direction[1] = sin(m->state[0]);
    tip_force(m, t, m->loads + 2);
}

static void call_modal(Model *m, double t, int jacobian)
{
    kernel_inputs(m, t);
    m->modal(1, m->state, m->rate, m->direction, m->root, m->loads, m->beam_length, m->rigid,
             m->frequencies_squared, m->coupling, m->gravity_modes, m->tip_modes, m->spin,
             m->gravity_stiffness, m->foreshortening, m->mass, m->rhs, m->acceleration,
             m->momentum_rate, m->energy, m->tip, jacobian ? m->jacobian : NULL);
}

static void call_hamiltonian(Model *m, double t, int derivatives)
{
    kernel_inputs(m, t);
    m->hamiltonian(1, m->state, m->rate, m->direction, m->root, m->loads, m->beam_length,
                   m->rigid, m->frequencies_squared, m->coupling, m->gravity_modes, m->tip_modes,
                   m->spin, m->gravity_stiffness, m->foreshortening, m->total_energy,
                   m->momentum, m->rate_out, derivatives ? m->energy_gradient : NULL,
                   derivatives ? m->momentum_jacobian : NULL,
                   derivatives ? m->rate_jacobian : NULL);
}

/* The free accelerations at (q, v, t) into out; with jacobian, the kernel's Jacobian is left in
 * m->jacobian: block `first` (pin: d acceleration, clamp: d rhs), rows and columns `first` on. */
static void free_acceleration(Stepper *s, const double *q, const double *v, double t,
                              int jacobian, double *out)
{
    Model *m = s->model;
    s->stats[STAT_FORCE_EVALUATIONS] += 1.0;
    if (jacobian) {
        s->stats[STAT_JACOBIAN_EVALUATIONS] += 1.0;
    }
    const double angular_acceleration = full_state(m, t, q, v, s->n);
    call_modal(m, t, jacobian);
    for (int64_t i = 0; i < s->n; ++i) {
        out[i] = m->first ? m->rhs[1 + i] - m->coupling[i] * angular_acceleration
                          : m->acceleration[i];
    }
}

/* dA/dx (velocity 0) or dA/dx' (velocity 1) of free row i and column j, from m->jacobian. */
static double acceleration_jacobian(const Model *m, int64_t i, int64_t j, int velocity)
{
    const int64_t width = 2 * m->m, row = m->first * m->m + m->first + i;
    return m->jacobian[row * width + velocity * m->m + m->first + j];
}

/* ------------------------------------------------------------------------------------------ */
/* the problem interface */

/* y = M(x(0)) x of the free coordinates: the metric of RK4's stability estimate. */
static void model_mass_times(const Stepper *s, const double *x, double *y)
{
    const Model *m = s->model;
    for (int64_t i = 0; i < s->n; ++i) {
        double sum = 0.0;
        for (int64_t j = 0; j < s->n; ++j) {
            sum += m->mass0[i * s->n + j] * x[j];
        }
        y[i] = sum;
    }
}

/* r = a - A(q, v, t); with coefficients (c_a, c_v, c_q), matrix = c_a I - c_v dA/dv - c_q dA/dq. */
static void model_residual(Stepper *s, const double *q, const double *v, const double *a,
                           double t, const double *coefficients, double *r, double *matrix)
{
    const int64_t n = s->n;
    free_acceleration(s, q, v, t, coefficients != NULL, s->f);
    for (int64_t i = 0; i < n; ++i) {
        r[i] = a[i] - s->f[i];
    }
    if (!coefficients) {
        return;
    }
    for (int64_t i = 0; i < n; ++i) {
        for (int64_t j = 0; j < n; ++j) {
            matrix[band_slot(&s->band, i, j)] =
                coefficients[0] * (i == j ? 1.0 : 0.0) -
                coefficients[1] * acceleration_jacobian(s->model, i, j, 1) -
                coefficients[2] * acceleration_jacobian(s->model, i, j, 0);
        }
    }
}

static void model_acceleration(Stepper *s, const double *q, const double *v, double t,
                               double *out)
{
    free_acceleration(s, q, v, t, 0, out);
}

/* ------------------------------------------------------------------------------------------ */
/* the energy-conserving step in momenta (FloatingFrameProblem.energy_residual) */

/* H = E (pin) or E - w p_theta (frozen drive), p and R of the free (q, v) at t_mid. */
static void energy_terms(Stepper *s, double t_mid, const double *q, const double *v,
                         int derivatives, EnergyTerms *out)
{
    Model *m = s->model;
    const int64_t n = s->n, first = m->first, width = 2 * m->m;
    if (first) {
        m->state[0] = m->theta;
        m->rate[0] = m->omega;
    }
    for (int64_t i = 0; i < n; ++i) {
        m->state[first + i] = q[i];
        m->rate[first + i] = v[i];
    }
    call_hamiltonian(m, t_mid, derivatives);
    out->energy = first ? m->total_energy[0] - m->omega * m->momentum[0] : m->total_energy[0];
    for (int64_t i = 0; i < n; ++i) {
        out->momentum[i] = m->momentum[first + i];
        out->rate[i] = m->rate_out[first + i];
    }
    if (!derivatives) {
        return;
    }
    for (int64_t j = 0; j < n; ++j) {
        const int64_t cx = first + j, cv = m->m + first + j;
        out->energy_x[j] = m->energy_gradient[cx];
        out->energy_v[j] = m->energy_gradient[cv];
        if (first) {
            out->energy_x[j] = out->energy_x[j] - m->omega * m->momentum_jacobian[cx];
            out->energy_v[j] = out->energy_v[j] - m->omega * m->momentum_jacobian[cv];
        }
        for (int64_t i = 0; i < n; ++i) {
            const int64_t row = (first + i) * width;
            out->momentum_x[i * n + j] = m->momentum_jacobian[row + cx];
            out->momentum_v[i * n + j] = m->momentum_jacobian[row + cv];
            out->rate_x[i * n + j] = m->rate_jacobian[row + cx];
            out->rate_v[i * n + j] = m->rate_jacobian[row + cv];
        }
    }
}

/* The frozen drive and H, p at the start of the step t -> t + h (once per step). */
static void step_start(Stepper *s, const double *q0, const double *v0, double t, double h)
{
    Model *m = s->model;
    if (m->start_valid && m->start_t == t && m->start_h == h) {
        return;
    }
    const double t_mid = t + 0.5 * h;
    m->theta = m->omega = 0.0;
    for (int64_t i = 0; i < s->n; ++i) {
        m->shift0[i] = m->shift1[i] = 0.0;
    }
    if (m->first) {
        double rate, rate0, rate1, unused;
        drive(m, t_mid, &m->theta, &rate, &unused);
        drive(m, t, &unused, &rate0, &unused);
        drive(m, t + h, &unused, &rate1, &unused);
        m->omega = 0.5 * (rate0 + rate1);
        for (int64_t i = 0; i < s->n; ++i) {
            m->shift0[i] = m->coupling[i] * (rate0 - m->omega);
            m->shift1[i] = m->coupling[i] * (rate1 - m->omega);
        }
    }
    for (int64_t i = 0; i < s->n; ++i) {
        m->vf0[i] = v0[i] + m->shift0[i];
    }
    energy_terms(s, t_mid, q0, m->vf0, 0, &m->one);
    m->energy0 = m->one.energy;
    copy_vector(m->momentum0, m->one.momentum, s->n);
    m->start_valid = 1;
    m->start_t = t;
    m->start_h = h;
}

/*   r = 2 [ (p1 - p0)/h + c D dx - R(xbar, vbar) ],  v1 = 2 (q1 - q0)/h - v0,
 *   c = (H1 - H0 + R.dx - vbar.(p1 - p0)) / (dx.D dx),
 * and its exact derivative in q1 (problem.py). */
static void model_energy_residual(Stepper *s, const double *q0, const double *v0,
                                  const double *q1, double t, double h, double *r,
                                  double *matrix)
{
    Model *m = s->model;
    const int64_t n = s->n;
    s->stats[STAT_FORCE_EVALUATIONS] += 1.0;
    if (matrix) {
        s->stats[STAT_JACOBIAN_EVALUATIONS] += 1.0;
    }
    const double t_mid = t + 0.5 * h;
    step_start(s, q0, v0, t, h);
    for (int64_t i = 0; i < n; ++i) {
        const double v1 = 2.0 * (q1[i] - q0[i]) / h - v0[i];
        m->vf0[i] = v0[i] + m->shift0[i];
        m->vf1[i] = v1 + m->shift1[i];
        m->v_mid[i] = 0.5 * (m->vf0[i] + m->vf1[i]);
        m->q_mid[i] = 0.5 * (q0[i] + q1[i]);
    }
    energy_terms(s, t_mid, q1, m->vf1, matrix != NULL, &m->one);
    energy_terms(s, t_mid, m->q_mid, m->v_mid, matrix != NULL, &m->mid);
    for (int64_t i = 0; i < n; ++i) {
        m->dx[i] = q1[i] - q0[i];
        m->dp[i] = m->one.momentum[i] - m->momentum0[i];
        m->weighted[i] = m->metric[i] * m->dx[i];
    }
    const double norm = dot(m->dx, m->weighted, n);
    const int moving = norm > 0.0;
    const double mismatch = (m->one.energy - m->energy0) + dot(m->mid.rate, m->dx, n) -
                            dot(m->v_mid, m->dp, n);
    const double c = moving ? mismatch / norm : 0.0;
    for (int64_t i = 0; i < n; ++i) {
        r[i] = 2.0 * (m->dp[i] / h + (c * m->weighted[i] - m->mid.rate[i]));
    }
    if (!matrix) {
        return;
    }
    const double two_h = 2.0 / h, one_h = 1.0 / h;
    for (int64_t k = 0; k < n * n; ++k) {
        m->dp1[k] = m->one.momentum_x[k] + two_h * m->one.momentum_v[k];
        m->drate[k] = 0.5 * m->mid.rate_x[k] + one_h * m->mid.rate_v[k];
    }
    double dc[FF_M];
    for (int64_t j = 0; j < n; ++j) {
        const double denergy = m->one.energy_x[j] + two_h * m->one.energy_v[j];
        double rate_dx = 0.0, momentum_v = 0.0;
        for (int64_t i = 0; i < n; ++i) {
            rate_dx += m->drate[i * n + j] * m->dx[i];
            momentum_v += m->dp1[i * n + j] * m->v_mid[i];
        }
        const double dmismatch = denergy + m->mid.rate[j] + rate_dx - m->dp[j] / h - momentum_v;
        dc[j] = moving ? (dmismatch - 2.0 * c * m->weighted[j]) / norm : 0.0;
    }
    for (int64_t i = 0; i < n; ++i) {
        for (int64_t j = 0; j < n; ++j) {
            const double dg = m->weighted[i] * dc[j] + c * (i == j ? m->metric[i] : 0.0) -
                              m->drate[i * n + j];
            matrix[band_slot(&s->band, i, j)] = 2.0 * (m->dp1[i * n + j] / h + dg);
        }
    }
}

/* The start of the first step, and every accepted step, end the cached step start. */
static void model_start_energy(Stepper *s, const double *q0)
{
    (void)q0;
    s->model->start_valid = 0;
}

static void model_accept_energy(Stepper *s)
{
    s->model->start_valid = 0;
}

/* ------------------------------------------------------------------------------------------ */
/* what the divergence monitor watches */

static void model_energies(Stepper *s, const double *q, const double *v, double t,
                           double *kinetic, double *potential, double *elastic)
{
    Model *m = s->model;
    full_state(m, t, q, v, s->n);
    call_modal(m, t, 0);
    *kinetic = m->energy[0];
    *elastic = m->energy[1];
    *potential = m->energy[1] + m->energy[2];
}

/* The tip position [x, y] of the free q at t into tip[2]. */
static void tip_position(Stepper *s, const double *q, double t, double *tip)
{
    Model *m = s->model;
    full_state(m, t, q, m->zero, s->n);
    call_modal(m, t, 0);
    tip[0] = m->tip[0];
    tip[1] = m->tip[1];
}

/* Work of the tip forces over a step (trapezoidal rule). */
/* The beam has no damping: no dissipated work. */
static double model_dissipated_work(Stepper *s, const double *q0, const double *v0,
                                    const double *q1, const double *v1, double t0, double t1)
{
    (void)s;
    (void)q0;
    (void)v0;
    (void)q1;
    (void)v1;
    (void)t0;
    (void)t1;
    return 0.0;
}

static double model_applied_work(Stepper *s, const double *q0, double t0, const double *q1,
                                 double t1)
{
    Model *m = s->model;
    if (m->forces == 0) {
        return 0.0;
    }
    double tip0[2], tip1[2], force0[2], force1[2];
    tip_position(s, q0, t0, tip0);
    tip_position(s, q1, t1, tip1);
    tip_force(m, t0, force0);
    tip_force(m, t1, force1);
    return 0.5 * ((force0[0] + force1[0]) * (tip1[0] - tip0[0]) +
                  (force0[1] + force1[1]) * (tip1[1] - tip0[1]));
}

/* REASON_NONE, or why (q, v) is unphysical: NaN/inf, or a tip deflection beyond the
 * divergence limit (stats fail_value: the deflection, fail_rate: the spin rate). */
static int model_check(Stepper *s, const double *q, const double *v, double t)
{
    Model *m = s->model;
    if (!all_finite(q, s->n) || !all_finite(v, s->n)) {
        return REASON_NOT_FINITE_STATE;
    }
    double theta, spin, acceleration;
    if (m->first) {
        drive(m, t, &theta, &spin, &acceleration);
    } else {
        spin = v[0];
    }
    double sum = 0.0;
    for (int64_t i = 0; i < m->modes; ++i) {
        sum += m->tip_modes[i] * q[i + 1 - m->first];
    }
    const double deflection = fabs(sum);
    if (deflection > m->limit * m->beam_length[0]) {
        s->stats[STAT_FAIL_VALUE] = deflection;
        s->stats[STAT_FAIL_RATE] = spin;
        return REASON_DEFLECTION;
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
    free(m->force_values);
    free(m->ramps);
    free(m);
}

/* The model of the create() arrays; NULL when out of memory. *invalid: the arrays do not
 * describe a model of 1..FF_MAX_MODES modes with n free coordinates. */
static Model *model_create(const Stepper *s, int64_t forces, const double *constants,
                           const double *model, const double *force_data, const double *metric,
                           const double *mass0, int *invalid)
{
    Model *m = calloc(1, sizeof(Model));
    if (!m) {
        return NULL;
    }
    const int64_t modes = (int64_t)model[0], n = s->n;
    m->modes = modes;
    m->m = modes + 1;
    m->first = model[1] != 0.0;
    m->forces = forces;
    m->force_values = calloc((size_t)max64(2 * forces, 1), sizeof(double));
    m->ramps = calloc((size_t)max64(forces, 1), sizeof(double));
    if (!m->force_values || !m->ramps) {
        model_destroy(m);
        return NULL;
    }
    *invalid = modes < 1 || modes > FF_MAX_MODES || n != m->m - m->first;
    if (*invalid) {
        return m;
    }
    m->profile = (int)model[2];
    m->angle = model[3];
    m->angular_velocity = model[4];
    m->ramp_time = model[5];
    m->limit = model[6];
    m->loads[0] = model[7];
    m->loads[1] = model[8];
    for (int64_t k = 0; k < forces; ++k) {
        m->force_values[2 * k] = force_data[3 * k];
        m->force_values[2 * k + 1] = force_data[3 * k + 1];
        m->ramps[k] = force_data[3 * k + 2];
    }
    m->modal = MODAL_KERNELS[modes];
    m->hamiltonian = HAMILTONIAN_KERNELS[modes];
    const int64_t count = 6 + 4 * modes + 3 * modes * modes;
    memcpy(m->constants, constants, (size_t)count * sizeof(double));
    const double *next = m->constants;
    m->root = next;
    m->beam_length = next + 2;
    m->rigid = next + 3;
    m->frequencies_squared = next + 6;
    m->coupling = m->frequencies_squared + modes;
    m->gravity_modes = m->coupling + modes;
    m->tip_modes = m->gravity_modes + modes;
    m->spin = m->tip_modes + modes;
    m->gravity_stiffness = m->spin + modes * modes;
    m->foreshortening = m->gravity_stiffness + modes * modes;
    copy_vector(m->metric, metric, n);
    copy_vector(m->mass0, mass0, n * n);
    return m;
}

#endif /* ANCF_FLOATING_FRAME_MODEL_H */
