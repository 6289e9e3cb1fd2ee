/* Vectors and band matrices for the C stepper: plain C99, no state of the stepper.
 *
 * Band matrices use the LAPACK layout of gbtrf: entry (i, j) of an n x n matrix with kl
 * sub- and ku superdiagonals is at kv + i - j + j ldab (band_slot), with kv = kl + ku and
 * ldab = 2 kl + ku + 1; the kl rows above the band take the fill-in of the LU, which is
 * gbtf2's (partial pivoting), solved as gbtrs does.
 */
#ifndef ANCF_BAND_H
#define ANCF_BAND_H

#include <math.h>
#include <stdint.h>

/* ------------------------------------------------------------------------------------------ */
/* vectors */

static int all_finite(const double *x, int64_t n)
{
    for (int64_t i = 0; i < n; ++i) {
        if (!isfinite(x[i])) {
            return 0;
        }
    }
    return 1;
}

static double max_abs(const double *x, int64_t n)
{
    double m = 0.0;
    for (int64_t i = 0; i < n; ++i) {
        if (fabs(x[i]) > m) {
            m = fabs(x[i]);
        }
    }
    return m;
}

static double dot(const double *x, const double *y, int64_t n)
{
    double sum = 0.0;
    for (int64_t i = 0; i < n; ++i) {
        sum += x[i] * y[i];
    }
    return sum;
}

static int64_t min64(int64_t a, int64_t b)
{
    return a < b ? a : b;
}

static int64_t max64(int64_t a, int64_t b)
{
    return a > b ? a : b;
}

/* ------------------------------------------------------------------------------------------ */
/* band matrices (LAPACK gbtrf layout) */

typedef struct {
    int64_t n, kl, ku; /* order, lower and upper bandwidth */
    int64_t kv, ldab;  /* kl + ku; the leading dimension 2 kl + ku + 1 */
} BandShape;

static BandShape band_shape(int64_t n, int64_t kl, int64_t ku)
{
    BandShape shape;
    shape.n = n;
    shape.kl = kl;
    shape.ku = ku;
    shape.kv = kl + ku;
    shape.ldab = 2 * kl + ku + 1;
    return shape;
}

static int64_t band_slot(const BandShape *shape, int64_t i, int64_t j)
{
    return shape->kv + i - j + j * shape->ldab;
}

/* LU with partial pivoting of a band matrix in place (LAPACK gbtf2); 0, or the 1-based
 * column of an exactly zero pivot. *upper is the upper bandwidth of U: ku, up to kl + ku when
 * row interchanges fill in. */
static int64_t band_factor(const BandShape *shape, double *ab, int64_t *pivots, int64_t *upper)
{
    const int64_t n = shape->n, kl = shape->kl, ku = shape->ku, kv = shape->kv, ld = shape->ldab;
    for (int64_t j = ku + 1; j < kv && j < n; ++j) {
        for (int64_t i = kv - j; i < kl; ++i) {
            ab[i + j * ld] = 0.0;
        }
    }
    int64_t ju = 0;
    *upper = 0;
    for (int64_t j = 0; j < n; ++j) {
        double *column = ab + j * ld;
        if (j + kv < n) {
            for (int64_t i = 0; i < kl; ++i) {
                ab[i + (j + kv) * ld] = 0.0;
            }
        }
        const int64_t km = min64(kl, n - 1 - j);
        int64_t jp = 0;
        double largest = fabs(column[kv]);
        for (int64_t i = 1; i <= km; ++i) {
            if (fabs(column[kv + i]) > largest) {
                largest = fabs(column[kv + i]);
                jp = i;
            }
        }
        pivots[j] = j + jp;
        if (column[kv + jp] == 0.0) {
            return j + 1;
        }
        ju = max64(ju, min64(j + ku + jp, n - 1));
        *upper = max64(*upper, ju - j);
        if (jp != 0) {
            for (int64_t c = 0; c <= ju - j; ++c) {
                const int64_t stride = c * (ld - 1);
                const double swap = column[kv + jp + stride];
                column[kv + jp + stride] = column[kv + stride];
                column[kv + stride] = swap;
            }
        }
        if (km > 0) {
            const double inverse = 1.0 / column[kv];
            for (int64_t i = 1; i <= km; ++i) {
                column[kv + i] *= inverse;
            }
            for (int64_t c = 1; c <= ju - j; ++c) {
                double *target = ab + (j + c) * ld;
                const double y = target[kv - c];
                if (y != 0.0) {
                    for (int64_t i = 1; i <= km; ++i) {
                        target[kv + i - c] = target[kv + i - c] - column[kv + i] * y;
                    }
                }
            }
        }
    }
    return 0;
}

/* b = A^-1 b from band_factor's LU (LAPACK gbtrs, no transpose); the back substitution
 * skips the rows of U above its upper bandwidth, which hold zeros. */
static void band_solve(const BandShape *shape, const double *ab, const int64_t *pivots,
                       int64_t upper, double *b)
{
    const int64_t n = shape->n, kl = shape->kl, kv = shape->kv, ld = shape->ldab;
    if (kl > 0) {
        for (int64_t j = 0; j < n - 1; ++j) {
            const int64_t lm = min64(kl, n - 1 - j), l = pivots[j];
            if (l != j) {
                const double swap = b[l];
                b[l] = b[j];
                b[j] = swap;
            }
            const double bj = b[j];
            for (int64_t i = 1; i <= lm; ++i) {
                b[j + i] = b[j + i] - ab[kv + i + j * ld] * bj;
            }
        }
    }
    for (int64_t j = n - 1; j >= 0; --j) {
        if (b[j] != 0.0) {
            b[j] /= ab[kv + j * ld];
            const double bj = b[j];
            for (int64_t i = j - 1; i >= max64(0, j - upper); --i) {
                b[i] = b[i] - bj * ab[kv + i - j + j * ld];
            }
        }
    }
}

#endif /* ANCF_BAND_H */
