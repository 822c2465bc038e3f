/* The FAIR baseline of the benchmarks: the classical RK4 loop for x' = A x + B u (12 states,
 * six inputs) as a C engineer writes it for speed without changing the algorithm.
 *
 * - Fixed sizes, and the matrices in static storage of this unit: A (12x12, the dense
 *   [[0, I], [-M^-1 K, -M^-1 C]]) and B (12x6, [0; -I]), set once by c_fair_init. No pointer
 *   to them is ever passed, so the compiler knows that writing the state cannot change them.
 * - The state and the inputs through restrict-qualified pointers.
 * - The step, the derivative and the loop in one translation unit (static inline, so gcc
 *   inlines the step into the loop and the derivative into the step).
 * - The matrices stored by columns and the products written as column sweeps
 *   (dx += A[:, j] x[j]), whose inner loop over 12 contiguous rows gcc -O2 vectorizes (SSE2,
 *   two doubles) without reassociating a sum; a row-wise dot product is a reduction that -O2
 *   must keep scalar. The sums run in the same order as the naive row-wise ones (j = 0..11,
 *   then the inputs), so both baselines give bit-identical results.
 * - The fixed-size products fully unrolled (`#pragma GCC unroll`: -O2 does not unroll by
 *   itself), so dx stays in registers instead of being loaded and stored 18 times per stage.
 *
 * It does not use the structure of A or B (the identity blocks, the zero rows of B): like the
 * naive baseline it computes the full A x + B u, 216 multiply-adds, per stage. The six inputs
 * are all applied, though only u[2] is nonzero in the loop. Compiled with -O2 (baseline x86-64,
 * as the Rust side) by bench/build.rs. */
#include <stddef.h>

#define N 12
#define M 6

/* Column-major: AT[j][i] = A(i, j), BT[j][i] = B(i, j). */
static double AT[N][N];
static double BT[M][N];
/* Row 8 of A (the load's z acceleration), for the loop's output. */
static double A8[N];

/* a: 12x12 row-major, b: 12x6 row-major. */
void c_fair_init(const double *a, const double *b) {
    for (int i = 0; i < N; i++) {
        for (int j = 0; j < N; j++) AT[j][i] = a[i * N + j];
        for (int j = 0; j < M; j++) BT[j][i] = b[i * M + j];
    }
    for (int j = 0; j < N; j++) A8[j] = a[8 * N + j];
}

static inline void derivative(const double *restrict x, const double *restrict u,
                              double *restrict dx) {
    for (int i = 0; i < N; i++) dx[i] = 0.0;
#pragma GCC unroll 12
    for (int j = 0; j < N; j++)
#pragma GCC unroll 12
        for (int i = 0; i < N; i++) dx[i] += AT[j][i] * x[j];
#pragma GCC unroll 6
    for (int j = 0; j < M; j++)
#pragma GCC unroll 12
        for (int i = 0; i < N; i++) dx[i] += BT[j][i] * u[j];
}

/* x <- x + h/6 (k1 + 2 k2 + 2 k3 + k4), with u0 = u(t), um = u(t + h/2), u1 = u(t + h). */
static inline void rk4_step(double *restrict x, const double *restrict u0,
                            const double *restrict um, const double *restrict u1, double h) {
    double k1[N], k2[N], k3[N], k4[N], y[N];
    const double half = 0.5 * h;
    derivative(x, u0, k1);
    for (int i = 0; i < N; i++) y[i] = x[i] + k1[i] * half;
    derivative(y, um, k2);
    for (int i = 0; i < N; i++) y[i] = x[i] + k2[i] * half;
    derivative(y, um, k3);
    for (int i = 0; i < N; i++) y[i] = x[i] + k3[i] * h;
    derivative(y, u1, k4);
    const double sixth = h / 6.0;
    for (int i = 0; i < N; i++) x[i] = x[i] + (k1[i] + (k2[i] + k3[i]) * 2.0 + k4[i]) * sixth;
}

/* One step, for the single-step benchmark (called through FFI, as the naive step is). */
void c_fair_rk4_step(double *restrict x, const double *restrict u0, const double *restrict um,
                     const double *restrict u1, double h) {
    rk4_step(x, u0, um, u1, h);
}

/* The co-simulation loop the FMU's doStep is compared with: per step, the base acceleration
 * a_z[k] (held over the step) in, one RK4 step of size h, the load's z acceleration (row 8 of
 * A times x, the FMU's output load.a.z) out. */
void c_fair_rk4_run(double *restrict x, const double *restrict a_z, size_t n, double h,
                    double *restrict out) {
    double u[M] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    double s[N];
    for (int i = 0; i < N; i++) s[i] = x[i];
    for (size_t k = 0; k < n; k++) {
        u[2] = a_z[k];
        rk4_step(s, u, u, u, h);
        double y = 0.0;
        for (int j = 0; j < N; j++) y += A8[j] * s[j];
        out[k] = y;
    }
    for (int i = 0; i < N; i++) x[i] = s[i];
}
