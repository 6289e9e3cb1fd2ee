/* The C engine's stepper of the floating-frame beam: included once by the generated
 * stepper_floating_frame.c.
 *
 * The floating-frame model (floating_frame_model.h) and its creation here, then the
 * model-independent driver, integrators and entry points (stepper_engine.h): the same loop as
 * the ANCF steppers, decision for decision. The including file defines the kernels and their
 * tables first (the kernel interface, see floating_frame_model.h) and then
 *   #define ANCF_STEPPER_PREFIX ancf_stepper_floating_frame_
 *   #include "floating_frame_core.h"
 * Compile with -DANCF_STEPPER_ABI=<n>. Its create() (the other entry points: stepper_engine.h):
 *   int <prefix>create(config, params, constants, model, forces, metric, mass0, q0, v0, mode,
 *                      error_scale, &handle)
 * returns 0 (ok), 1 (out of memory) or 3 (the arrays do not describe a model); config n is the
 * number of free coordinates, loads the number of tip forces, kl = ku = n - 1.
 */
#ifndef ANCF_FLOATING_FRAME_CORE_H
#define ANCF_FLOATING_FRAME_CORE_H

#include "floating_frame_model.h"
#include "stepper_engine.h"

int ANCF_EXPORT(create)(const int64_t *config, const double *params, const double *constants,
                        const double *model, const double *forces, const double *metric,
                        const double *mass0, const double *q0, const double *v0,
                        const double *mode, const double *error_scale, void **handle)
{
    *handle = NULL;
    Stepper *s = stepper_allocate(config, params);
    if (!s) {
        return 1;
    }
    int invalid = 0;
    s->model = model_create(s, config[CONFIG_LOADS], constants, model, forces, metric, mass0,
                            &invalid);
    const int code = !s->model ? 1 : invalid ? 3 : 0;
    return stepper_begin(s, code, q0, v0, mode, error_scale, handle);
}

#endif /* ANCF_FLOATING_FRAME_CORE_H */
