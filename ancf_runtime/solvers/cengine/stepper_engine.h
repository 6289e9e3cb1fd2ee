/* The model-independent part of the C engine: life cycle and entry points of a stepper.
 *
 * A core header includes its model header first (stepper_model.h for the ANCF beams,
 * floating_frame_model.h for the floating frame: struct Model and the problem interface of
 * stepper_state.h, with model_destroy and model_start_energy), then this header, and defines
 * its own create() from stepper_allocate, its model's constructor and stepper_begin
 * (stepper_core.h, floating_frame_core.h). Every stepper exports
 *   int         <prefix>abi_version(void)
 *   const char *<prefix>layout(void)   names of the config, params and stats arrays and of
 *                                      the integrator, reason and status codes (stepper_layout.h)
 *   int  <prefix>create(config, params, <the model's arrays>, q0, v0, mode, error_scale, &handle)
 *   int  <prefix>run(handle, t_stop, max_steps, max_out, filled, t_out, q_out, v_out,
 *                    work_out, dissipated_out, stats)
 *   void <prefix>state(handle, q, v)    the last accepted state
 *   void <prefix>destroy(handle)
 */
#ifndef ANCF_STEPPER_ENGINE_H
#define ANCF_STEPPER_ENGINE_H

#ifndef ANCF_STEPPER_ABI
#error "compile with -DANCF_STEPPER_ABI=<n>, the stepper ABI of cengine/library.py"
#endif
#ifndef ANCF_STEPPER_PREFIX
#error "define ANCF_STEPPER_PREFIX (the entry points' name prefix) before including the core"
#endif

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "band.h"
#include "stepper_layout.h"
#include "stepper_state.h"
#include "integrators.h"
#include "stepper_driver.h"

/* ------------------------------------------------------------------------------------------ */
/* life cycle */

static void stepper_destroy(void *handle)
{
    Stepper *s = handle;
    if (!s) {
        return;
    }
    model_destroy(s->model);
    double *vectors[] = {s->error_scale, s->assembly, s->lu, s->q, s->v, s->a, s->xdd,
                         s->q_c, s->v_c, s->a_c, s->xdd_c, s->error_v[0], s->error_v[1],
                         s->error_mean_c, s->error_a0, s->mode, s->trial, s->r, s->f,
                         s->x, s->y, s->z, s->mv, s->k1, s->k2, s->k3, s->k4, s->v2, s->v3,
                         s->v4, s->stage, s->newton_start};
    for (size_t k = 0; k < sizeof vectors / sizeof vectors[0]; ++k) {
        free(vectors[k]);
    }
    free(s->assembly_pivots);
    free(s->pivots);
    free(s);
}

/* A stepper of the config and params with its workspace, before its model; NULL when out of
 * memory. */
static Stepper *stepper_allocate(const int64_t *config, const double *params)
{
    Stepper *s = calloc(1, sizeof(Stepper));
    if (!s) {
        return NULL;
    }
    const int64_t n = config[CONFIG_N];
    s->n = n;
    s->band = band_shape(n, config[CONFIG_KL], config[CONFIG_KU]);
    s->max_iterations = config[CONFIG_MAX_ITERATIONS];
    s->integrator = (int)config[CONFIG_INTEGRATOR];
    s->modified = config[CONFIG_MODIFIED_NEWTON] != 0;
    s->newton_eta = -1.0;
    s->fixed = config[CONFIG_FIXED] != 0;
    s->watch_energy = config[CONFIG_WATCH_ENERGY] != 0;
    s->order = (int)config[CONFIG_ORDER];
    s->regrow_after = config[CONFIG_REGROW_AFTER];
    s->even_split = config[CONFIG_EVEN_SPLIT];
    s->refresh = config[CONFIG_REFRESH];
    s->refresh_iterations = config[CONFIG_REFRESH_ITERATIONS];
    s->start_iterations = config[CONFIG_START_ITERATIONS];
    memcpy(s->p, params, sizeof s->p);
    const int64_t band = s->band.ldab * n;
    s->assembly = stepper_vector(band);
    s->lu = stepper_vector(band);
    s->assembly_pivots = calloc((size_t)(n > 0 ? n : 1), sizeof(int64_t));
    s->pivots = calloc((size_t)(n > 0 ? n : 1), sizeof(int64_t));
    double **vectors[] = {&s->error_scale, &s->q, &s->v, &s->a, &s->xdd, &s->q_c, &s->v_c,
                          &s->a_c, &s->xdd_c, &s->error_v[0], &s->error_v[1], &s->error_mean_c,
                          &s->error_a0, &s->mode, &s->trial, &s->r, &s->f, &s->x, &s->y,
                          &s->z, &s->mv, &s->k1, &s->k2, &s->k3, &s->k4, &s->v2, &s->v3,
                          &s->v4, &s->stage, &s->newton_start};
    int missing = !s->assembly || !s->lu || !s->assembly_pivots || !s->pivots;
    for (size_t k = 0; k < sizeof vectors / sizeof vectors[0]; ++k) {
        *vectors[k] = stepper_vector(n);
        missing |= !*vectors[k];
    }
    if (missing) {
        stepper_destroy(s);
        return NULL;
    }
    return s;
}

