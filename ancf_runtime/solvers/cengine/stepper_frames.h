/* Rotated nodes of driven clamps in the C stepper: ancf_runtime/core/frames.py in C.
 *
 * A driven clamp's node keeps its slope in the rotating frame of the drive, r' = R(theta(t)) w:
 * the element coordinates are e = T(t) e_t, e_t gathered from the reduced state as always
 * (map, offset), T the identity but R(theta) on the node's slope pair. Element forces and
 * Jacobians project with T^T (T^T f, T^T K T), the mass matrix is D^T T^T M T D at t, and the
 * turning frames add the inertia D^T T^T M (2 T' v_t + T'' e_t) with T' T^T = theta' J and
 * T'' T^T = theta'' J - theta'^2 I on a pair. The machines on an element of such a node take
 * its full state (frames_full_state: e = T e_t, T v_t + T' e_t, T a_t + 2 T' v_t + T'' e_t) and
 * give back T^T f and T^T B T (frames_project_parts, also for a servo's two elements), as
 * MachineProblem does in full coordinates. With no driven clamp (frames == 0) none of this
 * runs and the stepper is the one of stepper_model.h.
 *
 * The frames array of create(): FRAME_RECORD doubles per node (the X-macro ANCF_FRAME of
 * stepper_layout.h), then for every node the slope pair (Qx, Qy) of each applied vector
 * (gravity, then the point loads) in full coordinates, which the reduced applied vectors leave
 * out: applied_force turns them with R(theta(t))^T. The works of the Python loop are products in
 * full coordinates: frames_collect keeps the full forces on the pairs for the part of them the
 * reduced product misses (frames_work_gap, frames_power_gap in stepper_machines_work.h).
 */
#ifndef ANCF_STEPPER_FRAMES_H
#define ANCF_STEPPER_FRAMES_H

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "profiles.h"
#include "stepper_layout.h"

typedef struct Frames {
    int64_t count;      /* rotated nodes */
    double *records;    /* count x FRAME_RECORD */
    double *pairs;      /* count x (1 + loads) x 2 */
    int64_t *node_of;   /* ne x 2: the node at an element's start (0) and end (1), or -1 */
    double t;           /* the time of R, first, second below */
    int valid;
    double *rotation;   /* count x 4: R(theta), row-major */
    double *first;      /* count x 4: theta' J */
    double *second;     /* count x 4: theta'' J - theta'^2 I */
    double *factors;    /* count x 4: scratch of frames_force */
    double *load_factors; /* loads: scratch of applied_force */
    int collect;          /* frames_collect and frames_applied sum the pairs' full forces */
    double *collected;    /* count x 2: those forces */
    double *mass, *mass_lu; /* D^T T^T M T D at mass_t (band) and its LU */
    int64_t *mass_pivots;
    int64_t mass_upper;
    double mass_t;
    int mass_valid, lu_valid;
} Frames;

/* R, theta' J and theta'' J - theta'^2 I of every node at t (cached by t). */
static void frames_at(Frames *fr, const double *profiles, double t)
{
    if (fr->valid && fr->t == t) {
        return;
    }
    for (int64_t j = 0; j < fr->count; ++j) {
        const int64_t index = (int64_t)fr->records[j * FRAME_RECORD + FRAME_PROFILE];
        const double *record = profiles + index * PROFILE_RECORD;
        const double theta = profile_value(profiles, record, t);
        const double rate = profile_rate(profiles, record, t);
        const double acceleration = profile_acceleration(profiles, record, t);
        const double c = cos(theta), s = sin(theta);
        double *r = fr->rotation + 4 * j, *f = fr->first + 4 * j, *g = fr->second + 4 * j;
        r[0] = c, r[1] = -s, r[2] = s, r[3] = c;
        f[0] = 0.0, f[1] = -rate, f[2] = rate, f[3] = 0.0;
        g[0] = -(rate * rate), g[1] = -acceleration, g[2] = acceleration, g[3] = -(rate * rate);
    }
    fr->t = t;
    fr->valid = 1;
}

