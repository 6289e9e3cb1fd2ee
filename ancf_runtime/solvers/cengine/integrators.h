/* Newton and the time integrators of the C stepper, one attempted step each.
 *
 * They mirror ancf_runtime/solvers/dynamics/{stepper,implicit,explicit}.py operation by
 * operation: generalized-alpha (Arnold & Bruls 2007) and the energy-conserving midpoint rule
 * solved by Newton (full or modified), and classical RK4 with its stability guard. An attempt
 * writes the candidate state (q_c, v_c, a_c, xdd_c) and returns 1 when it converged, 0 when
 * not (stats reason says why), and -1 for an RK4 first step above its stability limit (the run
 * fails at once). With error control stats error holds the local error estimate against the
 * tolerance; accept() commits the candidate.
 */
#ifndef ANCF_INTEGRATORS_H
#define ANCF_INTEGRATORS_H

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "band.h"
#include "stepper_layout.h"
#include "stepper_state.h"

static int reject(Stepper *s, int reason, int64_t detail)
{
    s->stats[STAT_REASON] = (double)reason;
    s->stats[STAT_DETAIL] = (double)detail;
    return 0;
}

/* ------------------------------------------------------------------------------------------ */
/* Newton on q1 (stepper.Newton) */

/* A fresh iteration's error left within Newton's error target (error control), per
 * coordinate against error_scale: the increment after a first fresh iteration, rate^2 / (1 -
 * rate) times it after a fresh one before (previous_fresh >= 0; quadratic convergence), rate /
 * (1 - rate) once an increment of the solve was above contraction x the one before (quadratic
 * 0), against a target that shrinks
 * as (h / time_step)^2 (stepper.Newton._within_error_target); 0 without a target. */
static int within_error_target(const Stepper *s, const double *increment, double size,
                               double previous_fresh, double h, int quadratic)
{
    const double target = s->p[PARAM_NEWTON_ERROR];
    if (target <= 0.0) {
        return 0;
    }
    double left = 1.0;
    if (previous_fresh >= 0.0) {
        const double rate = previous_fresh > 0.0 ? size / previous_fresh : INFINITY;
        const double power = quadratic ? rate * rate : rate;
        left = rate < 1.0 ? power / (1.0 - rate) : INFINITY;
    }
    double largest = 0.0;
    for (int64_t i = 0; i < s->n; ++i) {
        largest = fmax(largest, fabs(increment[i]) / s->error_scale[i]);
    }
    const double ratio = h / s->p[PARAM_TIME_STEP]; /* the target shrinks as (h / h_max)^2 */
    return left * largest <= target * (ratio * ratio);
}

typedef void (*equations_fn)(Stepper *s, const double *q1, double t, double h, double *r,
                             double *matrix);

