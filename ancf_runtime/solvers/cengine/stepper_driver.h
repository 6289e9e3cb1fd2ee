/* The driver of the C stepper: step-size control, the divergence monitor, sample times.
 *
 * It mirrors ancf_runtime/solvers/dynamics/{driver,control,monitor}.py decision for decision,
 * with their constants passed in as params. The run is resumable: Python calls run() chunk
 * by chunk (progress, Ctrl-C, wall-time limit), and everything the loop carries from step to
 * step lives in the Stepper.
 */
#ifndef ANCF_STEPPER_DRIVER_H
#define ANCF_STEPPER_DRIVER_H

#include <math.h>
#include <stdint.h>
#include <string.h>

#include "integrators.h"
#include "stepper_layout.h"
#include "stepper_state.h"

/* ------------------------------------------------------------------------------------------ */
/* step-size control (control.py) */

static double control_factor(const Stepper *s, double error)
{
    if (error <= 0.0) {
        return s->p[PARAM_FACTOR_MAX];
    }
    return s->p[PARAM_SAFETY] * pow(error, -1.0 / (s->order + 1));
}

static double rejected_step(const Stepper *s, double h_try, double error)
{
    return h_try * fmin(1.0, fmax(s->p[PARAM_FACTOR_MIN], control_factor(s, error)));
}

static double next_step(const Stepper *s, double h, double h_try, double error)
{
    const double k = s->order + 1;
    double f = s->p[PARAM_SAFETY] * pow(fmax(error, 1e-10), -s->p[PARAM_PI_PROPORTIONAL] / k) *
               pow(s->stats[STAT_PREVIOUS_ERROR], s->p[PARAM_PI_INTEGRAL] / k);
    f = fmin(s->p[PARAM_FACTOR_MAX], fmax(s->p[PARAM_FACTOR_MIN], f));
    if (s->stats[STAT_AFTER_REJECTION] != 0.0) {
        f = fmin(f, 1.0);
    }
    if (s->p[PARAM_HYSTERESIS_LOW] <= f && f < s->p[PARAM_HYSTERESIS]) {
        f = 1.0;
    }
    double proposal = h_try * f;
    if (h_try < h) { /* clipped to a sample time: no growth past h */
        proposal = f < 1.0 ? fmin(h, proposal) : h;
    }
    return fmin(proposal, s->p[PARAM_TIME_STEP]);
}

static double clip_step(const Stepper *s, double h, double remaining)
{
    if (h >= remaining * (1.0 - s->p[PARAM_SLIVER])) {
        return remaining;
    }
    const double steps = ceil(remaining / h - s->p[PARAM_SLIVER]);
    return steps <= (double)s->even_split ? remaining / steps : h;
}

/* ------------------------------------------------------------------------------------------ */
/* the divergence monitor (monitor.DivergenceMonitor) */

static double monitor_scale(const Stepper *s, double kinetic, double potential, double elastic,
                            double work)
{
    const double gravity = potential - elastic;
    return fmax(s->energy_scale,
                kinetic + fabs(elastic) + fabs(gravity - s->gravity0) + fabs(work));
}

static void monitor_start(Stepper *s, double t0)
{
    if (!s->watch_energy) {
        return;
    }
    double kinetic, potential, elastic;
    model_energies(s, s->q, s->v, t0, &kinetic, &potential, &elastic);
    s->energy0 = s->energy_previous = kinetic + potential;
    s->gravity0 = potential - elastic;
    s->energy_scale = 0.0;
    s->energy_scale = monitor_scale(s, kinetic, potential, elastic, 0.0);
}

/* REASON_NONE for an acceptable candidate, else why it is refused. */
static int monitor_check(Stepper *s, const double *q, const double *v, double t, double work)
{
    const int bad = model_check(s, q, v, t);
    if (bad || !s->watch_energy) {
        return bad;
    }
    double kinetic, potential, elastic;
    model_energies(s, q, v, t, &kinetic, &potential, &elastic);
    const double total = kinetic + potential - work;
    const double scale =
        fmax(monitor_scale(s, kinetic, potential, elastic, work), s->p[PARAM_ENERGY_FLOOR]);
    s->energy_total_c = total;
    s->energy_scale_c = scale;
    if (!isfinite(total)) {
        return REASON_NOT_FINITE_STATE;
    }
    const double step_growth = total - s->energy_previous, growth = total - s->energy0;
    if (step_growth > s->p[PARAM_STEP_GROWTH] * scale ||
        growth > s->p[PARAM_TOTAL_GROWTH] * scale) {
        s->stats[STAT_FAIL_GROWTH] = growth;
        s->stats[STAT_FAIL_STEP_GROWTH] = step_growth;
        s->stats[STAT_FAIL_SCALE] = scale;
        return REASON_ENERGY_GROWTH;
    }
    if (step_growth > s->p[PARAM_ENERGY_GAIN] * scale) {
        s->stats[STAT_FAIL_STEP_GROWTH] = step_growth;
        s->stats[STAT_FAIL_SCALE] = scale;
        return REASON_ENERGY_GAIN;
    }
    return REASON_NONE;
}

static void monitor_accept(Stepper *s)
{
    if (s->watch_energy) {
        s->energy_previous = s->energy_total_c;
        s->energy_scale = s->energy_scale_c;
    }
}

/* ------------------------------------------------------------------------------------------ */
/* the loop (driver.integrate) */

static void store(const Stepper *s, int64_t row, double *t_out, double *q_out, double *v_out,
                  double *work_out, double *dissipated_out)
{
    t_out[row] = s->stats[STAT_T];
    work_out[row] = s->stats[STAT_WORK];
    dissipated_out[row] = s->stats[STAT_DISSIPATED];
    memcpy(q_out + row * s->n, s->q, (size_t)s->n * sizeof(double));
    memcpy(v_out + row * s->n, s->v, (size_t)s->n * sizeof(double));
}

