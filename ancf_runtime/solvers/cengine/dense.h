/* Dense matrices for the C stepper: plain C99, no state of the stepper.
 *
 * The inverse of a band matrix from band_factor's LU, and products with it: RK4's stages on a
 * model of up to linalg.DENSE_LIMIT unknowns multiply by M^-1 (stepper_model.h) instead of
 * solving with the LU, whose two triangular solves are a chain of dependent rows.
 */
#ifndef ANCF_DENSE_H
#define ANCF_DENSE_H

#include <stdint.h>

#include "band.h"

/* The inverse of a band matrix from band_factor's LU, dense and column-major: column j is the
 * solve of the j-th unit vector. */
static void band_inverse(const BandShape *shape, const double *ab, const int64_t *pivots,
                         int64_t upper, double *inverse)
{
    const int64_t n = shape->n;
    for (int64_t j = 0; j < n; ++j) {
        double *column = inverse + j * n;
        for (int64_t i = 0; i < n; ++i) {
            column[i] = i == j ? 1.0 : 0.0;
        }
        band_solve(shape, ab, pivots, upper, column);
    }
}

/* y = -A x for a dense column-major n x n A, column by column: no chain of dependent
 * operations (a triangular solve has one through all its rows), so it vectorizes. */
static void minus_dense_times(int64_t n, const double *restrict a, const double *restrict x,
                              double *restrict y)
{
    for (int64_t i = 0; i < n; ++i) {
        y[i] = 0.0;
    }
    for (int64_t j = 0; j < n; ++j) {
        const double *column = a + j * n, xj = x[j];
        for (int64_t i = 0; i < n; ++i) {
            y[i] -= column[i] * xj;
        }
    }
}

#endif /* ANCF_DENSE_H */