/* p (2) = A (2 x 2) x, or A^T x with transpose. */
static void turn2(const double *a, int transpose, const double *x, double *p)
{
    if (transpose) {
        p[0] = a[0] * x[0] + a[2] * x[1];
        p[1] = a[1] * x[0] + a[3] * x[1];
    } else {
        p[0] = a[0] * x[0] + a[1] * x[1];
        p[1] = a[2] * x[0] + a[3] * x[1];
    }
}

/* e = T e_t of `count` elements from `first` (in place). */
static void frames_turn(const Frames *fr, int64_t first, int64_t count, double *e)
{
    for (int64_t b = 0; b < count; ++b) {
        for (int64_t side = 0; side < 2; ++side) {
            const int64_t j = fr->node_of[2 * (first + b) + side];
            if (j >= 0) {
                double *pair = e + b * N_DOF + 2 + 4 * side, out[2];
                turn2(fr->rotation + 4 * j, 0, pair, out);
                pair[0] = out[0], pair[1] = out[1];
            }
        }
    }
}

/* T^T B T of the (8 parts) x (8 parts) block of `parts` elements in a row (a servo's two) and
 * T^T f of their force (either NULL): the elements' pairs turned back into the drives' frames. */
static void frames_project_parts(const Frames *fr, const int64_t *elements, int64_t parts,
                                 double *force, double *block)
{
    const int64_t size = N_DOF * parts;
    for (int64_t part = 0; part < parts; ++part) {
        for (int64_t side = 0; side < 2; ++side) {
            const int64_t j = elements[part] >= 0 ? fr->node_of[2 * elements[part] + side] : -1;
            if (j < 0) {
                continue;
            }
            const double *r = fr->rotation + 4 * j;
            const int64_t p = N_DOF * part + 2 + 4 * side;
            if (force) {
                double out[2];
                turn2(r, 1, force + p, out);
                force[p] = out[0], force[p + 1] = out[1];
            }
            if (block) {
                for (int64_t c = 0; c < size; ++c) { /* rows: R^T B[pair, c] */
                    const double x[2] = {block[p * size + c], block[(p + 1) * size + c]};
                    double out[2];
                    turn2(r, 1, x, out);
                    block[p * size + c] = out[0], block[(p + 1) * size + c] = out[1];
                }
                for (int64_t i = 0; i < size; ++i) { /* columns: B[i, pair] R */
                    const double x0 = block[i * size + p], x1 = block[i * size + p + 1];
                    block[i * size + p] = x0 * r[0] + x1 * r[2];
                    block[i * size + p + 1] = x0 * r[1] + x1 * r[3];
                }
            }
        }
    }
}

/* T^T B T of an element's 8 x 8 block and T^T f of its force (either NULL). */
static void frames_project(const Frames *fr, int64_t element, double *force, double *block)
{
    frames_project_parts(fr, &element, 1, force, block);
}

/* 1 when the element holds a rotated node. */
static int frames_hold(const Frames *fr, int64_t element)
{
    return fr->node_of[2 * element] >= 0 || fr->node_of[2 * element + 1] >= 0;
}

/* With fr->collect set: collected (count x 2) += weight x the pairs of `parts` elements' force
 * in full coordinates (before frames_project), the full force on each rotated pair that a work
 * F . dQ needs beyond the reduced one (frames_work_gap, frames_power_gap). */
static void frames_collect(Frames *fr, const int64_t *elements, int64_t parts, double weight,
                           const double *force)
{
    if (!fr->collect) {
        return;
    }
    for (int64_t part = 0; part < parts; ++part) {
        for (int64_t side = 0; side < 2; ++side) {
            const int64_t j = elements[part] >= 0 ? fr->node_of[2 * elements[part] + side] : -1;
            if (j >= 0) {
                const int64_t p = N_DOF * part + 2 + 4 * side;
                fr->collected[2 * j] += weight * force[p];
                fr->collected[2 * j + 1] += weight * force[p + 1];
            }
        }
    }
}

/* block = M_e F_e (F zero but the 2 x 2 factor of each pair: `factors`, count x 4), the
 * turning frames' part of an element's matrix before frames_project. 0: no pair here. */
