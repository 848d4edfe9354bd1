/*
 * The CPG walking loop of bipedcli.simulation.WalkSimulation.run, in C, for speed.
 *
 * It runs the iterations in which nothing happens but the CPG update (eq 10-11 with
 * the reference coupling, eq 2, eq 4-5), the servo references and mj_step, and returns
 * to Python at the start of any iteration that needs more: a change of foot contact
 * (possible heel strike), a logged row, a push starting or ending. Python then runs
 * that iteration itself. After mj_step it checks for a fall and for the stop phase.
 *
 * The arithmetic is the Python loop's, in the same order (compile without floating
 * point contraction): a test checks that both give identical trajectories.
 * No MuJoCo header is needed: mj_step comes as a function pointer, the model and data
 * as addresses, and the arrays as pointers into mjData.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>

typedef void (*mj_step_fn)(const void *m, void *d);

/* parameters P[] */
enum { P_DT, P_DTK, P_DTR, P_MU, P_R0, P_AZ, P_BZ, P_BZYM0, P_BZYM1, P_BZYM2, P_BZYM3,
       P_CK0, P_CK1, P_CK2, P_CK3, P_CD0, P_CD1, P_CD2, P_CD3, P_SCALE, P_ON, P_OFF,
       P_ZOFF, P_FALLH, P_FALLP, P_PSTART, P_PEND, P_STOP, P_HASSTOP, P_TOUCHA, P_TOUCHB, P_LOG, P_N };

/* state S[] */
enum { S_P0, S_P1, S_P2, S_P3, S_W0, S_PR, S_WR, S_R, S_Y0, S_Y1, S_Y2, S_Y3, S_Z0, S_Z1, S_Z2, S_Z3,
       S_YD0, S_YD1, S_YD2, S_YD3, S_T, S_CONTACT0, S_CONTACT1, S_PUSHING, S_N };

enum { DONE = 0, EVENT = 1, FALL_LOW = 2, FALL_PITCH = 3, STOP = 4 };

static double pymod(double x, double y) {  /* Python's float % */
    double m = fmod(x, y);
    if (m != 0.0) {
        if ((y < 0) != (m < 0)) m += y;
    } else {
        m = copysign(0.0, y);
    }
    return m;
}

static double lookup(const double *g, double phi, double r, double scale) {
    double x = pymod(phi, 2.0 * M_PI) * scale;
    long i = (long)x;
    return r * (g[i] + (x - (double)i) * (g[i + 1] - g[i]));
}

