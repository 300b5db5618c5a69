/* Surface irregularity profiles sampled on a uniform grid (docs/theory.md section 8),
 * evaluated by local cubic (4-point Lagrange) interpolation: value error O(dz^4), slope error
 * O(dz^3).
 * Samples are row-major (n_prof x n): samples[p * n + i] = r_p(z0 + i dz).  Pure C. */
#ifndef MONOSLIP_IRREGULARITY_H
#define MONOSLIP_IRREGULARITY_H

typedef struct {
    double z0, dz;         /* first station and spacing, m */
    int n, n_prof;         /* samples per profile (>= 4), number of profiles */
    const double *samples; /* n_prof x n, m */
} ms_profile_grid;

/* r[p] and dr[p] = d r_p / dz at station z for every profile (dr may be NULL).  Outside
 * [z0, z0 + (n - 1) dz] the end value is held (slope 0) and 1 is returned; otherwise 0. */
int ms_profile_eval(const ms_profile_grid *g, double z, double *r, double *dr);

/* The same for profile p alone (0 <= p < n_prof): *r, *dr (not NULL), the same numbers. */
int ms_profile_eval_one(const ms_profile_grid *g, int p, double z, double *r, double *dr);

#endif