static int newton_iterate(Stepper *s, equations_fn equations, double t, double h, double *q1,
                          int reuse, int *kept)
{
    const int64_t n = s->n;
    double previous = -1.0;       /* none yet */
    double previous_fresh = -1.0; /* the last increment if it was fresh; none yet */
    int contracting = 1; /* every increment so far at most contraction x the one before */
    *kept = 0;
    /* the contraction carried from the steps before, more cautious at every step that does
     * not measure it again (Hairer's eta^0.8: it grows towards 1 as the factorization ages) */
    if (s->newton_eta >= 0.0) {
        s->newton_eta = pow(fmax(s->newton_eta, DBL_EPSILON), 0.8);
    }
    const double carried = s->newton_eta;
    for (int64_t iteration = 0; iteration < s->max_iterations; ++iteration) {
        /* a step that differs in its last bits (the engines split sample intervals in their
         * own round-off) keeps the factorization */
        const int refactor = !reuse || !s->lu_valid ||
                             fabs(s->lu_h - h) > s->p[PARAM_SAME_STEP] * h;
        const int fresh = refactor;
        *kept |= !fresh;
        equations(s, q1, t, h, s->r, refactor ? s->assembly : NULL);
        if (!all_finite(s->r, n)) {
            return reject(s, REASON_RESIDUAL_NOT_FINITE, 0);
        }
        if (refactor) {
            int64_t upper;
            const int64_t info = band_factor(&s->band, s->assembly, s->assembly_pivots, &upper);
            if (info) {
                s->lu_valid = 0;
                return reject(s, REASON_SINGULAR_MATRIX, info);
            }
            double *matrix = s->lu;
            int64_t *pivots = s->pivots;
            s->lu = s->assembly;
            s->pivots = s->assembly_pivots;
            s->assembly = matrix;
            s->assembly_pivots = pivots;
            s->lu_upper = upper;
            s->lu_valid = 1;
            s->lu_h = h;
            s->newton_eta = -1.0; /* a new factorization: its rate is unknown */
            s->stats[STAT_FACTORIZATIONS] += 1.0;
        }
        band_solve(&s->band, s->lu, s->pivots, s->lu_upper, s->r);
        s->stats[STAT_NEWTON_ITERATIONS] += 1.0;
        for (int64_t i = 0; i < n; ++i) {
            s->r[i] = -s->r[i]; /* the increment */
        }
        const double size = max_abs(s->r, n);
        double eta = -1.0; /* a kept factorization's error left per unit increment */
        if (fresh) {
        } else if (previous > 0.0) { /* the rate of the kept factorization (Python: truthy) */
            const double rate = size / previous;
            if (rate > s->p[PARAM_CONTRACTION]) {
                s->lu_valid = 0; /* slow contraction: refactor at the next iteration */
            }
            eta = rate < 1.0 ? rate / (1.0 - rate) : INFINITY;
            s->newton_eta = eta;
        } else {
            eta = carried;
        }
        const int quadratic = contracting; /* the iterations before converged fast */
        if (previous >= 0.0 && size > s->p[PARAM_CONTRACTION] * previous) {
            contracting = 0; /* slow or growing: still far from the solution */
        }
        previous = size;
        for (int64_t i = 0; i < n; ++i) {
            q1[i] = q1[i] + s->r[i];
        }
        if (!all_finite(q1, n)) {
            return reject(s, REASON_ITERATE_NOT_FINITE, 0);
        }
        const double scale = fmax(1.0, max_abs(q1, n));
        if (reuse && size > s->p[PARAM_KEEP_BELOW] * scale) {
            s->lu_valid = 0; /* far from the solution: Newton's own steps converge faster */
        }
        if (fresh) {
            if (size <= s->p[PARAM_TOLERANCE] * scale ||
                within_error_target(s, s->r, size, previous_fresh, h, quadratic)) {
                return 1;
            }
            previous_fresh = size;
            continue;
        }
        previous_fresh = -1.0;
        const double target = s->p[PARAM_KEPT_TOLERANCE] * scale, left = eta * size;
        if (eta >= 0.0 && left <= target) {
            return 1;
        }
        if (eta >= 0.0 && s->lu_valid) { /* kept iterations still needed at this rate */
            const double rate = eta / (1.0 + eta);
            const double needed = isfinite(eta) && rate > 0.0 ? log(target / left) / log(rate)
                                                              : INFINITY;
            if (needed > s->p[PARAM_REFRESH_COST] ||
                needed > (double)(s->max_iterations - iteration - 1)) {
                s->lu_valid = 0; /* a fresh factorization is cheaper, or needed in time */
            }
        }
    }
    s->lu_valid = 0;
    return reject(s, REASON_NOT_CONVERGED, 0);
}

/* Newton from q1 (stepper.Newton.solve): a solve that fails with a kept factorization is
 * retried from the same start with fresh Jacobians. */
static int newton(Stepper *s, equations_fn equations, double t, double h, double *q1)
{
    int kept = 0;
    if (s->modified) {
        copy_vector(s->newton_start, q1, s->n);
    }
    const int solved = newton_iterate(s, equations, t, h, q1, s->modified, &kept);
    if (solved || !kept) {
        return solved;
    }
    copy_vector(q1, s->newton_start, s->n);
    return newton_iterate(s, equations, t, h, q1, 0, &kept);
}

/* ------------------------------------------------------------------------------------------ */
/* the local error (stepper.LocalError): |beta - 1/6| h^3 q''' with q''' from the step-mean
 * velocities of the last three steps */

