/* The ANCF model's terms of driven clamps' rotated nodes (stepper_frames.h), included by
 * stepper_model.h after its element loops: the mass at t, the inertia of the turning frames,
 * and the energy-conserving step of AncfProblem._rotating_energy_residual
 * (ancf_runtime/solvers/dynamics/problem.py), which they mirror.
 */
#ifndef ANCF_STEPPER_FRAMES_MODEL_H
#define ANCF_STEPPER_FRAMES_MODEL_H

/* D^T T^T M T D at t in the band layout (assembled once per t, in element order). */
static const double *frames_mass(const Stepper *s, double t)
{
    const Model *m = s->model;
    Frames *fr = m->frames;
    if (fr->mass_valid && fr->mass_t == t) {
        return fr->mass;
    }
    frames_at(fr, m->profiles, t);
    memset(fr->mass, 0, (size_t)(s->band.ldab * s->n) * sizeof(double));
    double block[N_DOF * N_DOF];
    for (int64_t k = 0; k < m->ne; ++k) {
        const int64_t *rows = m->map + k * N_DOF;
        memcpy(block, m->element_mass + k * N_DOF * N_DOF, sizeof block);
        frames_project(fr, k, NULL, block);
        for (int64_t d = 0; d < N_DOF; ++d) {
            for (int64_t c = 0; c < N_DOF; ++c) {
                if (rows[d] >= 0 && rows[c] >= 0) {
                    fr->mass[band_slot(&s->band, rows[d], rows[c])] += block[d * N_DOF + c];
                }
            }
        }
    }
    fr->mass_t = t;
    fr->mass_valid = 1;
    fr->lu_valid = 0;
    return fr->mass;
}

/* The LU of the mass at t; 1 when it is singular. */
static int frames_mass_lu(Stepper *s, double t)
{
    Frames *fr = s->model->frames;
    frames_mass(s, t);
    if (!fr->lu_valid) {
        memcpy(fr->mass_lu, fr->mass, (size_t)(s->band.ldab * s->n) * sizeof(double));
        s->stats[STAT_FACTORIZATIONS] += 1.0;
        if (band_factor(&s->band, fr->mass_lu, fr->mass_pivots, &fr->mass_upper) != 0) {
            return 1;
        }
        fr->lu_valid = 1;
    }
    return 0;
}

