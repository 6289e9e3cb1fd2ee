/* The names of the C stepper's arrays, written once as X-macros.
 *
 * Each list below calls FIRST(NAME, "name") for its first entry and NEXT(NAME, "name") for
 * the others. From the lists come the enums that index the arrays here (CONFIG_N, PARAM_BETA,
 * STAT_STEPS, INTEGRATOR_RK4, REASON_STRETCH, STATUS_OK, ...) and the string LAYOUT that each
 * stepper returns from its layout() entry point:
 *   "config=n,elements,...;params=t0,...;stats=...;integrators=...;reasons=...;status=..."
 * The Python binding (cengine/binding.py) packs config and params, and reads stats, by these
 * names, never by position; it maps integrator, reason and status indices the same way. The
 * values of the step-size rules and of the divergence monitor come from the Python modules
 * that define them (solvers/dynamics/control.py, monitor.py), as params: C repeats no constant.
 */
#ifndef ANCF_STEPPER_LAYOUT_H
#define ANCF_STEPPER_LAYOUT_H

/* Integer configuration, in the order of the create() array. */
#define ANCF_CONFIG(FIRST, NEXT)                                                            \
    FIRST(N, "n")                           /* reduced unknowns */                          \
    NEXT(ELEMENTS, "elements")                                                              \
    NEXT(KL, "kl")                          /* lower and upper bandwidth of the matrices */ \
    NEXT(KU, "ku")                                                                          \
    NEXT(INTEGRATOR, "integrator")          /* index into ANCF_INTEGRATORS */               \
    NEXT(MODIFIED_NEWTON, "modified_newton")                                                \
    NEXT(MAX_ITERATIONS, "max_iterations")                                                  \
    NEXT(FIXED, "fixed")                    /* 1: fixed steps; 0: error control */          \
    NEXT(LOADS, "loads")                    /* point forces */                              \
    NEXT(REFRESH, "refresh")                /* RK4: steps between stability estimates */    \
    NEXT(REFRESH_ITERATIONS, "refresh_iterations") /* RK4: power iterations of each */      \
    NEXT(START_ITERATIONS, "start_iterations") /* RK4: power iterations before step 1 */ \
    NEXT(DENSE_MASS, "dense_mass")          /* 1: the accelerations use a dense M^-1 */     \
    NEXT(WATCH_ENERGY, "watch_energy")      /* 1: the monitor watches the energy balance */ \
    NEXT(ORDER, "order")                    /* the controller's exponent 1/(order + 1) */   \
    NEXT(REGROW_AFTER, "regrow_after")      /* fixed steps: successes before doubling */    \
    NEXT(EVEN_SPLIT, "even_split")          /* steps before a sample split evenly */        \
    NEXT(EXTRAS, "extras")                  /* per-element extra kernel inputs (extra[]) */ \
    NEXT(PROFILE_VALUES, "profile_values")  /* length of the profiles array */              \
    NEXT(MACHINES, "machines")              /* 1: the machines of stepper_machines.h */     \
    NEXT(DAMPED, "damped")                  /* 1: Kelvin-Voigt damping of the elements */   \
    NEXT(FOLLOWERS, "followers")            /* follower forces */                           \
    NEXT(LINE_ELEMENTS, "line_elements")    /* elements under local distributed loads */    \
    NEXT(BODIES, "bodies")                  /* rigid bodies and point masses */             \
    NEXT(RIGID, "rigid")                    /* 1: a body's inertia depends on q */          \
    NEXT(MIDPOINT_WORK, "midpoint_work")    /* 1: damping work at the step midpoint */      \
    NEXT(MOMENTS, "moments")                /* moment loads and torque motors' moments */   \
    NEXT(SERVOS, "servos")                  /* servos (on the ground or between points) */ \
    NEXT(FRAMES, "frames")                  /* rotated nodes of driven clamps (frames.h) */

