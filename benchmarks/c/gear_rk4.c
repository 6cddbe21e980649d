/* Plain C reference for benchmarks/bench_core.py: classical fixed-step RK4 of the curve-face gear model
 * (eq. 18, MODEL.md reading), excitation evaluated directly (3 evaluations per step: t, t + h/2, t + h)
 * or read from a table of the stage times (rows j*h/2 over one excitation period), the dead zone without
 * step splitting. Benchmark code only: not part of the package.
 *
 *   gear_rk4 STEPS ROWS A K N1 ALPHA_U FACE_WIDTH Q KM_MEAN W1 OMEGA1 I1 I2 T2 R SCALE SIGN FORCE_SCALE
 *            E1_BAR OMEGA PHI1 ZETA B H U0 V0
 * prints: ns/step direct, ns/step tabulated, final u and v of each run.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static double A, K, N1, ALPHA_U, FACE_WIDTH, Q, KM_MEAN, W1, OMEGA1, I1, I2, T2, R, SCALE, SIGN, FORCE_SCALE,
    E1_BAR, OMEGA, PHI1, ZETA, B;

static void excite(double t, double *e) {
    double th = W1 * t;
    double c = 1.0 - K * cos(N1 * th), s = sin(N1 * th);
    double r = A * (1.0 - K * K) / c;
    double dr = -A * (1.0 - K * K) * N1 * K * s / (c * c);
    double alpha_m = ALPHA_U + 0.5 * M_PI - atan2(r, dr);
    double k2 = FACE_WIDTH * cos(alpha_m) / Q * 1e6;
    double kappa = 1.5 * k2 * k2 / (k2 + k2) / KM_MEAN;
    double beta2 = N1 * A * OMEGA1 * OMEGA1 * K * (1.0 - K * K) * s / (R * c * c);
    double inertial = SIGN * I2 * beta2;
    double i12 = R * c / (A * (1.0 - K * K));
    double T1 = (T2 - inertial) / i12;
    double rb1 = SCALE * r, rb2 = SCALE * R;
    double F = (T1 * I2 * rb1 + I1 * rb2 * (T2 - inertial)) / (I1 * rb2 * rb2 + I2 * rb1 * rb1);
    e[0] = kappa;
    e[1] = F * FORCE_SCALE + E1_BAR * OMEGA * OMEGA * cos(OMEGA * t + PHI1);
}

static inline double dead_zone(double u) { return u > B ? u - B : (u < -B ? u + B : 0.0); }

static inline void rhs(const double *u, const double *e, double *du) {
    du[0] = u[1];
    du[1] = -2.0 * ZETA * u[1] - e[0] * dead_zone(u[0]) + e[1];
}

static inline void step(double t, double h, double *u, const double *e0, const double *e1, const double *e2) {
    double k1[2], k2[2], k3[2], k4[2], us[2], half = 0.5 * h;
    rhs(u, e0, k1);
    us[0] = u[0] + half * k1[0]; us[1] = u[1] + half * k1[1];
    rhs(us, e1, k2);
    us[0] = u[0] + half * k2[0]; us[1] = u[1] + half * k2[1];
    rhs(us, e1, k3);
    us[0] = u[0] + h * k3[0]; us[1] = u[1] + h * k3[1];
    rhs(us, e2, k4);
    double sixth = h / 6.0;
    u[0] += sixth * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]);
    u[1] += sixth * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]);
}

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

int main(int argc, char **argv) {
    if (argc != 27) { fprintf(stderr, "expected 26 arguments, got %d\n", argc - 1); return 2; }
    long steps = atol(argv[1]), rows = atol(argv[2]);
    double *v[] = {&A, &K, &N1, &ALPHA_U, &FACE_WIDTH, &Q, &KM_MEAN, &W1, &OMEGA1, &I1, &I2, &T2, &R, &SCALE,
                   &SIGN, &FORCE_SCALE, &E1_BAR, &OMEGA, &PHI1, &ZETA, &B};
    for (int i = 0; i < 21; i++) *v[i] = atof(argv[3 + i]);
    double h = atof(argv[24]), u0 = atof(argv[25]), v0 = atof(argv[26]);
    double e0[2], e1[2], e2[2];
    /* direct */
    double u[2] = {u0, v0};
    double t_start = now();
    for (long i = 0; i < steps; i++) {
        double t = i * h;
        excite(t, e0); excite(t + 0.5 * h, e1); excite(t + h, e2);
        step(t, h, u, e0, e1, e2);
    }
    double direct = (now() - t_start) / steps * 1e9;
    double ud = u[0], vd = u[1];
    /* tabulated: rows j*h/2, j = 0 .. rows-1 (rows = 2 x steps per period), built before the clock starts */
    double *table = malloc(sizeof(double) * 2 * rows);
    for (long j = 0; j < rows; j++) excite(j * 0.5 * h, table + 2 * j);
    u[0] = u0; u[1] = v0;
    t_start = now();
    long r = 0;
    for (long i = 0; i < steps; i++) {
        long r1 = r + 1, r2 = r + 2 == rows ? 0 : r + 2;
        step(i * h, h, u, table + 2 * r, table + 2 * r1, table + 2 * r2);
        r = r2;
    }
    double tab = (now() - t_start) / steps * 1e9;
    printf("%.3f %.3f %.17g %.17g %.17g %.17g\n", direct, tab, ud, vd, u[0], u[1]);
    free(table);
    return 0;
}