static void error_start(Stepper *s, double t0, const double *v0, const double *a0)
{
    s->error_t[0] = t0;
    copy_vector(s->error_v[0], v0, s->n);
    copy_vector(s->error_a0, a0, s->n);
    s->error_points = 1;
}

/* stats error = max_i |e_i| / scale_i / tolerance of the candidate step t -> t + h. */
static void error_estimate(Stepper *s, double t, double h, const double *q0, const double *q1)
{
    const int64_t n = s->n;
    const double t_mid = t + 0.5 * h, coefficient = s->p[PARAM_ERROR_COEFFICIENT] * h * h * h;
    double largest = 0.0;
    for (int64_t i = 0; i < n; ++i) {
        const double mean = (q1[i] - q0[i]) / h;
        double second;
        if (s->error_points == 1) {
            const double span = t_mid - s->error_t[0];
            second = 2.0 * (mean - s->error_v[0][i] - s->error_a0[i] * span) / (span * span);
        } else {
            const double t_a = s->error_t[0], t_b = s->error_t[1];
            const double slope_ab = (s->error_v[1][i] - s->error_v[0][i]) / (t_b - t_a);
            const double slope_bc = (mean - s->error_v[1][i]) / (t_mid - t_b);
            second = 2.0 * (slope_bc - slope_ab) / (t_mid - t_a);
        }
        s->error_mean_c[i] = mean;
        const double ratio = fabs(coefficient * second) / s->error_scale[i];
        if (ratio > largest) {
            largest = ratio;
        }
    }
    s->error_t_c = t_mid;
    s->stats[STAT_ERROR] = largest / s->p[PARAM_ERROR_TOLERANCE];
}

static void error_accept(Stepper *s)
{
    if (s->error_points == 2) { /* keep the newest point, then add the candidate's */
        double *oldest = s->error_v[0];
        s->error_v[0] = s->error_v[1];
        s->error_v[1] = oldest;
        s->error_t[0] = s->error_t[1];
    }
    copy_vector(s->error_v[1], s->error_mean_c, s->n);
    s->error_t[1] = s->error_t_c;
    s->error_points = 2;
}

/* ------------------------------------------------------------------------------------------ */
/* generalized-alpha, equilibrium at t_{n+1} (implicit.GeneralizedAlpha) */

/* (a1, v1, xdd1) of a candidate q1 into (out_a, out_v, out_xdd). */
static void alpha_kinematics(const Stepper *s, const double *q1, double h, double *out_a,
                             double *out_v, double *out_xdd)
{
    const double am = s->p[PARAM_ALPHA_M], af = s->p[PARAM_ALPHA_F];
    const double beta = s->p[PARAM_BETA], gamma = s->p[PARAM_GAMMA];
    for (int64_t i = 0; i < s->n; ++i) {
        const double a1 =
            (q1[i] - s->q[i] - h * s->v[i] - h * h * (0.5 - beta) * s->a[i]) / (beta * h * h);
        out_a[i] = a1;
        out_v[i] = s->v[i] + h * ((1 - gamma) * s->a[i] + gamma * a1);
        out_xdd[i] = ((1 - am) * a1 + am * s->a[i] - af * s->xdd[i]) / (1 - af);
    }
}

static void alpha_equations(Stepper *s, const double *q1, double t, double h, double *r,
                            double *matrix)
{
    const double am = s->p[PARAM_ALPHA_M], af = s->p[PARAM_ALPHA_F];
    const double beta = s->p[PARAM_BETA], gamma = s->p[PARAM_GAMMA];
    const double coefficients[3] = {(1 - am) / ((1 - af) * beta * h * h), gamma / (beta * h),
                                    1.0};
    alpha_kinematics(s, q1, h, s->a_c, s->v_c, s->xdd_c);
    model_residual(s, q1, s->v_c, s->xdd_c, t + h, matrix ? coefficients : NULL, r, matrix);
}