/* Real parameters, in the order of the create() array. */
#define ANCF_PARAMS(FIRST, NEXT)                                                            \
    FIRST(T0, "t0")                                                                         \
    NEXT(TIME_STEP, "time_step")            /* the fixed, or the largest, step */           \
    NEXT(END_TIME, "end_time")                                                              \
    NEXT(SAMPLE_INTERVAL, "sample_interval") /* samples at k * sample_interval and the end */\
    NEXT(MIN_STEP, "min_step")              /* below it a run fails */                      \
    NEXT(MAX_STEPS, "max_steps")            /* step attempts before a run fails */          \
    NEXT(TOLERANCE, "tolerance")            /* Newton test, tightening included */          \
    NEXT(ERROR_TOLERANCE, "error_tolerance")                                                \
    NEXT(ALPHA_M, "alpha_m")                                                                \
    NEXT(ALPHA_F, "alpha_f")                                                                \
    NEXT(BETA, "beta")                                                                      \
    NEXT(GAMMA, "gamma")                                                                    \
    NEXT(ERROR_COEFFICIENT, "error_coefficient") /* |beta - 1/6| of the local error */      \
    NEXT(SAFETY, "safety")                  /* step-size control (control.py) */            \
    NEXT(FACTOR_MIN, "factor_min")                                                          \
    NEXT(FACTOR_MAX, "factor_max")                                                          \
    NEXT(HYSTERESIS, "hysteresis")                                                          \
    NEXT(HYSTERESIS_LOW, "hysteresis_low")                                                  \
    NEXT(PI_PROPORTIONAL, "pi_proportional")                                                \
    NEXT(PI_INTEGRAL, "pi_integral")                                                        \
    NEXT(FIRST_ERROR, "first_error")                                                        \
    NEXT(CUT_ADAPTIVE, "cut_adaptive")                                                      \
    NEXT(CUT_FIXED, "cut_fixed")                                                            \
    NEXT(SLIVER, "sliver")                                                                  \
    NEXT(CONTRACTION, "contraction")        /* modified Newton keeps its LU below it */     \
    NEXT(KEPT_TOLERANCE, "kept_tolerance")  /* its error left, relative to the state */     \
    NEXT(NEWTON_ERROR, "newton_error")      /* error control: fresh Newton's error bound */ \
    NEXT(REFRESH_COST, "refresh_cost")      /* a refactorization, in kept iterations */     \
    NEXT(KEEP_BELOW, "keep_below")          /* kept only after increments below it */       \
    NEXT(SAME_STEP, "same_step")            /* ... and for steps within this of its own */  \
    NEXT(STRETCH_LIMIT, "stretch_limit")    /* the divergence monitor (monitor.py) */       \
    NEXT(STEP_GROWTH, "step_growth")                                                        \
    NEXT(TOTAL_GROWTH, "total_growth")                                                      \
    NEXT(ENERGY_FLOOR, "energy_floor")                                                      \
    NEXT(ENERGY_GAIN, "energy_gain")        /* error control: a step's energy gain bound */ \
    NEXT(STABILITY, "stability")            /* RK4: |h omega| limit on the imaginary axis */ \
    NEXT(STABLE_STEP, "stable_step")        /* RK4: the guard before its start ... */       \
    NEXT(OMEGA_MAX, "omega_max")            /* ... estimate (inf, nan, nan) */              \
    NEXT(T_ESTIMATE, "t_estimate")                                                          \
    NEXT(Q_SCALE, "q_scale")                /* RK4: scales of the divergence test */        \
    NEXT(V_SCALE, "v_scale")                /* and of the power iteration */                \
    NEXT(DIVERGENCE, "divergence")                                                          \
    NEXT(MASS_DAMPING, "mass_damping")      /* alpha: the damping force alpha M v (1/s) */  \
    NEXT(GRAVITY_X, "gravity_x")            /* gravity, for the bodies */                   \
    NEXT(GRAVITY_Y, "gravity_y")

