/* The machines' energies and works (stepper_machines.h): the bodies' kinetic and gravity
 * energy, the work of the follower and local distributed loads, the moments and the servo
 * springs, the damping's dissipated work, and the corrections that driven clamps' turning
 * nodes add to them. Included by stepper_machines.h after its forces, whose types and
 * helpers it uses; it mirrors the works of solvers/dynamics/machines.py.
 */
#ifndef ANCF_STEPPER_MACHINES_WORK_H
#define ANCF_STEPPER_MACHINES_WORK_H

/* Kinetic and gravity energy of the bodies at (x, v, t). */
static void machines_energies(Stepper *s, const double *x, const double *v, double t,
                              double *kinetic, double *gravity)
{
    const Model *m = s->model;
    const Machines *ms = m->machines;
    *kinetic = *gravity = 0.0;
    for (int64_t k = 0; k < ms->bodies; ++k) {
        const double *record = ms->body_data + k * BODY_RECORD;
        const int64_t element = (int64_t)record[BODY_ELEMENT];
        double e[N_DOF], ed[N_DOF], energy[5];
        machine_state(m, element, t, x, v, NULL, e, ed, NULL);
        ms->energy(1, e, ed, record + BODY_POSITION, m->length + element, record + BODY_MASS,
                   record + BODY_INERTIA, record + BODY_OFFSET_T, record + BODY_OFFSET_N,
                   &ms->gravity_x, &ms->gravity_y, energy);
        *kinetic += energy[0];
        *gravity += energy[1];
    }
}

/* Works with driven clamps. The reduced f = D^T T(tau)^T F of a full force F at the frames of
 * tau misses, in f . (q1 - q0), the turning of the rotated pairs: F . (Q1 - Q0) is that plus
 * sum_j F_j . (R1 w1 - R0 w0 - R_tau (w1 - w0)) (w_j a node's pair in its drive's frame), and
 * F . V = f . v + sum_j F_j . (T' q_t)_j. The F_j are collected while the forces are summed
 * (frames_collect, frames_applied) between frames_gather_start and the gaps below. */

/* The pair w of rotated node j in its drive's frame at the reduced state x. */
static void frames_pair(const Model *m, int64_t j, const double *x, double *w)
{
    const double *record = m->frames->records + j * FRAME_RECORD;
    const int64_t slot =
        (int64_t)record[FRAME_ELEMENT_A] * N_DOF + (int64_t)record[FRAME_LOCAL_A];
    for (int64_t i = 0; i < 2; ++i) {
        const int64_t row = m->map[slot + i];
        w[i] = (row >= 0 ? x[row] : 0.0) + m->offset[slot + i];
    }
}

/* Starts collecting the full forces on the rotated pairs (none without driven clamps). */
static void frames_gather_start(const Model *m)
{
    if (m->frames) {
        memset(m->frames->collected, 0, (size_t)(2 * m->frames->count) * sizeof(double));
        m->frames->collect = 1;
    }
}

/* sum_j F_j . (R1 w1 - R0 w0 - R_tau (w1 - w0)) of the collected F_j; stops collecting. */
static double frames_work_gap(const Model *m, const double *q0, double t0, const double *q1,
                              double t1, double tau)
{
    Frames *fr = m->frames;
    if (!fr) {
        return 0.0;
    }
    fr->collect = 0;
    double gap = 0.0;
    for (int64_t j = 0; j < fr->count; ++j) {
        double w0[2], w1[2], dw[2], p0[2], p1[2], pt[2];
        frames_pair(m, j, q0, w0);
        frames_pair(m, j, q1, w1);
        dw[0] = w1[0] - w0[0], dw[1] = w1[1] - w0[1];
        frames_at(fr, m->profiles, t0);
        turn2(fr->rotation + 4 * j, 0, w0, p0);
        frames_at(fr, m->profiles, t1);
        turn2(fr->rotation + 4 * j, 0, w1, p1);
        frames_at(fr, m->profiles, tau);
        turn2(fr->rotation + 4 * j, 0, dw, pt);
        const double *c = fr->collected + 2 * j;
        gap += c[0] * (p1[0] - p0[0] - pt[0]) + c[1] * (p1[1] - p0[1] - pt[1]);
    }
    return gap;
}