static int alpha_attempt(Stepper *s, double t, double h)
{
    const double am = s->p[PARAM_ALPHA_M], af = s->p[PARAM_ALPHA_F], beta = s->p[PARAM_BETA];
    for (int64_t i = 0; i < s->n; ++i) { /* predictor: the acceleration stays xdd0 */
        const double a_pred = (af * s->xdd[i] - am * s->a[i] + (1 - af) * s->xdd[i]) / (1 - am);
        s->q_c[i] = s->q[i] + h * s->v[i] + h * h * ((0.5 - beta) * s->a[i] + beta * a_pred);
    }
    if (!newton(s, alpha_equations, t, h, s->q_c)) {
        return 0;
    }
    alpha_kinematics(s, s->q_c, h, s->a_c, s->v_c, s->xdd_c);
    if (!s->fixed) {
        error_estimate(s, t, h, s->q, s->q_c);
    }
    return 1;
}

/* ------------------------------------------------------------------------------------------ */
/* the energy-conserving midpoint rule (implicit.EnergyConserving) */

static void midpoint_equations(Stepper *s, const double *q1, double t, double h, double *r,
                               double *matrix)
{
    model_energy_residual(s, s->q, s->v, q1, t, h, r, matrix);
}

static int midpoint_attempt(Stepper *s, double t, double h)
{
    const int64_t n = s->n;
    for (int64_t i = 0; i < n; ++i) {
        s->q_c[i] = s->q[i] + h * s->v[i] + 0.5 * h * h * s->a[i];
    }
    if (!newton(s, midpoint_equations, t, h, s->q_c)) {
        return 0;
    }
    for (int64_t i = 0; i < n; ++i) {
        s->v_c[i] = 2.0 * (s->q_c[i] - s->q[i]) / h - s->v[i];
        s->a_c[i] = (s->v_c[i] - s->v[i]) / h;
    }
    if (!s->fixed) {
        error_estimate(s, t, h, s->q, s->q_c);
    }
    return 1;
}

/* ------------------------------------------------------------------------------------------ */
/* classical RK4 on (q, v) (explicit.RungeKutta4) */

/* omega_max at (q, t) by power iteration on M^-1 K from acceleration differences at fixed v,
 * warm started from s->mode; base = a(q, v, t). Updates the stability limit when it succeeds;
 * when it fails before any estimate, t_estimate is still set to t
 * (stability.StabilityGuard.estimate). The one power iteration of the C engine: the start
 * (rk4_start) and the periodic refreshes (rk4_attempt) run it. */
static void rk4_estimate(Stepper *s, const double *q, const double *v, double t,
                         const double *base, int64_t iterations)
{
    const int64_t n = s->n;
    const double eps = 1e-7 * s->p[PARAM_Q_SCALE];
    double *x = s->trial, *y = s->y, *point = s->z;
    double rayleigh = NAN;
    memcpy(x, s->mode, (size_t)n * sizeof(double));
    for (int64_t iteration = 0; iteration < iterations; ++iteration) {
        const double largest = max_abs(x, n);
        for (int64_t i = 0; i < n; ++i) {
            x[i] = x[i] / largest;
            point[i] = q[i] + eps * x[i];
        }
        model_acceleration(s, point, v, t, y);
        for (int64_t i = 0; i < n; ++i) {
            y[i] = -(y[i] - base[i]) / eps;
        }
        model_mass_times(s, y, s->mv);
        model_mass_times(s, x, s->r);
        rayleigh = dot(x, s->mv, n) / dot(x, s->r, n);
        if (!all_finite(y, n) || !isfinite(rayleigh)) {
            rayleigh = NAN;
            break;
        }
        memcpy(x, y, (size_t)n * sizeof(double));
    }
    if (isfinite(rayleigh) && rayleigh > 0) {
        memcpy(s->mode, x, (size_t)n * sizeof(double));
        s->stats[STAT_OMEGA_MAX] = sqrt(rayleigh);
        s->stats[STAT_T_ESTIMATE] = t;
        s->stats[STAT_STABLE_STEP] = s->p[PARAM_STABILITY] / s->stats[STAT_OMEGA_MAX];
    } else if (!isfinite(s->stats[STAT_T_ESTIMATE])) {
        s->stats[STAT_T_ESTIMATE] = t;
    }
}