static int frames_right(const Frames *fr, int64_t element, const double *mass,
                        const double *factors, double *block)
{
    int any = 0;
    memset(block, 0, N_DOF * N_DOF * sizeof(double));
    for (int64_t side = 0; side < 2; ++side) {
        const int64_t j = fr->node_of[2 * element + side];
        if (j < 0) {
            continue;
        }
        any = 1;
        const double *f = factors + 4 * j;
        const int64_t p = 2 + 4 * side;
        for (int64_t i = 0; i < N_DOF; ++i) {
            const double m0 = mass[i * N_DOF + p], m1 = mass[i * N_DOF + p + 1];
            block[i * N_DOF + p] = m0 * f[0] + m1 * f[2];
            block[i * N_DOF + p + 1] = m0 * f[1] + m1 * f[3];
        }
    }
    return any;
}

/* a (8) = 2 T' v_t + T'' e_t of an element (zero but on its pairs): the frames' acceleration
 * in full coordinates, from e_t and v_t (frame coordinates, v_t gathered without offset).
 * 0: the element holds no rotated node. */
static int frames_acceleration(const Frames *fr, int64_t element, const double *et,
                               const double *vt, double *a)
{
    int any = 0;
    memset(a, 0, N_DOF * sizeof(double));
    for (int64_t side = 0; side < 2; ++side) {
        const int64_t j = fr->node_of[2 * element + side];
        if (j < 0) {
            continue;
        }
        any = 1;
        const int64_t p = 2 + 4 * side;
        double turned_v[2], turned_e[2], x[2], y[2];
        turn2(fr->rotation + 4 * j, 0, vt + p, turned_v);
        turn2(fr->rotation + 4 * j, 0, et + p, turned_e);
        turn2(fr->first + 4 * j, 0, turned_v, x);
        turn2(fr->second + 4 * j, 0, turned_e, y);
        a[p] = 2.0 * x[0] + y[0];
        a[p + 1] = 2.0 * x[1] + y[1];
    }
    return any;
}

/* v (8) = T v_t + T' e_t of an element: its full velocity (frame_velocity of frames.py). */
static void frames_velocity(const Frames *fr, int64_t element, const double *et, double *v)
{
    for (int64_t side = 0; side < 2; ++side) {
        const int64_t j = fr->node_of[2 * element + side];
        if (j < 0) {
            continue;
        }
        const int64_t p = 2 + 4 * side;
        double turned_v[2], turned_e[2], x[2];
        turn2(fr->rotation + 4 * j, 0, v + p, turned_v);
        turn2(fr->rotation + 4 * j, 0, et + p, turned_e);
        turn2(fr->first + 4 * j, 0, turned_e, x);
        v[p] = turned_v[0] + x[0];
        v[p + 1] = turned_v[1] + x[1];
    }
}

/* e = T e_t, ed = T v_t + T' e_t and edd = T a_t + 2 T' v_t + T'' e_t of an element at the
 * frames' time, in place from the gathered frame coordinates (ed, edd NULL: not wanted): the
 * full state the machines' kernels take (MachineProblem.full, full_acceleration). */
static void frames_full_state(const Frames *fr, int64_t element, double *e, double *ed,
                              double *edd)
{
    if (!frames_hold(fr, element)) {
        return;
    }
    if (edd) {
        double a[N_DOF];
        frames_acceleration(fr, element, e, ed, a);
        frames_turn(fr, element, 1, edd);
        for (int64_t i = 0; i < N_DOF; ++i) {
            edd[i] += a[i];
        }
    }
    if (ed) {
        frames_velocity(fr, element, e, ed);
    }
    frames_turn(fr, element, 1, e);
}

/* out += R(t)^T (sum of factor_k(t) Q_k) on each node's reduced slope rows: the applied
 * vectors' pairs that the reduced ones leave out (vector 0: gravity, weight `gravity`; then the
 * loads, with the factors of their profiles, records 0 .. loads - 1). */