/* The run fails: reason, where, and final (1: no smaller step was tried or would help). */
static int fail(Stepper *s, int reason, double t, double h, double step, int final)
{
    s->stats[STAT_REASON] = (double)reason;
    s->stats[STAT_FAIL_T] = t;
    s->stats[STAT_FAIL_H] = h;
    s->stats[STAT_FAIL_STEP] = step;
    s->stats[STAT_FAIL_FINAL] = (double)final;
    return STATUS_FAILED;
}

/* Advance until t >= t_stop, max_steps steps are taken, max_out rows are stored, the end time
 * is reached or the run fails. Stored rows go to t_out[*filled], q_out[*filled], ..., and
 * *filled counts them. Returns a status (enum status). */
static int stepper_run(void *handle, double t_stop, int64_t max_steps, int64_t max_out,
                       int64_t *filled, double *t_out, double *q_out, double *v_out,
                       double *work_out, double *dissipated_out, double *stats)
{
    Stepper *s = handle;
    const double time_step = s->p[PARAM_TIME_STEP], end = s->p[PARAM_END_TIME];
    const double interval = s->p[PARAM_SAMPLE_INTERVAL];
    int status = STATUS_OK;
    int64_t taken = 0, written = 0;
    while (s->stats[STAT_T] < end && taken < max_steps && written < max_out) {
        const double t = s->stats[STAT_T], h = s->stats[STAT_H];
        const double target = fmin(s->stats[STAT_SAMPLE] * interval, end);
        const double h_try = clip_step(s, h, target - t);
        s->stats[STAT_ATTEMPTS] += 1.0;
        if (s->stats[STAT_ATTEMPTS] > s->p[PARAM_MAX_STEPS]) {
            status = fail(s, REASON_MAX_STEPS, t, h_try, s->stats[STAT_STEPS], 1);
            break;
        }
        const int outcome = attempt(s, t, h_try);
        int reason = REASON_NONE;
        double h_next = h;
        if (outcome != 1) {
            s->stats[STAT_REJECTED_NEWTON] += 1.0;
            reason = (int)s->stats[STAT_REASON];
            h_next = outcome < 0 ? 0.0
                                 : h_try * (s->fixed ? s->p[PARAM_CUT_FIXED] : s->p[PARAM_CUT_ADAPTIVE]);
        } else if (!s->fixed && s->stats[STAT_ERROR] > 1.0) {
            s->stats[STAT_REJECTED_ERROR] += 1.0;
            reason = REASON_ERROR_TOO_LARGE;
            h_next = rejected_step(s, h_try, s->stats[STAT_ERROR]);
        } else {
            s->step_work = model_applied_work(s, s->q, t, s->q_c, t + h_try);
            s->step_dissipated = model_dissipated_work(s, s->q, s->v, s->q_c, s->v_c, t, t + h_try);
            const double net = s->stats[STAT_WORK] + s->step_work - s->stats[STAT_DISSIPATED] -
                               s->step_dissipated;
            const int bad = monitor_check(s, s->q_c, s->v_c, t + h_try, net);
            if (bad) {
                if (s->fixed) {
                    status = fail(s, bad, t + h_try, h_try, s->stats[STAT_STEPS] + 1.0, 1);
                    break;
                }
                s->stats[STAT_REJECTED_MONITOR] += 1.0;
                reason = bad;
                h_next = h_try * s->p[PARAM_CUT_ADAPTIVE];
            }
        }
        if (reason != REASON_NONE) {
            s->stats[STAT_REJECTED_STEPS] += 1.0;
            s->stats[STAT_SUCCESSES] = 0.0;
            s->stats[STAT_AFTER_REJECTION] = 1.0;
            s->stats[STAT_H] = h_next;
            s->stats[STAT_REASON] = (double)reason;
            if (h_next < s->p[PARAM_MIN_STEP] || outcome < 0) {
                status = fail(s, reason, t, h_try, s->stats[STAT_STEPS], outcome < 0);
                break;
            }
            continue;
        }
        accept(s);
        monitor_accept(s);
        s->stats[STAT_WORK] += s->step_work;
        s->stats[STAT_DISSIPATED] += s->step_dissipated;
        s->stats[STAT_T] = t + h_try >= target * (1 - 1e-15) ? target : t + h_try;
        s->stats[STAT_STEPS] += 1.0;
        ++taken;
        if (s->stats[STAT_T] >= target) {
            store(s, *filled, t_out, q_out, v_out, work_out, dissipated_out);
            ++*filled;
            ++written;
            s->stats[STAT_SAMPLE] += 1.0;
        }
        if (!s->fixed) {
            s->stats[STAT_H] = next_step(s, h, h_try, s->stats[STAT_ERROR]);
            s->stats[STAT_PREVIOUS_ERROR] = fmax(s->stats[STAT_ERROR], s->p[PARAM_FIRST_ERROR]);
        } else if (h_try < time_step && h_try >= h * (1.0 - s->p[PARAM_SLIVER])) {
            s->stats[STAT_SUCCESSES] += 1.0;
            if (s->stats[STAT_SUCCESSES] >= (double)s->regrow_after) {
                s->stats[STAT_H] = fmin(2 * h, time_step);
                s->stats[STAT_SUCCESSES] = 0.0;
            }
        }
        s->stats[STAT_AFTER_REJECTION] = 0.0;
        if (s->stats[STAT_T] >= t_stop) {
            break;
        }
    }
    memcpy(stats, s->stats, sizeof s->stats);
    return status;
}

#endif /* ANCF_STEPPER_DRIVER_H */
