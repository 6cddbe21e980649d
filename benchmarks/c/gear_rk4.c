/* Plain C reference for benchmarks/bench_core.py: classical fixed-step RK4 of the curve-face gear model
 * (eq. 18, the reading of docs/gear_model.md), excitation evaluated directly (3 evaluations per step: t, t + h/2, t + h)
 * or read from a table of the stage times (rows j*h/2 over one excitation period). Three runs:
 *   direct      excitation evaluated directly, no step splitting;
 *   tabulated   excitation from the table, no step splitting;
 *   split       excitation from the table, and a step that crosses a gap edge (u = +-b) is redone in pieces
 *               ending on the edge: nldyn's algorithm (nldyn/_kernels/rk4.py, split_step and _crossing),
 *               the crossing found by Illinois regula falsi on the cubic Hermite interpolant of the step,
 *               the pieces integrated with the excitation evaluated directly.
 * Benchmark code only: not part of the package.
 *
 *   gear_rk4 STEPS ROWS A K N1 ALPHA_U FACE_WIDTH Q KM_MEAN W1 OMEGA1 I1 I2 T2 R SCALE SIGN FORCE_SCALE
 *            E1_BAR OMEGA PHI1 ZETA B H U0 V0
 * prints: ns/step direct, tabulated, split; final u and v of each run; extra pieces of the split run.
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

/* one RK4 step from u into out (may be u); k1 = f(t, u) on return */
static inline void step_into(double h, const double *u, double *out, const double *e0, const double *e1,
                             const double *e2, double *k1) {
    double k2[2], k3[2], k4[2], us[2], half = 0.5 * h;
    rhs(u, e0, k1);
    us[0] = u[0] + half * k1[0]; us[1] = u[1] + half * k1[1];
    rhs(us, e1, k2);
    us[0] = u[0] + half * k2[0]; us[1] = u[1] + half * k2[1];
    rhs(us, e1, k3);
    us[0] = u[0] + h * k3[0]; us[1] = u[1] + h * k3[1];
    rhs(us, e2, k4);
    double sixth = h / 6.0;
    out[0] = u[0] + sixth * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]);
    out[1] = u[1] + sixth * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]);
}

static inline void step(double t, double h, double *u, const double *e0, const double *e1, const double *e2) {
    double k1[2];
    (void)t;
    step_into(h, u, u, e0, e1, e2, k1);
}

/* --- step splitting at the gap edges g0 = u - b, g1 = u + b (nldyn's split_step) --- */
#define MAX_PIECES 4
#define ROOT_ITERATIONS 60
#define ROOT_TOL 1e-14

static inline double edge(int k, const double *u) { return k == 0 ? u[0] - B : u[0] + B; }

static void hermite(double th, double len, const double *ua, const double *fa, const double *ub,
                    const double *fb, double *out) {
    double t2 = th * th, t3 = t2 * th;
    double h00 = 2.0 * t3 - 3.0 * t2 + 1.0, h10 = t3 - 2.0 * t2 + th, h01 = -2.0 * t3 + 3.0 * t2, h11 = t3 - t2;
    for (int i = 0; i < 2; i++) out[i] = h00 * ua[i] + h10 * len * fa[i] + h01 * ub[i] + h11 * len * fb[i];
}

static double crossing(int k, double len, const double *ua, const double *fa, const double *ub, const double *fb) {
    double lo = 0.0, hi = 1.0, glo = edge(k, ua), ghi = edge(k, ub), uh[2];
    if (glo == 0.0 || (glo > 0.0) == (ghi > 0.0)) return 0.0;
    int side = 0;
    for (int it = 0; it < ROOT_ITERATIONS; it++) {
        double th = (lo * ghi - hi * glo) / (ghi - glo);
        if (!(lo < th && th < hi)) th = 0.5 * (lo + hi);
        hermite(th, len, ua, fa, ub, fb, uh);
        double gm = edge(k, uh);
        if (gm == 0.0) return th;
        if ((gm > 0.0) == (ghi > 0.0)) { hi = th; ghi = gm; if (side == 1) glo *= 0.5; side = 1; }
        else { lo = th; glo = gm; if (side == -1) ghi *= 0.5; side = -1; }
        if (hi - lo < ROOT_TOL) break;
    }
    return hi;
}

static inline int crossed(const double *u, const int *sides) {
    return ((edge(0, u) > 0.0) != sides[0]) || ((edge(1, u) > 0.0) != sides[1]);
}

static void direct_step(double t, double h, const double *u, double *out, double *k1) {
    double e0[2], e1[2], e2[2];
    excite(t, e0); excite(t + 0.5 * h, e1); excite(t + h, e2);
    step_into(h, u, out, e0, e1, e2, k1);
}

/* redo the step t -> t + h from u (trial end in out, k1 = f(t, u)) in pieces ending on the edges */
static int split_step(double t, double h, const double *u, double *out, double *k1, int *sides) {
    double cu[2] = {u[0], u[1]}, fa[2], fb[2], e[2], done = 0.0;
    int pieces = 0;
    while (pieces < MAX_PIECES && crossed(out, sides)) {
        double len = (1.0 - done) * h, theta = 1.0;
        int first = -1;
        fa[0] = k1[0]; fa[1] = k1[1];
        excite(t + h, e);
        rhs(out, e, fb);
        for (int k = 0; k < 2; k++) {
            if ((edge(k, out) > 0.0) != sides[k]) {
                double th = crossing(k, len, cu, fa, out, fb);
                if (th < theta) { theta = th; first = k; }
            }
        }
        if (first < 0 || theta * len <= ROOT_TOL * h || theta >= 1.0) break;
        direct_step(t + done * h, theta * len, cu, out, k1);
        cu[0] = out[0]; cu[1] = out[1];
        sides[first] = !sides[first];
        done = done + theta * (1.0 - done);
        pieces++;
        direct_step(t + done * h, (1.0 - done) * h, cu, out, k1);
    }
    return pieces;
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
    double ut = u[0], vt = u[1];
    /* tabulated with step splitting at the gap edges */
    u[0] = u0; u[1] = v0;
    int sides[2] = {edge(0, u) > 0.0, edge(1, u) > 0.0};
    long extra = 0;
    t_start = now();
    r = 0;
    for (long i = 0; i < steps; i++) {
        long r1 = r + 1, r2 = r + 2 == rows ? 0 : r + 2;
        double out[2], k1[2];
        step_into(h, u, out, table + 2 * r, table + 2 * r1, table + 2 * r2, k1);
        if (crossed(out, sides)) extra += split_step(i * h, h, u, out, k1, sides);
        sides[0] = edge(0, out) > 0.0; sides[1] = edge(1, out) > 0.0;
        u[0] = out[0]; u[1] = out[1];
        r = r2;
    }
    double split = (now() - t_start) / steps * 1e9;
    printf("%.3f %.3f %.3f %.17g %.17g %.17g %.17g %.17g %.17g %ld\n", direct, tab, split, ud, vd, ut, vt, u[0],
           u[1], extra);
    free(table);
    return 0;
}
