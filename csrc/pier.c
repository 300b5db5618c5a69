/* Pier beam-column element (pier.h). */
#include "pier.h"

#include <math.h>
#include <string.h>

/* Add the 2 x 2 bar matrix s [1 -1; -1 1] (stiffness) or s [2 1; 1 2] (mass) on component c. */
static void add_bar(double *A, int c, double s, int mass)
{
    const int d[2] = {c, 6 + c};
    for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b) {
            const double v = mass ? (a == b ? 2.0 : 1.0) : (a == b ? 1.0 : -1.0);
            A[d[a] * MS_PIER_NDOF + d[b]] += s * v;
        }
}

/* Add the Hermite bending matrices of one plane: displacement component cu, rotation
 * component cr whose value is sign * slope.  K: EI / L^3 [12 6L -12 6L; ...],
 * M: rhoA L / 420 [156 22L 54 -13L; ...] over (u0, slope0, u1, slope1). */
static void add_bending(double *K, double *M, int cu, int cr, double sign, double EI, double rhoA,
                        double L)
{
    const double k[4][4] = {{12.0, 6.0 * L, -12.0, 6.0 * L},
                            {6.0 * L, 4.0 * L * L, -6.0 * L, 2.0 * L * L},
                            {-12.0, -6.0 * L, 12.0, -6.0 * L},
                            {6.0 * L, 2.0 * L * L, -6.0 * L, 4.0 * L * L}};
    const double m[4][4] = {{156.0, 22.0 * L, 54.0, -13.0 * L},
                            {22.0 * L, 4.0 * L * L, 13.0 * L, -3.0 * L * L},
                            {54.0, 13.0 * L, 156.0, -22.0 * L},
                            {-13.0 * L, -3.0 * L * L, -22.0 * L, 4.0 * L * L}};
    const int d[4] = {cu, cr, 6 + cu, 6 + cr};
    const double s[4] = {1.0, sign, 1.0, sign};
    const double ck = EI / (L * L * L), cm = rhoA * L / 420.0;
    for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b) {
            K[d[a] * MS_PIER_NDOF + d[b]] += ck * s[a] * s[b] * k[a][b];
            M[d[a] * MS_PIER_NDOF + d[b]] += cm * s[a] * s[b] * m[a][b];
        }
}

int ms_pier_matrices(const double *props, double L, double *K, double *M)
{
    enum { UX, UY, UZ, RX, RY, RZ };
    if (!(L > 0.0) || !isfinite(L))
        return -1;
    for (int i = 0; i < MS_PIER_NPROP; ++i) {
        const double p = props[i];
        if (!isfinite(p) || p < 0.0 || (p == 0.0 && i != MS_PIER_RHOIP))
            return -1;
    }
    memset(K, 0, sizeof(double) * MS_PIER_NDOF * MS_PIER_NDOF);
    memset(M, 0, sizeof(double) * MS_PIER_NDOF * MS_PIER_NDOF);
    const double rhoA = props[MS_PIER_RHOA];
    add_bar(K, UY, props[MS_PIER_EA] / L, 0);
    add_bar(M, UY, rhoA * L / 6.0, 1);
    add_bar(K, RY, props[MS_PIER_GJ] / L, 0);
    add_bar(M, RY, props[MS_PIER_RHOIP] * L / 6.0, 1);
    add_bending(K, M, UX, RZ, -1.0, props[MS_PIER_EIZ], rhoA, L); /* dux/dy = -rz */
    add_bending(K, M, UZ, RX, +1.0, props[MS_PIER_EIX], rhoA, L); /* duz/dy = +rx */
    return 0;
}
