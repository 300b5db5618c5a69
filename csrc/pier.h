/* The pier: a straight vertical 3-D Euler-Bernoulli beam-column element (axial, bending in
 * the two vertical planes, Saint-Venant torsion) with consistent mass.
 *
 * Global axes as the track beam's: x lateral (left), y up (the pier axis), z along the
 * line.  Each of the two nodes (0: bottom, 1: top) carries ux, uy, uz, rx, ry, rz
 * (displacements [m], rotations [rad] about +x, +y, +z); local DOF a = 6 node + component.
 * Bending in the x-y plane (sway ux) has slope dux/dy = -rz and uses EIz = E int x^2 dA;
 * bending in the z-y plane (sway uz) has slope duz/dy = +rx and uses EIx = E int z^2 dA.
 * Torsion about y: GJ, mass rho Ip.  Pure C: no Python types. */
#ifndef MONOSLIP_PIER_H
#define MONOSLIP_PIER_H

#define MS_PIER_NDOF 12

/* Flat property vector: EA [N], EIz [N m^2] (sway in x), EIx [N m^2] (sway in z),
 * GJ [N m^2], rhoA [kg/m], rhoIp [kg m] (polar, torsional inertia). */
enum { MS_PIER_EA, MS_PIER_EIZ, MS_PIER_EIX, MS_PIER_GJ, MS_PIER_RHOA, MS_PIER_RHOIP };
#define MS_PIER_NPROP 6

/* Stiffness K and consistent mass M (12 x 12, row-major, symmetric) of one pier element of
 * length L [m].  Returns 0, or -1 when L or a property is not finite and positive
 * (rhoIp may be 0). */
int ms_pier_matrices(const double *props, double L, double *K, double *M);

#endif