/* The guard's start before the first step (explicit.RungeKutta4.initialize): start_iterations
 * power iterations at the initial state from the seeded vector in s->mode
 * (StabilityGuard.start), about a(q0, v0, t0). */
static void rk4_start(Stepper *s, double t0)
{
    model_acceleration(s, s->q, s->v, t0, s->k1);
    rk4_estimate(s, s->q, s->v, t0, s->k1, s->start_iterations);
}

static int rk4_attempt(Stepper *s, double t, double h)
{
    const int64_t n = s->n;
    double *stage = s->stage;
    if (h > s->stats[STAT_STABLE_STEP]) {
        reject(s, REASON_UNSTABLE_STEP, !s->started); /* detail 1: refused, no retry */
        return s->started ? 0 : -1;
    }
    model_acceleration(s, s->q, s->v, t, s->k1);
    if (s->refresh > 0 && ++s->since_estimate >= s->refresh) {
        s->since_estimate = 0;
        rk4_estimate(s, s->q, s->v, t, s->k1, s->refresh_iterations);
        if (h > s->stats[STAT_STABLE_STEP]) {
            return reject(s, REASON_UNSTABLE_STEP, 0);
        }
    }
    for (int64_t i = 0; i < n; ++i) {
        s->v2[i] = s->v[i] + 0.5 * h * s->k1[i];
        stage[i] = s->q[i] + 0.5 * h * s->v[i];
    }
    model_acceleration(s, stage, s->v2, t + 0.5 * h, s->k2);
    for (int64_t i = 0; i < n; ++i) {
        s->v3[i] = s->v[i] + 0.5 * h * s->k2[i];
        stage[i] = s->q[i] + 0.5 * h * s->v2[i];
    }
    model_acceleration(s, stage, s->v3, t + 0.5 * h, s->k3);
    for (int64_t i = 0; i < n; ++i) {
        s->v4[i] = s->v[i] + h * s->k3[i];
        stage[i] = s->q[i] + h * s->v3[i];
    }
    model_acceleration(s, stage, s->v4, t + h, s->k4);
    for (int64_t i = 0; i < n; ++i) {
        s->q_c[i] = s->q[i] + (h / 6.0) * (s->v[i] + 2.0 * s->v2[i] + 2.0 * s->v3[i] + s->v4[i]);
        s->v_c[i] = s->v[i] + (h / 6.0) * (s->k1[i] + 2.0 * s->k2[i] + 2.0 * s->k3[i] + s->k4[i]);
    }
    if (!all_finite(s->q_c, n) || !all_finite(s->v_c, n) ||
        max_abs(s->q_c, n) > s->p[PARAM_DIVERGENCE] * s->p[PARAM_Q_SCALE] ||
        max_abs(s->v_c, n) > s->p[PARAM_DIVERGENCE] * s->p[PARAM_V_SCALE]) {
        return reject(s, REASON_DIVERGED, 0);
    }
    return 1;
}

/* ------------------------------------------------------------------------------------------ */

static int attempt(Stepper *s, double t, double h)
{
    if (s->integrator == INTEGRATOR_GENERALIZED_ALPHA) {
        return alpha_attempt(s, t, h);
    }
    if (s->integrator == INTEGRATOR_ENERGY_CONSERVING) {
        return midpoint_attempt(s, t, h);
    }
    return rk4_attempt(s, t, h);
}

/* Commit the candidate of the last attempt. */
static void accept(Stepper *s)
{
    const int64_t n = s->n;
    copy_vector(s->q, s->q_c, n);
    copy_vector(s->v, s->v_c, n);
    if (s->integrator == INTEGRATOR_GENERALIZED_ALPHA) {
        copy_vector(s->a, s->a_c, n);
        copy_vector(s->xdd, s->xdd_c, n);
    } else if (s->integrator == INTEGRATOR_ENERGY_CONSERVING) {
        copy_vector(s->a, s->a_c, n);
        model_accept_energy(s);
    } else {
        s->started = 1;
    }
    if (!s->fixed && s->integrator != INTEGRATOR_RK4) {
        error_accept(s);
    }
}

#endif /* ANCF_INTEGRATORS_H */