/* sum_j F_j . (T' q_t)_j of the collected F_j at the state x at t; stops collecting. */
static double frames_power_gap(const Model *m, const double *x, double t)
{
    Frames *fr = m->frames;
    if (!fr) {
        return 0.0;
    }
    fr->collect = 0;
    frames_at(fr, m->profiles, t);
    double gap = 0.0;
    for (int64_t j = 0; j < fr->count; ++j) {
        double w[2], turned[2], rate[2];
        frames_pair(m, j, x, w);
        turn2(fr->rotation + 4 * j, 0, w, turned);
        turn2(fr->first + 4 * j, 0, turned, rate);
        gap += fr->collected[2 * j] * rate[0] + fr->collected[2 * j + 1] * rate[1];
    }
    return gap;
}

/* Work of the follower and local distributed loads, the moments and the servo springs over a
 * step (trapezoidal rule, F . (Q1 - Q0) in full coordinates as the Python loop sums it). */
static double machines_work(Stepper *s, const double *q0, double t0, const double *q1, double t1)
{
    const Machines *ms = s->model->machines;
    if (ms->followers == 0 && ms->line_elements == 0 && ms->moments == 0 && ms->servos == 0) {
        return 0.0;
    }
    const Model *m = s->model;
    double sum = 0.0;
    for (int side = 0; side < 2; ++side) {
        memset(ms->work, 0, (size_t)s->n * sizeof(double));
        frames_gather_start(m);
        machines_configuration(s, side ? q1 : q0, side ? t1 : t0, 0, ms->work, NULL);
        sum += frames_work_gap(m, q0, t0, q1, t1, side ? t1 : t0);
        for (int64_t i = 0; i < s->n; ++i) {
            sum += ms->work[i] * (q1[i] - q0[i]);
        }
    }
    return -0.5 * sum;
}

/* Work of the damping forces over a step: at the midpoint (energy-conserving), or by the
 * trapezoidal rule over its ends (MachineProblem.dissipated_work, in full coordinates). */
static double machines_dissipated(Stepper *s, const double *q0, const double *v0,
                                  const double *q1, const double *v1, double t0, double t1)
{
    const Model *m = s->model;
    Machines *ms = m->machines;
    if (!ms->damped && ms->mass_damping <= 0.0 && !ms->servo_dampers) {
        return 0.0;
    }
    const int64_t n = s->n;
    const double h = t1 - t0;
    double *force = ms->a_mid; /* free outside the step equations */
    if (ms->midpoint_work) {
        for (int64_t i = 0; i < n; ++i) {
            ms->q_mid[i] = 0.5 * (q0[i] + q1[i]);
            ms->v_mid[i] = (q1[i] - q0[i]) / h;
            force[i] = 0.0;
        }
        frames_gather_start(m);
        machines_dynamic(s, ms->q_mid, ms->v_mid, NULL, 0.5 * (t0 + t1), NULL, 1.0, force, NULL);
        double sum = frames_work_gap(m, q0, t0, q1, t1, 0.5 * (t0 + t1));
        for (int64_t i = 0; i < n; ++i) {
            sum += force[i] * (q1[i] - q0[i]);
        }
        return sum;
    }
    double total = 0.0;
    const double *states[2][2] = {{q0, v0}, {q1, v1}};
    for (int side = 0; side < 2; ++side) {
        memset(force, 0, (size_t)n * sizeof(double));
        frames_gather_start(m);
        machines_dynamic(s, states[side][0], states[side][1], NULL, side ? t1 : t0, NULL, 1.0,
                         force, NULL);
        total += dot(force, states[side][1], n) + frames_power_gap(m, states[side][0],
                                                                   side ? t1 : t0);
    }
    return 0.5 * h * total;
}

#endif /* ANCF_STEPPER_MACHINES_WORK_H */