/* Run up to n iterations (global indices k0 .. k0+n-1); *done = iterations completed. */
int biped_cpg_run(mj_step_fn step, const void *m, void *d, const double *qpos, const double *sens, double *ctrl,
                  const double *P, double *S, const double *g0, const double *g1, const double *g2,
                  const double *g3, long k0, long n, long *done) {
    const double dt = P[P_DT], dtk = P[P_DTK], dtr = P[P_DTR], mu = P[P_MU], rr0 = P[P_R0];
    const double az = P[P_AZ], bz = P[P_BZ], scale = P[P_SCALE];
    const double on_thr = P[P_ON], off_thr = P[P_OFF], z_off = P[P_ZOFF], fall_h = P[P_FALLH], fall_p = P[P_FALLP];
    const double p_start = P[P_PSTART], p_end = P[P_PEND], stop_pr = P[P_STOP];
    const int has_stop = P[P_HASSTOP] != 0.0;
    const long ta = (long)P[P_TOUCHA], tb = (long)P[P_TOUCHB], log_every = (long)P[P_LOG];
    double p0 = S[S_P0], p1 = S[S_P1], p2 = S[S_P2], p3 = S[S_P3], w0 = S[S_W0], pr = S[S_PR], wr = S[S_WR];
    double r = S[S_R], y0 = S[S_Y0], y1 = S[S_Y1], y2 = S[S_Y2], y3 = S[S_Y3];
    double z0 = S[S_Z0], z1 = S[S_Z1], z2 = S[S_Z2], z3 = S[S_Z3];
    double yd0 = S[S_YD0], yd1 = S[S_YD1], yd2 = S[S_YD2], yd3 = S[S_YD3], t = S[S_T];
    const int c0 = S[S_CONTACT0] != 0.0, c1 = S[S_CONTACT1] != 0.0, pushing = S[S_PUSHING] != 0.0;
    const double dtw = dt * w0, dtwaz = dtw * az;
    int code = DONE;
    long k;
    for (k = 0; k < n; k++) {
        const long kg = k0 + k;
        const double q1 = qpos[1], q2 = qpos[2];
        const double f_l = sens[ta], f_r = sens[tb];
        if (c0 != (c0 ? f_l > off_thr : f_l > on_thr) || c1 != (c1 ? f_r > off_thr : f_r > on_thr)) {
            code = EVENT;
            break;
        }
        if (log_every && kg % log_every == 0) {
            code = EVENT;
            break;
        }
        if (p_end > 0 && ((p_start <= t && t < p_end) != pushing)) {
            code = EVENT;
            break;
        }
        {
            const double s01 = sin(p1 - p0), s02 = sin(p2 - p0), s03 = sin(p3 - p0);
            const double s12 = sin(p2 - p1), s13 = sin(p3 - p1), s23 = sin(p3 - p2);
            const double pr_pi = pr + M_PI;
            const double n0 = p0 + (dtw + dtk * (s01 - s02 - s03) + dtr * sin(pr - p0));
            const double n1 = p1 + (dtw + dtk * (-s01 - s12 - s13) + dtr * sin(pr - p1));
            const double n2 = p2 + (dtw + dtk * (s02 + s12 + s23) + dtr * sin(pr_pi - p2));
            const double n3 = p3 + (dtw + dtk * (s03 + s13 - s23) + dtr * sin(pr_pi - p3));
            double f;
            p0 = n0; p1 = n1; p2 = n2; p3 = n3;
            pr = pr + dt * wr;
            r = r + dtw * (-mu * (r - rr0));
            f = lookup(g0, p0, r, scale);
            yd0 = w0 * (z0 + f);
            z0 = z0 + dtwaz * (P[P_BZYM0] - bz * y0 - z0);
            y0 += dt * yd0;
            f = lookup(g1, p1, r, scale);
            yd1 = w0 * (z1 + f);
            z1 = z1 + dtwaz * (P[P_BZYM1] - bz * y1 - z1);
            y1 += dt * yd1;
            f = lookup(g2, p2, r, scale);
            yd2 = w0 * (z2 + f);
            z2 = z2 + dtwaz * (P[P_BZYM2] - bz * y2 - z2);
            y2 += dt * yd2;
            f = lookup(g3, p3, r, scale);
            yd3 = w0 * (z3 + f);
            z3 = z3 + dtwaz * (P[P_BZYM3] - bz * y3 - z3);
            y3 += dt * yd3;
            ctrl[0] = P[P_CK0] * y0 + P[P_CD0] * yd0;
            ctrl[1] = P[P_CK1] * y1 + P[P_CD1] * yd1;
            ctrl[2] = P[P_CK2] * y2 + P[P_CD2] * yd2;
            ctrl[3] = P[P_CK3] * y3 + P[P_CD3] * yd3;
        }
        step(m, d);
        t = t + dt;
        {
            const double z = q1 + z_off;
            if (z < fall_h || z != z) { code = FALL_LOW; k++; break; }
            if (q2 > fall_p || q2 < -fall_p) { code = FALL_PITCH; k++; break; }
        }
        if (has_stop && pr >= stop_pr) { code = STOP; k++; break; }
    }
    *done = k;
    S[S_P0] = p0; S[S_P1] = p1; S[S_P2] = p2; S[S_P3] = p3; S[S_PR] = pr; S[S_R] = r;
    S[S_Y0] = y0; S[S_Y1] = y1; S[S_Y2] = y2; S[S_Y3] = y3;
    S[S_Z0] = z0; S[S_Z1] = z1; S[S_Z2] = z2; S[S_Z3] = z3;
    S[S_YD0] = yd0; S[S_YD1] = yd1; S[S_YD2] = yd2; S[S_YD3] = yd3; S[S_T] = t;
    return code;
}

/* An importable (empty) module, so that Python can find this library's file. */
static struct PyModuleDef cpgloop_module = {PyModuleDef_HEAD_INIT, "_cpgloop",
                                            "C kernel of the CPG walking loop (loaded with ctypes).", -1, NULL};

PyMODINIT_FUNC PyInit__cpgloop(void) { return PyModule_Create(&cpgloop_module); }