/* Start the run of an allocated stepper whose model was made with outcome `code` (0: ok;
 * 1: out of memory; 2: singular mass matrix): the state, the start of the integrator (its
 * Python stepper's initialize), the error estimate and the monitor. Returns the code; *handle
 * is the stepper when it is 0, else NULL (and the stepper is freed). */
static int stepper_begin(Stepper *s, int code, const double *q0, const double *v0,
                         const double *mode, const double *error_scale, void **handle)
{
    *handle = NULL;
    if (code) {
        stepper_destroy(s);
        return code;
    }
    const int64_t n = s->n;
    copy_vector(s->q, q0, n);
    copy_vector(s->v, v0, n);
    copy_vector(s->mode, mode, n);
    copy_vector(s->error_scale, error_scale, n);
    const double t0 = s->p[PARAM_T0];
    s->stats[STAT_T] = t0;
    s->stats[STAT_H] = s->p[PARAM_TIME_STEP];
    /* the next sample time k * sample_interval after t0 (1 from the start at 0) */
    s->stats[STAT_SAMPLE] = floor(t0 / s->p[PARAM_SAMPLE_INTERVAL] + 1e-9) + 1.0;
    s->stats[STAT_PREVIOUS_ERROR] = s->p[PARAM_FIRST_ERROR];
    s->stats[STAT_STABLE_STEP] = s->p[PARAM_STABLE_STEP];
    s->stats[STAT_OMEGA_MAX] = s->p[PARAM_OMEGA_MAX];
    s->stats[STAT_T_ESTIMATE] = s->p[PARAM_T_ESTIMATE];
    if (s->integrator == INTEGRATOR_GENERALIZED_ALPHA) {
        model_acceleration(s, s->q, s->v, t0, s->xdd);
        copy_vector(s->a, s->xdd, n);
        error_start(s, t0, s->v, s->xdd);
    } else if (s->integrator == INTEGRATOR_ENERGY_CONSERVING) {
        model_acceleration(s, s->q, s->v, t0, s->a);
        error_start(s, t0, s->v, s->a);
        model_start_energy(s, s->q);
    } else if (s->integrator == INTEGRATOR_RK4) {
        rk4_start(s, t0);
    }
    monitor_start(s, t0);
    *handle = s;
    return 0;
}

/* ------------------------------------------------------------------------------------------ */
/* entry points: <prefix>abi_version, layout, run, state, destroy (create: the core header's) */

#define ANCF_PASTE(a, b) a##b
#define ANCF_EXPAND_PASTE(a, b) ANCF_PASTE(a, b)
#define ANCF_EXPORT(name) ANCF_EXPAND_PASTE(ANCF_STEPPER_PREFIX, name)

int ANCF_EXPORT(abi_version)(void)
{
    return ANCF_STEPPER_ABI;
}

const char *ANCF_EXPORT(layout)(void)
{
    return LAYOUT;
}

/* Advance until t >= t_stop, max_steps steps or max_out stored rows (see stepper_run). */
int ANCF_EXPORT(run)(void *handle, double t_stop, int64_t max_steps, int64_t max_out,
                     int64_t *filled, double *t_out, double *q_out, double *v_out,
                     double *work_out, double *dissipated_out, double *stats)
{
    return stepper_run(handle, t_stop, max_steps, max_out, filled, t_out, q_out, v_out,
                       work_out, dissipated_out, stats);
}

/* The current (last accepted) state into q and v. */
void ANCF_EXPORT(state)(void *handle, double *q, double *v)
{
    const Stepper *s = handle;
    copy_vector(q, s->q, s->n);
    copy_vector(v, s->v, s->n);
}

void ANCF_EXPORT(destroy)(void *handle)
{
    stepper_destroy(handle);
}

#endif /* ANCF_STEPPER_ENGINE_H */