/* Statistics and state written by run(); counts are exact in a double. */
#define ANCF_STATS(FIRST, NEXT)                                                             \
    FIRST(STEPS, "steps")                                                                   \
    NEXT(REJECTED_STEPS, "rejected_steps")                                                  \
    NEXT(REJECTED_NEWTON, "rejected_newton")                                                \
    NEXT(REJECTED_ERROR, "rejected_error")                                                  \
    NEXT(REJECTED_MONITOR, "rejected_monitor")                                              \
    NEXT(NEWTON_ITERATIONS, "newton_iterations")                                            \
    NEXT(FACTORIZATIONS, "factorizations")                                                  \
    NEXT(JACOBIAN_EVALUATIONS, "jacobian_evaluations")                                      \
    NEXT(FORCE_EVALUATIONS, "force_evaluations")                                            \
    NEXT(ATTEMPTS, "attempts")                                                              \
    NEXT(T, "t")                                                                            \
    NEXT(H, "h")                            /* the controller's next step */                \
    NEXT(SAMPLE, "sample")                  /* index of the next sample time */             \
    NEXT(SUCCESSES, "successes")            /* fixed steps: successes since a cut */        \
    NEXT(WORK, "work")                      /* of the point forces, trapezoidal per step */ \
    NEXT(ERROR, "error")                    /* the last local error estimate */             \
    NEXT(PREVIOUS_ERROR, "previous_error")  /* the PI controller: the last accepted one */  \
    NEXT(AFTER_REJECTION, "after_rejection")                                                \
    NEXT(REASON, "reason")                  /* ANCF_REASONS index of the last rejection */  \
    NEXT(DETAIL, "detail")                  /* zero pivot (1-based); 1: unstable, final */  \
    NEXT(FAIL_T, "fail_t")                  /* time, step size and step number ... */       \
    NEXT(FAIL_H, "fail_h")                  /* ... of the failed attempt */                 \
    NEXT(FAIL_STEP, "fail_step")                                                            \
    NEXT(FAIL_FINAL, "fail_final")          /* 1: no smaller step was tried or would help */ \
    NEXT(FAIL_ELEMENT, "fail_element")      /* the monitor: where a stretch was refused */  \
    NEXT(FAIL_END, "fail_end")                                                              \
    NEXT(FAIL_VALUE, "fail_value")          /* the stretch */                               \
    NEXT(FAIL_GROWTH, "fail_growth")        /* the energy growth since the start ... */     \
    NEXT(FAIL_STEP_GROWTH, "fail_step_growth") /* ... in the step, against the scale */     \
    NEXT(FAIL_SCALE, "fail_scale")                                                          \
    NEXT(STABLE_STEP, "stable_step")        /* RK4: current stability limit, omega_max */   \
    NEXT(OMEGA_MAX, "omega_max")            /* and the time of its estimate */              \
    NEXT(T_ESTIMATE, "t_estimate")                                                          \
    NEXT(FAIL_RATE, "fail_rate")            /* floating frame: the spin rate of a refused state */ \
    NEXT(DISSIPATED, "dissipated")          /* work of the damping forces */

#define ANCF_INTEGRATORS(FIRST, NEXT)                                                       \
    FIRST(GENERALIZED_ALPHA, "generalized-alpha")                                           \
    NEXT(ENERGY_CONSERVING, "energy-conserving")                                            \
    NEXT(RK4, "rk4")

