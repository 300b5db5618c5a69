/* Rigid multi-body vehicle (docs/theory.md section 6): mass, suspension stiffness and
 * damping, gravity and tyre rows from a flat description, by Lagrange's equations on
 *   T = sum_b 1/2 (m_b |t_b'|^2 + w_b' . I_b w_b'),
 *   U = sum_s 1/2 k_s (n_s . (D_a(P_s) - D_b(P_s)))^2,
 *   R = sum_s 1/2 c_s (n_s . (D_a'(P_s) - D_b'(P_s)))^2,
 * with the small-rotation displacement D(P) = t + w x (P - G) of a point P of a body whose
 * centre of gravity is G.
 *
 * Axes (docs/theory.md section 1): z forward (direction of travel), y up, x lateral left.
 * Each body has 6 DOFs at its centre of gravity, in this order: surge (+z), sway (+x), bounce (+y),
 * roll (about +z), pitch (about +x), yaw (about +y); w = (pitch, yaw, roll) in (x, y, z)
 * components.  Body b owns DOFs 6b .. 6b + 5.
 *
 * Flat layouts (row-major double arrays, one row per item):
 *   body   : m, Gx, Gy, Gz, Ixx, Iyy, Izz, Ixy, Iyz, Ixz            (MS_BODY_NPROP)
 *            inertia tensor entries about G in the vehicle axes (off-diagonals are tensor
 *            entries, i.e. minus the products of inertia); kg, m, kg m^2
 *   spring : Px, Py, Pz, nx, ny, nz, k, c                           (MS_SPRING_NPROP)
 *            with an int64 pair (a, b) of body indices; b = -1 means fixed ground
 *   tyre   : Px, Py, Pz, nx, ny, nz, k, c, preload                  (MS_TYRE_NPROP)
 *            with an int64 body index; n is the unit outward normal of the beam surface at the
 *            contact, the direction in which the tyre pushes the vehicle.
 * Pure C: no Python types. */
#ifndef MONOSLIP_VEHICLE_H
#define MONOSLIP_VEHICLE_H

#include <stdint.h>

#define MS_BODY_NDOF 6
#define MS_BODY_NPROP 10
#define MS_SPRING_NPROP 8
#define MS_TYRE_NPROP 9

enum { MS_SURGE, MS_SWAY, MS_BOUNCE, MS_ROLL, MS_PITCH, MS_YAW };

/* Error codes of ms_vehicle_check; *item receives the offending row. */
enum {
    MS_VEH_OK = 0,
    MS_VEH_BAD_MASS = 1,    /* mass not > 0 */
    MS_VEH_BAD_INERTIA = 2, /* inertia tensor not positive definite */
    MS_VEH_BAD_BODY = 3,    /* spring or tyre body index out of range (or a == b) */
    MS_VEH_BAD_NORMAL = 4,  /* direction not of unit length */
    MS_VEH_BAD_STIFF = 5,   /* k < 0 or c < 0 */
    MS_VEH_BAD_MASK = 6     /* keep entries not 0/1 */
};

typedef struct {
    int n_body, n_spring, n_tyre;
    const double *body;           /* n_body x MS_BODY_NPROP */
    const double *spring;         /* n_spring x MS_SPRING_NPROP */
    const int64_t *spring_bodies; /* n_spring x 2 */
    const double *tyre;           /* n_tyre x MS_TYRE_NPROP */
    const int64_t *tyre_body;     /* n_tyre */
} ms_vehicle;

/* Checks the description; returns MS_VEH_OK or an error code with *item set to the row (for
 * MS_VEH_BAD_STIFF and MS_VEH_BAD_NORMAL: springs first, then n_spring + tyre index).  keep may
 * be NULL (all DOFs kept). */
int ms_vehicle_check(const ms_vehicle *v, const int64_t *keep, int *item);

/* Number of DOFs left by keep (NULL: 6 n_body). */
int ms_vehicle_ndof(const ms_vehicle *v, const int64_t *keep);

/* Matrices on the kept DOFs (nd = ms_vehicle_ndof), row-major nd x nd, overwritten:
 *   M mass, K and C suspension (springs only), Kt and Ct tyres against a rigid ground
 *   (sum k r r^T, sum c r r^T), g gravity force per unit g (nd; -m on bounce),
 *   rows tyre rows (n_tyre x nd): n . D at each tyre's contact point,
 *   srows spring rows (n_spring x nd): n . (D_a - D_b) at each spring's point.
 * Any output except M may be NULL.  work needs 6 n_body doubles x 2.  Returns 0. */
int ms_vehicle_matrices(const ms_vehicle *v, const int64_t *keep, double *work, double *M,
                        double *K, double *C, double *Kt, double *Ct, double *g, double *rows,
                        double *srows);

#endif
