/* Tyre-beam point contact (docs/theory.md section 7).
 *
 * Beam side.  At a contact point P = (xp, yp) of the section, in an element of length l at
 * local coordinate xi, the surface displacement along the unit outward normal n = (nx, ny) of
 * the beam surface is, with the twist lever arms about the reference (twist) axis
 * (x_ref, y_ref) of the section (rotation tz about z takes x to y):
 *   u_x = w - (yp - y_ref) tz,    u_y = v + (xp - x_ref) tz,
 *   n . u = nx u_x + ny u_y = row . qe,
 * qe the element DOFs (tz interpolated as the element kind s->kind says); drow = d(row)/dz gives
 * the convective rate V d/dz of a contact that moves at speed V.
 *
 * Tyre.  Deformation (compression positive)
 *   delta = n . u_beam(P) - vehicle_row . q_v + r(z_tyre),
 * with r the surface irregularity (positive: the surface stands out along n).  Force on the
 * tyre's compression  f = preload + k delta + c delta' ; on the beam -f n at P, on the vehicle
 * +f along n through vehicle_row.  A tyre whose force would be tensile (f < 0) has lost
 * contact: it is flagged, and if it is unilateral its force is 0.
 * Pure C: no Python types. */
#ifndef MONOSLIP_CONTACT_H
#define MONOSLIP_CONTACT_H

#include <stdint.h>

#include "element.h"

/* Rows (length MS_ELEM_NDOF, overwritten) for one contact point; drow may be NULL. */
void ms_contact_beam_row(const ms_section *s, double l, double xi, double xp, double yp, double nx,
                         double ny, double *row, double *drow);

/* The same in two parts: the shape rows of v, w, tz and their z-derivatives at xi of an element
 * of length l (MS_SH_N rows of MS_ELEM_NDOF, in the order of the enum), which every contact
 * point at that station shares, and the rows of one point from them (the arithmetic of
 * ms_contact_beam_row, which calls these two). */
enum { MS_SH_V, MS_SH_DV, MS_SH_W, MS_SH_DW, MS_SH_TZ, MS_SH_DTZ, MS_SH_N };
void ms_contact_beam_shapes(const ms_section *s, double l, double xi, double *shapes);
void ms_contact_row_from_shapes(const ms_section *s, const double *shapes, double xp, double yp,
                                double nx, double ny, double *row, double *drow);

/* Forces of n tyres: f[i] = preload + k delta + c ddelta, lost[i] = 1 where that is < 0 (then
 * f[i] = 0 if unilateral[i]).  Returns the number of tyres that lost contact. */
int ms_tyre_forces(int n, const double *k, const double *c, const double *preload,
                   const int64_t *unilateral, const double *delta, const double *ddelta, double *f,
                   int64_t *lost);

#endif