/* y = M(t) x, or matrix = c M(t) in the band rows (the mass of the current frames). */
static void frames_mass_times(const Stepper *s, double t, const double *x, double *y)
{
    const double *mass = frames_mass(s, t);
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

static void frames_scaled_mass(const Stepper *s, double t, double c, double *matrix)
{
    const double *mass = frames_mass(s, t);
    for (int64_t j = 0; j < s->n; ++j) {
        const double *column = mass + j * s->band.ldab;
        double *out = matrix + j * s->band.ldab;
        for (int64_t i = s->band.kl; i < s->band.ldab; ++i) {
            out[i] = c * column[i];
        }
    }
}

/* r += D^T T^T M (2 T' D v + T'' q_t) (frame_force); with coefficients, matrix += c_v and c_q
 * times its derivatives, D^T T^T M (2 c_v T' + c_q T'') D (frame_matrix). */
static void frames_force(Stepper *s, const double *q, const double *v, double t,
                         const double *coefficients, double *r, double *matrix)
{
    const Model *m = s->model;
    Frames *fr = m->frames;
    frames_at(fr, m->profiles, t);
    double *factor = fr->factors;
    if (matrix) {
        for (int64_t j = 0; j < fr->count; ++j) {
            for (int64_t i = 0; i < 4; ++i) {
                factor[4 * j + i] = 2.0 * coefficients[1] * fr->first[4 * j + i] +
                                    coefficients[2] * fr->second[4 * j + i];
            }
        }
    }
    double et[N_DOF], vt[N_DOF], a[N_DOF], f[N_DOF], block[N_DOF * N_DOF];
    const double zero[N_DOF] = {0.0};
    for (int64_t k = 0; k < m->ne; ++k) {
        if (!frames_hold(fr, k)) {
            continue;
        }
        const double *mass = m->element_mass + k * N_DOF * N_DOF;
        gather(m, k, 1, q, et);
        gather_rates(m, k, 1, v, vt);
        frames_acceleration(fr, k, et, vt, a);
        for (int64_t i = 0; i < N_DOF; ++i) {
            double sum = 0.0;
            for (int64_t j = 0; j < N_DOF; ++j) {
                sum += mass[i * N_DOF + j] * a[j];
            }
            f[i] = sum;
        }
        frames_project(fr, k, f, NULL);
        scatter(s, m->map + k * N_DOF, f, NULL, 1.0, r, NULL);
        if (matrix) {
            frames_right(fr, k, mass, factor, block);
            frames_project(fr, k, NULL, block);
            scatter(s, m->map + k * N_DOF, zero, block, 1.0, r, matrix);
        }
    }
}

/* The energy-conserving step with turning frames (AncfProblem._rotating_energy_residual):
 *   r = 2 D^T T_m^T [ M (V1 - V0)/h + g - Q_applied(t_m) ],  V_i = T_i D v_i + T_i' q_t,i,
 * v1 = 2 (q1 - q0)/h - v0, g the element-wise discrete gradient between e0 = T0 q_t,0 and
 * e1 = T1 q_t,1, and the matrix 2 D^T T_m^T [ M ((2/h) T1 + T1')/h + dg/de1 T1 ] D. */
static void frames_energy_residual(Stepper *s, const double *q0, const double *v0,
                                   const double *q1, double t, double h, double *r,
                                   double *matrix)
{
    Model *m = s->model;
    Frames *fr = m->frames;
    const int64_t n = s->n;
    const double t1 = t + h, t_mid = t + 0.5 * h;
    s->stats[STAT_FORCE_EVALUATIONS] += 1.0;
    if (matrix) {
        s->stats[STAT_JACOBIAN_EVALUATIONS] += 1.0;
        memset(matrix, 0, (size_t)(s->band.ldab * n) * sizeof(double));
    }
    double *g = s->f, *v1 = s->x;
    memset(g, 0, (size_t)n * sizeof(double));
    for (int64_t i = 0; i < n; ++i) {
        v1[i] = 2.0 * (q1[i] - q0[i]) / h - v0[i];
    }
    for (int64_t k = 0; k < m->ne; ++k) {
        const double *mass = m->element_mass + k * N_DOF * N_DOF;
        const double *length = m->length + k, *youngs = m->youngs_modulus + k;
        const double *area = m->area + k, *inertia = m->second_moment + k;
        const double *extra = m->extra + k * m->extras;
        double e0[N_DOF], e1[N_DOF], mid[N_DOF], rate0[N_DOF], rate1[N_DOF];
        double g_mid[N_DOF], g1[N_DOF], h_mid[N_DOF * N_DOF], energy[2];
        const int hit = frames_hold(fr, k);
        gather(m, k, 1, q0, e0);
        gather(m, k, 1, q1, e1);
        gather_rates(m, k, 1, v0, rate0);
        gather_rates(m, k, 1, v1, rate1);
        if (hit) {
            frames_at(fr, m->profiles, t);
            frames_velocity(fr, k, e0, rate0); /* V0 (e0 still in the frames) */
            frames_turn(fr, k, 1, e0);
            frames_at(fr, m->profiles, t1);
            frames_velocity(fr, k, e1, rate1);
            frames_turn(fr, k, 1, e1);
        }
        for (int64_t i = 0; i < N_DOF; ++i) {
            mid[i] = 0.5 * (e0[i] + e1[i]);
        }
        element_force(1, mid, length, youngs, area, inertia, extra, g_mid,
                      matrix ? h_mid : NULL);
        element_force(1, e1, length, youngs, area, inertia, extra, g1, NULL);
        element_energy(1, e1, length, youngs, area, inertia, extra, energy);
        m->energy1[k] = energy[0] + energy[1];
        double d[N_DOF], wd[N_DOF], ge[N_DOF], dv[N_DOF], block[N_DOF * N_DOF];
        for (int64_t i = 0; i < N_DOF; ++i) {
            d[i] = e1[i] - e0[i];
            dv[i] = (rate1[i] - rate0[i]) / h;
        }
        discrete_gradient(mass, d, g_mid, h_mid, g1, m->energy1[k] - m->energy0[k], wd, ge,
                          matrix ? block : NULL);
        for (int64_t i = 0; i < N_DOF; ++i) { /* + M (V1 - V0) / h, the inertia of the step */
            double sum = 0.0;
            for (int64_t j = 0; j < N_DOF; ++j) {
                sum += mass[i * N_DOF + j] * dv[j];
            }
            ge[i] += sum;
        }
        if (matrix) {
            for (int64_t i = 0; i < N_DOF * N_DOF; ++i) {
                block[i] += (2.0 / (h * h)) * mass[i];
            }
            /* the columns of the pairs times R1 (and the M T1' / h part), in the frames at t1 */
            for (int64_t side = 0; side < 2 && hit; ++side) {
                const int64_t j = fr->node_of[2 * k + side];
                if (j < 0) {
                    continue;
                }
                const double *rot = fr->rotation + 4 * j, *first = fr->first + 4 * j;
                double rate[4]; /* T1' on the pair: theta' J R1 */
                rate[0] = first[0] * rot[0] + first[1] * rot[2];
                rate[1] = first[0] * rot[1] + first[1] * rot[3];
                rate[2] = first[2] * rot[0] + first[3] * rot[2];
                rate[3] = first[2] * rot[1] + first[3] * rot[3];
                const int64_t p = 2 + 4 * side;
                for (int64_t i = 0; i < N_DOF; ++i) {
                    const double x0 = block[i * N_DOF + p], x1 = block[i * N_DOF + p + 1];
                    const double m0 = mass[i * N_DOF + p] / h, m1 = mass[i * N_DOF + p + 1] / h;
                    block[i * N_DOF + p] = x0 * rot[0] + x1 * rot[2] + m0 * rate[0] + m1 * rate[2];
                    block[i * N_DOF + p + 1] =
                        x0 * rot[1] + x1 * rot[3] + m0 * rate[1] + m1 * rate[3];
                }
            }
        }
        /* rows into the midpoint frames: T_m^T (a row turn only) */
        if (hit) {
            frames_at(fr, m->profiles, t_mid);
        }
        for (int64_t side = 0; side < 2 && hit; ++side) {
            const int64_t j = fr->node_of[2 * k + side];
            if (j < 0) {
                continue;
            }
            const double *rot = fr->rotation + 4 * j;
            const int64_t p = 2 + 4 * side;
            double out[2];
            turn2(rot, 1, ge + p, out);
            ge[p] = out[0], ge[p + 1] = out[1];
            if (matrix) {
                for (int64_t col = 0; col < N_DOF; ++col) {
                    const double x[2] = {block[p * N_DOF + col], block[(p + 1) * N_DOF + col]};
                    turn2(rot, 1, x, out);
                    block[p * N_DOF + col] = out[0], block[(p + 1) * N_DOF + col] = out[1];
                }
            }
        }
        scatter(s, m->map + k * N_DOF, ge, matrix ? block : NULL, 2.0, g, matrix);
    }
    if (m->machines) { /* the machines at the midpoint (MachineProblem.energy_residual) */
        Machines *ms = m->machines;
        for (int64_t i = 0; i < n; ++i) {
            ms->q_mid[i] = 0.5 * (q0[i] + q1[i]);
            ms->v_mid[i] = (q1[i] - q0[i]) / h;
            ms->a_mid[i] = (2.0 / (h * h)) * (q1[i] - q0[i] - h * v0[i]);
        }
        const double coefficients[3] = {4.0 / (h * h), 2.0 / h, 1.0};
        machines_configuration(s, ms->q_mid, t_mid, 1, g, matrix);
        machines_dynamic(s, ms->q_mid, ms->v_mid, ms->a_mid, t_mid, matrix ? coefficients : NULL,
                         1.0, g, matrix);
    }
    applied_force(s, t_mid, 1, m->applied);
    for (int64_t i = 0; i < n; ++i) {
        r[i] = 2.0 * (g[i] - m->applied[i]);
    }
    m->t_energy1 = t1;
}

#endif /* ANCF_STEPPER_FRAMES_MODEL_H */