static void frames_applied(Frames *fr, const double *profiles, int64_t loads, double t,
                           double gravity, double *out)
{
    double *factors = fr->load_factors;
    for (int64_t k = 0; k < loads; ++k) {
        factors[k] = profile_at(profiles, k, t);
    }
    frames_at(fr, profiles, t);
    for (int64_t j = 0; j < fr->count; ++j) {
        const double *pairs = fr->pairs + j * (1 + loads) * 2;
        double sum[2] = {gravity * pairs[0], gravity * pairs[1]};
        for (int64_t k = 0; k < loads; ++k) {
            sum[0] = sum[0] + factors[k] * pairs[2 * (k + 1)];
            sum[1] = sum[1] + factors[k] * pairs[2 * (k + 1) + 1];
        }
        if (fr->collect) {
            fr->collected[2 * j] += sum[0];
            fr->collected[2 * j + 1] += sum[1];
        }
        double turned[2];
        turn2(fr->rotation + 4 * j, 1, sum, turned);
        const double *record = fr->records + j * FRAME_RECORD;
        const int64_t rows[2] = {(int64_t)record[FRAME_ROW_X], (int64_t)record[FRAME_ROW_Y]};
        for (int64_t i = 0; i < 2; ++i) {
            if (rows[i] >= 0) {
                out[rows[i]] += turned[i];
            }
        }
    }
}

static void frames_destroy(Frames *fr)
{
    if (!fr) {
        return;
    }
    double *vectors[] = {fr->records, fr->pairs,  fr->rotation, fr->first,  fr->second,
                         fr->factors, fr->load_factors, fr->mass, fr->mass_lu, fr->collected};
    for (size_t k = 0; k < sizeof vectors / sizeof vectors[0]; ++k) {
        free(vectors[k]);
    }
    free(fr->node_of);
    free(fr->mass_pivots);
    free(fr);
}

/* The rotated nodes of the frames array (the layout above); NULL when out of memory. */
static Frames *frames_create(const Stepper *s, int64_t count, int64_t ne, int64_t loads,
                             const double *data)
{
    Frames *fr = calloc(1, sizeof(Frames));
    if (!fr) {
        return NULL;
    }
    const int64_t band = s->band.ldab * s->n, pairs = count * (1 + loads) * 2;
    fr->count = count;
    fr->records = calloc((size_t)(count * FRAME_RECORD), sizeof(double));
    fr->pairs = calloc((size_t)(pairs > 0 ? pairs : 1), sizeof(double));
    fr->rotation = calloc((size_t)(4 * count), sizeof(double));
    fr->first = calloc((size_t)(4 * count), sizeof(double));
    fr->second = calloc((size_t)(4 * count), sizeof(double));
    fr->factors = calloc((size_t)(4 * count), sizeof(double));
    fr->collected = calloc((size_t)(2 * count), sizeof(double));
    fr->load_factors = calloc((size_t)(loads > 0 ? loads : 1), sizeof(double));
    fr->mass = calloc((size_t)band, sizeof(double));
    fr->mass_lu = calloc((size_t)band, sizeof(double));
    fr->node_of = malloc((size_t)(2 * ne) * sizeof(int64_t));
    fr->mass_pivots = calloc((size_t)(s->n > 0 ? s->n : 1), sizeof(int64_t));
    if (!fr->records || !fr->pairs || !fr->rotation || !fr->first || !fr->second ||
        !fr->factors || !fr->collected || !fr->load_factors || !fr->mass || !fr->mass_lu || !fr->node_of ||
        !fr->mass_pivots) {
        frames_destroy(fr);
        return NULL;
    }
    memcpy(fr->records, data, (size_t)(count * FRAME_RECORD) * sizeof(double));
    memcpy(fr->pairs, data + count * FRAME_RECORD, (size_t)pairs * sizeof(double));
    for (int64_t k = 0; k < 2 * ne; ++k) {
        fr->node_of[k] = -1;
    }
    for (int64_t j = 0; j < count; ++j) {
        const double *record = fr->records + j * FRAME_RECORD;
        const int64_t elements[2] = {(int64_t)record[FRAME_ELEMENT_A],
                                     (int64_t)record[FRAME_ELEMENT_B]};
        const int64_t locals[2] = {(int64_t)record[FRAME_LOCAL_A], (int64_t)record[FRAME_LOCAL_B]};
        for (int64_t i = 0; i < 2; ++i) {
            if (elements[i] >= 0) {
                fr->node_of[2 * elements[i] + (locals[i] == 6)] = j;
            }
        }
    }
    return fr;
}

#endif /* ANCF_STEPPER_FRAMES_H */
