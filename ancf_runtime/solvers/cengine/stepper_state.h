/* The state of the C stepper: what the integrators and the driver share, whatever the model.
 *
 * The model (the ANCF beams of stepper_model.h, or the floating frame of
 * floating_frame_model.h) is behind `Model *model`; it offers the
 * integrators the problem interface of ancf_runtime/solvers/dynamics/problem.py:
 *   model_residual       r = M a + f(q, v, t), and c_a M + c_v C + c_q K into a band matrix
 *   model_acceleration   the a that zeroes the residual
 *   model_energy_residual, model_accept_energy   the energy-conserving step equations
 *   model_energies, model_applied_work, model_check   what the divergence monitor watches
 *   model_mass_times     M x, the metric of RK4's stability estimate
 * A model header defines struct Model and these functions (with model_start_energy and
 * model_destroy); its core header then includes integrators.h and stepper_driver.h (through
 * stepper_engine.h).
 */
#ifndef ANCF_STEPPER_STATE_H
#define ANCF_STEPPER_STATE_H

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "band.h"
#include "stepper_layout.h"

typedef struct Model Model;

typedef struct Stepper {
    int64_t n, max_iterations;
    BandShape band; /* of the n x n iteration matrices: bandwidths kl and ku */
    int integrator, modified, fixed, watch_energy, order;
    int64_t regrow_after, even_split;
    double p[PARAM_COUNT];
    double stats[STAT_COUNT];
    Model *model;
    double *error_scale; /* per coordinate: what a local error is measured against */
    /* Newton: the matrix is assembled into `assembly`, factored in place, swapped into `lu` */
    double *assembly, *lu;
    int64_t *assembly_pivots, *pivots;
    int64_t lu_upper;
    int lu_valid;
    double lu_h;
    double newton_eta; /* modified Newton: the last contraction rate / (1 - rate); < 0: none */
    double *newton_start; /* its start, for a retry with fresh Jacobians */
    /* the accepted state and the candidate of the last attempt */
    double *q, *v, *a, *xdd; /* xdd: the true acceleration; a: generalized-alpha's, or the
                                energy-conserving step's mean acceleration */
    double *q_c, *v_c, *a_c, *xdd_c;
    /* the local error estimate (stepper.LocalError): two velocity points and the first a */
    double error_t[2], error_t_c;
    double *error_v[2], *error_mean_c, *error_a0;
    int error_points;
    /* the divergence monitor (monitor.DivergenceMonitor) */
    double energy0, energy_previous, energy_scale, gravity0, energy_total_c, energy_scale_c;
    /* the driver's work of the applied loads, and of the damping, over the candidate step */
    double step_work, step_dissipated;
    /* RK4 stability guard: power-iteration vector, steps since the last estimate */
    double *mode, *trial;
    int64_t refresh, refresh_iterations, start_iterations, since_estimate;
    int started;
    /* scratch vectors of n */
    double *r, *f, *x, *y, *z, *mv, *k1, *k2, *k3, *k4, *v2, *v3, *v4, *stage;
} Stepper;

/* ------------------------------------------------------------------------------------------ */
/* vectors of the state */

static double *stepper_vector(int64_t n)
{
    return calloc((size_t)(n > 0 ? n : 1), sizeof(double));
}

static void copy_vector(double *to, const double *from, int64_t n)
{
    memcpy(to, from, (size_t)n * sizeof(double));
}

#endif /* ANCF_STEPPER_STATE_H */