/* Why the last attempt was rejected, or the run stopped. */
#define ANCF_REASONS(FIRST, NEXT)                                                           \
    FIRST(NONE, "none")                                                                     \
    NEXT(RESIDUAL_NOT_FINITE, "residual_not_finite")                                        \
    NEXT(SINGULAR_MATRIX, "singular_matrix")                                                \
    NEXT(ITERATE_NOT_FINITE, "iterate_not_finite")                                          \
    NEXT(NOT_CONVERGED, "not_converged")                                                    \
    NEXT(UNSTABLE_STEP, "unstable_step")                                                    \
    NEXT(DIVERGED, "diverged")              /* RK4: beyond DIVERGENCE times its scale */    \
    NEXT(ERROR_TOO_LARGE, "error_too_large")                                                \
    NEXT(NOT_FINITE_STATE, "not_finite_state")  /* the monitor: NaN or inf */               \
    NEXT(STRETCH, "stretch")                /* the monitor: |r'| > stretch_limit */         \
    NEXT(ENERGY_GROWTH, "energy_growth")    /* the monitor: the energy balance broke */     \
    NEXT(ENERGY_GAIN, "energy_gain")        /* the monitor: a step gained too much energy */ \
    NEXT(MAX_STEPS, "max_steps")                                                            \
    NEXT(DEFLECTION, "deflection")          /* floating frame: tip deflection beyond its limit */

/* The machines' generated kernels (addresses, in the kernels array of create()) and the
 * fields of their records in the machine_data array (stepper_machines.h). */
#define ANCF_KERNELS(FIRST, NEXT)                                                           \
    FIRST(DAMPING_FORCE, "damping_force")   /* the formulation's Kelvin-Voigt kernel */     \
    NEXT(FOLLOWER_FORCE, "follower_force")  /* element_machines kernels */                  \
    NEXT(DISTRIBUTED_LOCAL_FORCE, "distributed_local_force")                                \
    NEXT(BODY_INERTIA, "body_inertia")                                                      \
    NEXT(BODY_GRAVITY, "body_gravity")                                                      \
    NEXT(BODY_ENERGY, "body_energy")                                                        \
    NEXT(POINT_MOMENT, "point_moment")      /* element_common: a concentrated moment */      \
    NEXT(SERVO, "servo")                    /* element_machines: a servo between points */  \
    NEXT(SERVO_GROUND, "servo_ground")      /* and one on the ground */

#define ANCF_FOLLOWER(FIRST, NEXT)                                                          \
    FIRST(ELEMENT, "element") NEXT(POSITION, "position") NEXT(FORCE_T, "force_t")           \
    NEXT(FORCE_N, "force_n") NEXT(PROFILE, "profile")

#define ANCF_LINE(FIRST, NEXT)                                                              \
    FIRST(ELEMENT, "element") NEXT(LOAD_T, "load_t") NEXT(LOAD_N, "load_n")                 \
    NEXT(PROFILE, "profile")

#define ANCF_BODY(FIRST, NEXT)                                                              \
    FIRST(ELEMENT, "element") NEXT(POSITION, "position") NEXT(MASS, "mass")                 \
    NEXT(INERTIA, "inertia") NEXT(OFFSET_T, "offset_t") NEXT(OFFSET_N, "offset_n")

/* A concentrated moment, scale x its profile's value: a moment load (scale M, N m) or a torque
 * motor's moment at one of its points (scale +-1 x the torque profile). */
#define ANCF_MOMENT(FIRST, NEXT)                                                            \
    FIRST(ELEMENT, "element") NEXT(POSITION, "position") NEXT(SCALE, "scale")               \
    NEXT(PROFILE, "profile")

/* A servo: its base point a (element_a < 0: the ground) and its point b, the stiffness and
 * damping, the reference relative angle phi_0 and the angle profile. */
#define ANCF_SERVO(FIRST, NEXT)                                                             \
    FIRST(ELEMENT_A, "element_a") NEXT(POSITION_A, "position_a")                            \
    NEXT(ELEMENT_B, "element_b") NEXT(POSITION_B, "position_b")                             \
    NEXT(STIFFNESS, "stiffness") NEXT(DAMPING, "damping") NEXT(REFERENCE, "reference")      \
    NEXT(PROFILE, "profile")

/* A rotated node of a driven clamp (stepper_frames.h): the profile of its angle, the reduced
 * rows of its two slope coordinates w (-1: fixed), and the elements holding the node with the
 * local index of the pair's first coordinate (2 or 6; element_b -1: only one element). */
