/* Time profiles in C: the value p(t) of ancf_runtime/core/profiles.py, operation by operation.
 *
 * A profile is a record of PROFILE_RECORD doubles in the profiles array (its fields are the
 * X-macro ANCF_PROFILE of stepper_layout.h); a table's (t, value) points follow the records,
 * and the record holds their offset in the array and their count. Python callables have no
 * record: a model with one runs in the Python loop (cengine/library.py says so).
 */
#ifndef ANCF_PROFILES_H
#define ANCF_PROFILES_H

#include <math.h>
#include <stdint.h>

#include "stepper_layout.h"

/* The value at time t of the profile whose record starts at `record`. */
static double profile_value(const double *profiles, const double *record, double t)
{
    const double a = record[PROFILE_A], b = record[PROFILE_B];
    const double c = record[PROFILE_C], d = record[PROFILE_D];
    const double two_pi = 6.283185307179586; /* 2 pi, as Python rounds it */
    switch ((int)record[PROFILE_KIND]) {
    case PROFILE_KIND_CONSTANT: /* a: value */
        return a;
    case PROFILE_KIND_RAMP: /* a: duration, b: value */
        if (a <= 0.0 || t >= a) {
            return b;
        }
        if (t <= 0.0) {
            return 0.0;
        }
        return b * t / a;
    case PROFILE_KIND_SPIN_UP: { /* a: rate, b: duration */
        if (b <= 0.0 || t >= b) {
            return a * (t - b / 2);
        }
        const double k = two_pi / b;
        return (a / b) * (t * t / 2 + (cos(k * t) - 1) / (k * k));
    }
    case PROFILE_KIND_HARMONIC: /* a: frequency, b: amplitude, c: phase, d: mean */
        return d + b * sin(two_pi * a * t + c);
    case PROFILE_KIND_REST_TO_REST: { /* a: size, b: duration, c: start */
        const double u = (t - c) / b;
        if (u <= 0.0) {
            return 0.0;
        }
        if (u >= 1.0) {
            return a;
        }
        return a * (u - sin(two_pi * u) / two_pi);
    }
    case PROFILE_KIND_TABLE: { /* the points at offset, count of them */
        const double *points = profiles + (int64_t)record[PROFILE_OFFSET];
        const int64_t count = (int64_t)record[PROFILE_COUNT];
        if (t <= points[0]) {
            return points[1];
        }
        if (t >= points[2 * (count - 1)]) {
            return points[2 * count - 1];
        }
        int64_t k = 0; /* the last point with t_k <= t (bisect_right - 1) */
        int64_t high = count - 1;
        while (high - k > 1) {
            const int64_t middle = (k + high) / 2;
            if (points[2 * middle] <= t) {
                k = middle;
            } else {
                high = middle;
            }
        }
        const double t0 = points[2 * k], v0 = points[2 * k + 1];
        const double slope = (points[2 * k + 3] - v0) / (points[2 * k + 2] - t0);
        return v0 + slope * (t - t0);
    }
    default: /* PROFILE_KIND_NONE: a constant load */
        return 1.0;
    }
}

/* The rate dp/dt at time t (ancf_runtime/core/profiles.py's evaluate()[1]). */
static double profile_rate(const double *profiles, const double *record, double t)
{
    const double a = record[PROFILE_A], b = record[PROFILE_B];
    const double c = record[PROFILE_C];
    const double two_pi = 6.283185307179586;
    switch ((int)record[PROFILE_KIND]) {
    case PROFILE_KIND_RAMP:
        return (a <= 0.0 || t >= a || t <= 0.0) ? 0.0 : b / a;
    case PROFILE_KIND_SPIN_UP: {
        if (b <= 0.0 || t >= b) {
            return a;
        }
        const double k = two_pi / b;
        return (a / b) * (t - sin(k * t) / k);
    }
    case PROFILE_KIND_HARMONIC: {
        const double omega = two_pi * a;
        return b * omega * cos(omega * t + c);
    }
    case PROFILE_KIND_REST_TO_REST: {
        const double u = (t - c) / b;
        return (u <= 0.0 || u >= 1.0) ? 0.0 : a / b * (1 - cos(two_pi * u));
    }
    case PROFILE_KIND_TABLE: {
        const double *points = profiles + (int64_t)record[PROFILE_OFFSET];
        const int64_t count = (int64_t)record[PROFILE_COUNT];
        if (t <= points[0] || t >= points[2 * (count - 1)]) {
            return 0.0;
        }
        int64_t k = 0, high = count - 1;
        while (high - k > 1) {
            const int64_t middle = (k + high) / 2;
            if (points[2 * middle] <= t) {
                k = middle;
            } else {
                high = middle;
            }
        }
        return (points[2 * k + 3] - points[2 * k + 1]) / (points[2 * k + 2] - points[2 * k]);
    }
    default: /* constant, none */
        return 0.0;
    }
}

/* The second derivative d2p/dt2 at time t (profiles.py's evaluate()[2]): what a driven
 * clamp's frame needs (the angular acceleration). */
static double profile_acceleration(const double *profiles, const double *record, double t)
{
    (void)profiles;
    const double a = record[PROFILE_A], b = record[PROFILE_B];
    const double c = record[PROFILE_C];
    const double two_pi = 6.283185307179586;
    switch ((int)record[PROFILE_KIND]) {
    case PROFILE_KIND_SPIN_UP: {
        if (b <= 0.0 || t >= b) {
            return 0.0;
        }
        const double k = two_pi / b;
        return (a / b) * (1 - cos(k * t));
    }
    case PROFILE_KIND_HARMONIC: {
        const double omega = two_pi * a;
        return -b * omega * omega * sin(omega * t + c);
    }
    case PROFILE_KIND_REST_TO_REST: {
        const double u = (t - c) / b;
        return (u <= 0.0 || u >= 1.0) ? 0.0 : a * two_pi / (b * b) * sin(two_pi * u);
    }
    default: /* constant, ramp, table (piecewise linear), none */
        return 0.0;
    }
}

/* The value of profile number `index` (its record in the profiles array). */
static double profile_at(const double *profiles, int64_t index, double t)
{
    return profile_value(profiles, profiles + index * PROFILE_RECORD, t);
}

/* The rate of profile number `index`. */
static double profile_rate_at(const double *profiles, int64_t index, double t)
{
    return profile_rate(profiles, profiles + index * PROFILE_RECORD, t);
}

#endif /* ANCF_PROFILES_H */
