/* The C engine's stepper of the ANCF beams: included once by every generated stepper_<module>.c.
 *
 * The time loop of the C engine (ancf_runtime/solvers/cengine/binding.py drives it chunk by
 * chunk): the ANCF model (stepper_model.h) and its creation here, then the model-independent
 * driver, integrators and entry points (stepper_engine.h). The including file
 * defines its formulation's element kernels first (the kernel interface, see
 * stepper_model.h) and then
 *   #define ANCF_STEPPER_PREFIX ancf_stepper_<module>_
 *   #include "stepper_core.h"
 * The compiler sees one translation unit per formulation, so the kernels stay inlined.
 *
 * Compile with -DANCF_STEPPER_ABI=<n>: the stepper ABI of the Python binding, which is its one
 * home; <prefix>abi_version() returns it. Entry points:
 *   int         <prefix>abi_version(void)
 *   const char *<prefix>layout(void)   names of the config, params and stats arrays and of
 *                                      the integrator, reason and status codes (stepper_layout.h)
 *   int  <prefix>create(config, params, map, offset, length, youngs_modulus, area,
 *                       second_moment, extra, mass, applied, profiles, q0, v0, mode,
 *                       error_scale, kernels, machine_data, frames, &handle)
 *                                      extra: elements x config[extras] (stepper_model.h);
 *                                      kernels, machine_data: stepper_machines.h;
 *                                      frames: stepper_frames.h (driven clamps)
 *   int  <prefix>run(handle, t_stop, max_steps, max_out, filled, t_out, q_out, v_out,
 *                    work_out, dissipated_out, stats)
 *   void <prefix>state(handle, q, v)    the last accepted state
 *   void <prefix>destroy(handle)
 */
#ifndef ANCF_STEPPER_CORE_H
#define ANCF_STEPPER_CORE_H

#ifndef ANCF_STEPPER_ABI
#error "compile with -DANCF_STEPPER_ABI=<n>, the stepper ABI of cengine/binding.py"
#endif
#ifndef ANCF_STEPPER_PREFIX
#error "define ANCF_STEPPER_PREFIX (the entry points' name prefix) before including stepper_core.h"
#endif

#include "stepper_model.h"
#include "stepper_engine.h"

/* ------------------------------------------------------------------------------------------ */
/* creation: the ANCF model of the create() arrays */

/* 0: ok; 1: out of memory; 2: singular mass matrix. *handle is NULL unless 0. */
static int stepper_create(const int64_t *config, const double *params, const int64_t *map,
                          const double *offset, const double *length,
                          const double *youngs_modulus, const double *area,
                          const double *second_moment, const double *extra,
                          const double *element_mass, const double *applied,
                          const double *profiles, const double *q0, const double *v0,
                          const double *mode, const double *error_scale,
                          const int64_t *kernels, const double *machine_data,
                          const double *frames, void **handle)
{
    *handle = NULL;
    Stepper *s = stepper_allocate(config, params);
    if (!s) {
        return 1;
    }
    int singular = 0;
    s->model = model_create(s, config, params, map, offset, length, youngs_modulus, area,
                            second_moment, extra, element_mass, applied, profiles, kernels,
                            machine_data, frames, &singular);
    const int code = !s->model ? 1 : singular ? 2 : 0;
    s->stats[STAT_FACTORIZATIONS] += 1.0; /* the mass matrix */
    return stepper_begin(s, code, q0, v0, mode, error_scale, handle);
}

/* 0: ok; 1: out of memory; 2: singular mass matrix. *handle is NULL unless 0. */
int ANCF_EXPORT(create)(const int64_t *config, const double *params, const int64_t *map,
                        const double *offset, const double *length,
                        const double *youngs_modulus, const double *area,
                        const double *second_moment, const double *extra,
                        const double *element_mass, const double *applied,
                        const double *profiles, const double *q0, const double *v0,
                        const double *mode, const double *error_scale, const int64_t *kernels,
                        const double *machine_data, const double *frames, void **handle)
{
    return stepper_create(config, params, map, offset, length, youngs_modulus, area,
                          second_moment, extra, element_mass, applied, profiles, q0, v0, mode,
                          error_scale, kernels, machine_data, frames, handle);
}

#endif /* ANCF_STEPPER_CORE_H */