#define ANCF_FRAME(FIRST, NEXT)                                                             \
    FIRST(PROFILE, "profile") NEXT(ROW_X, "row_x") NEXT(ROW_Y, "row_y")                     \
    NEXT(ELEMENT_A, "element_a") NEXT(LOCAL_A, "local_a") NEXT(ELEMENT_B, "element_b")      \
    NEXT(LOCAL_B, "local_b")

/* A time profile's record in the profiles array (profiles.h); a table's points follow the
 * records, its record holds their offset and count. */
#define ANCF_PROFILE(FIRST, NEXT)                                                           \
    FIRST(KIND, "kind") NEXT(A, "a") NEXT(B, "b") NEXT(C, "c") NEXT(D, "d")                 \
    NEXT(OFFSET, "offset") NEXT(COUNT, "count")

#define ANCF_PROFILE_KINDS(FIRST, NEXT)                                                     \
    FIRST(NONE, "none") NEXT(CONSTANT, "constant") NEXT(RAMP, "ramp")                       \
    NEXT(SPIN_UP, "spin-up") NEXT(HARMONIC, "harmonic") NEXT(REST_TO_REST, "rest-to-rest")  \
    NEXT(TABLE, "table")

/* What run() returns. */
#define ANCF_STATUS(FIRST, NEXT)                                                            \
    FIRST(OK, "ok")                         /* chunk done, or the run finished */           \
    NEXT(FAILED, "failed")                  /* stats: reason, fail_t, fail_h, fail_step */

/* ------------------------------------------------------------------------------------------ */
/* the enums: CONFIG_N, ..., CONFIG_COUNT */

#define ANCF_CONFIG_ENUMERATOR(NAME, STRING) CONFIG_##NAME,
#define ANCF_PARAM_ENUMERATOR(NAME, STRING) PARAM_##NAME,
#define ANCF_STAT_ENUMERATOR(NAME, STRING) STAT_##NAME,
#define ANCF_INTEGRATOR_ENUMERATOR(NAME, STRING) INTEGRATOR_##NAME,
#define ANCF_REASON_ENUMERATOR(NAME, STRING) REASON_##NAME,
#define ANCF_STATUS_ENUMERATOR(NAME, STRING) STATUS_##NAME,

enum config_index { ANCF_CONFIG(ANCF_CONFIG_ENUMERATOR, ANCF_CONFIG_ENUMERATOR) CONFIG_COUNT };
enum param_index { ANCF_PARAMS(ANCF_PARAM_ENUMERATOR, ANCF_PARAM_ENUMERATOR) PARAM_COUNT };
enum stat_index { ANCF_STATS(ANCF_STAT_ENUMERATOR, ANCF_STAT_ENUMERATOR) STAT_COUNT };
enum integrator {
    ANCF_INTEGRATORS(ANCF_INTEGRATOR_ENUMERATOR, ANCF_INTEGRATOR_ENUMERATOR) INTEGRATOR_COUNT
};
enum reason { ANCF_REASONS(ANCF_REASON_ENUMERATOR, ANCF_REASON_ENUMERATOR) REASON_COUNT };
enum status { ANCF_STATUS(ANCF_STATUS_ENUMERATOR, ANCF_STATUS_ENUMERATOR) STATUS_COUNT };

#define ANCF_KERNEL_ENUMERATOR(NAME, STRING) KERNEL_##NAME,
#define ANCF_FOLLOWER_ENUMERATOR(NAME, STRING) FOLLOWER_##NAME,
#define ANCF_LINE_ENUMERATOR(NAME, STRING) LINE_##NAME,
#define ANCF_BODY_ENUMERATOR(NAME, STRING) BODY_##NAME,
#define ANCF_MOMENT_ENUMERATOR(NAME, STRING) MOMENT_##NAME,
#define ANCF_SERVO_ENUMERATOR(NAME, STRING) SERVO_##NAME,
#define ANCF_PROFILE_ENUMERATOR(NAME, STRING) PROFILE_##NAME,
#define ANCF_FRAME_ENUMERATOR(NAME, STRING) FRAME_##NAME,
#define ANCF_PROFILE_KIND_ENUMERATOR(NAME, STRING) PROFILE_KIND_##NAME,

