/* The NAIVE baseline, kept for comparison with the figures measured against it before: one
 * classical RK4 step of x' = A x + B u in plain C, on the dense 12x12 state matrix
 * A = [[0, I], [-M^-1 K, -M^-1 C]] and the dense 12x6 input matrix B = [0; -I] (row-major),
 * both passed through plain pointers (no restrict: the compiler must assume they alias x),
 * with row-wise dot products (a reduction gcc -O2 keeps scalar). The fair baseline is
 * rk4_fair.c. Compiled with -O2 by bench/build.rs (the cc crate). */
#include <stddef.h>

#define N 12
#define M 6

static void derivative(const double *a, const double *b, const double *x, const double *u,
                       double *dx) {
    for (int i = 0; i < N; i++) {
        double s = 0.0;
        for (int j = 0; j < N; j++) s += a[i * N + j] * x[j];
        for (int j = 0; j < M; j++) s += b[i * M + j] * u[j];
        dx[i] = s;
    }
}

/* x <- x + h/6 (k1 + 2 k2 + 2 k3 + k4), with u0 = u(t), um = u(t + h/2), u1 = u(t + h). */
void c_naive_rk4_step(const double *a, const double *b, double *x, const double *u0,
                      const double *um, const double *u1, double h) {
    double k1[N], k2[N], k3[N], k4[N], y[N];
    const double half = 0.5 * h;
    derivative(a, b, x, u0, k1);
    for (int i = 0; i < N; i++) y[i] = x[i] + k1[i] * half;
    derivative(a, b, y, um, k2);
    for (int i = 0; i < N; i++) y[i] = x[i] + k2[i] * half;
    derivative(a, b, y, um, k3);
    for (int i = 0; i < N; i++) y[i] = x[i] + k3[i] * h;
    derivative(a, b, y, u1, k4);
    const double sixth = h / 6.0;
    for (int i = 0; i < N; i++) x[i] = x[i] + (k1[i] + (k2[i] + k3[i]) * 2.0 + k4[i]) * sixth;
}

/* The co-simulation loop: per step, the base acceleration a_z[k] (held over the step) in, one
 * RK4 step of size h (an external call, not inlined), the load's z acceleration (row 8 of A
 * times x, the FMU's output load.a.z) out. */
void c_naive_rk4_run(const double *a, const double *b, double *x, const double *a_z, size_t n,
                     double h, double *out) {
    double u[M] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    for (size_t k = 0; k < n; k++) {
        u[2] = a_z[k];
        c_naive_rk4_step(a, b, x, u, u, u, h);
        double y = 0.0;
        for (int j = 0; j < N; j++) y += a[8 * N + j] * x[j];
        out[k] = y;
    }
}