enum kernel_index { ANCF_KERNELS(ANCF_KERNEL_ENUMERATOR, ANCF_KERNEL_ENUMERATOR) KERNEL_COUNT };
enum follower_field {
    ANCF_FOLLOWER(ANCF_FOLLOWER_ENUMERATOR, ANCF_FOLLOWER_ENUMERATOR) FOLLOWER_RECORD
};
enum line_field { ANCF_LINE(ANCF_LINE_ENUMERATOR, ANCF_LINE_ENUMERATOR) LINE_RECORD };
enum body_field { ANCF_BODY(ANCF_BODY_ENUMERATOR, ANCF_BODY_ENUMERATOR) BODY_RECORD };
enum moment_field { ANCF_MOMENT(ANCF_MOMENT_ENUMERATOR, ANCF_MOMENT_ENUMERATOR) MOMENT_RECORD };
enum servo_field { ANCF_SERVO(ANCF_SERVO_ENUMERATOR, ANCF_SERVO_ENUMERATOR) SERVO_RECORD };
enum profile_field { ANCF_PROFILE(ANCF_PROFILE_ENUMERATOR, ANCF_PROFILE_ENUMERATOR) PROFILE_RECORD };
enum frame_field { ANCF_FRAME(ANCF_FRAME_ENUMERATOR, ANCF_FRAME_ENUMERATOR) FRAME_RECORD };
enum profile_kind {
    ANCF_PROFILE_KINDS(ANCF_PROFILE_KIND_ENUMERATOR, ANCF_PROFILE_KIND_ENUMERATOR)
        PROFILE_KIND_COUNT
};

/* ------------------------------------------------------------------------------------------ */
/* the layout string, joined at compile time: "=" before a list's first name, "," between */

#define ANCF_FIRST_NAME(NAME, STRING) "=" STRING
#define ANCF_NEXT_NAME(NAME, STRING) "," STRING

static const char LAYOUT[] =
    "config" ANCF_CONFIG(ANCF_FIRST_NAME, ANCF_NEXT_NAME)
    ";params" ANCF_PARAMS(ANCF_FIRST_NAME, ANCF_NEXT_NAME)
    ";stats" ANCF_STATS(ANCF_FIRST_NAME, ANCF_NEXT_NAME)
    ";integrators" ANCF_INTEGRATORS(ANCF_FIRST_NAME, ANCF_NEXT_NAME)
    ";reasons" ANCF_REASONS(ANCF_FIRST_NAME, ANCF_NEXT_NAME)
    ";status" ANCF_STATUS(ANCF_FIRST_NAME, ANCF_NEXT_NAME)
    ";kernels" ANCF_KERNELS(ANCF_FIRST_NAME, ANCF_NEXT_NAME)
    ";follower" ANCF_FOLLOWER(ANCF_FIRST_NAME, ANCF_NEXT_NAME)
    ";line" ANCF_LINE(ANCF_FIRST_NAME, ANCF_NEXT_NAME)
    ";body" ANCF_BODY(ANCF_FIRST_NAME, ANCF_NEXT_NAME)
    ";moment" ANCF_MOMENT(ANCF_FIRST_NAME, ANCF_NEXT_NAME)
    ";servo" ANCF_SERVO(ANCF_FIRST_NAME, ANCF_NEXT_NAME)
    ";profile" ANCF_PROFILE(ANCF_FIRST_NAME, ANCF_NEXT_NAME)
    ";profile_kinds" ANCF_PROFILE_KINDS(ANCF_FIRST_NAME, ANCF_NEXT_NAME)
    ";frame" ANCF_FRAME(ANCF_FIRST_NAME, ANCF_NEXT_NAME);

#endif /* ANCF_STEPPER_LAYOUT_H */
