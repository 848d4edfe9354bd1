/*
 * The walking loop of bipedcli.sim.loop.WalkSimulation.run while the CPG is on, in C.
 *
 * Every iteration: heel-strike detection (hysteresis, air time, refractory time, leading
 * foot), the CPG update (eq 10-11 with the reference coupling, eq 2, eq 4-5), the servo
 * references, push edges, a logged row into the caller's buffer, mj_step, the fall check
 * and the stop phase. It returns to Python only at a confirmed heel strike (eq 17-19 are
 * applied there, once, by CPGController.heel_strike; the call after it resumes the same
 * iteration after the detection), at a fall, at a stop, at a progress tick and at the end.
 *
 * This is the fast implementation; the readable one is plain Python (CPGController.step,
 * Detector.update, WalkSimulation._log, _fall_reason): the same floating-point operations
 * in the same order (compiled without contraction, -ffp-contract=off; libm's sin; Python's
 * float % as pymod), so that a test finds the two bit-identical.
 *
 * The boundary: BipedParams (constant during a run() call), the controller's and the detector's
 * state (CpgState, DetectorState: the buffers CPGController.state and Detector.state themselves, read
 * and written in place through pointers in BipedParams, never copied) and BipedState (the run()
 * call's counters and what a return reports), mirrored field by field by ctypes structures
 * (core/controller.py, sim/detector.py, sim/kernel.py). The robot's sizes (its joints,
 * legs and log columns, from bipedcli.robot.description) and the pushed body are run-time
 * fields of BipedParams, within the arrays' NJ_MAX and NLEG_MAX. biped_layout() gives
 * every field's name, offset and size, biped_source_hash() the sha256 of this file with
 * the hash string below blanked; sim/kernel.py refuses a library whose layout or hash
 * differs from the source (a stale build) and falls back to the Python loop.
 * No MuJoCo header is needed: mj_step comes as a function pointer, the model and data as
 * addresses, the arrays as pointers into mjData and indices derived from names.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#define BIPED_SOURCE_HASH "c187e335129f61d6a31ce864ab513adbe92543b011170e89daa526d24eaa41bf"

#define NJ_MAX 8   /* joints at most (BipedParams.nj of them: the robot description's order, leg by leg) */
#define NLEG_MAX 2 /* legs at most (BipedParams.nleg: left, right) */
#define NWARN 4    /* MuJoCo warnings that mean an unstable simulation */

typedef void (*mj_step_fn)(const void *m, void *d);

/* X(type, name, dims): the fields of each structure, in order (the ctypes mirrors: see above) */
/* the controller's state (core/controller.py state_type(NJ_MAX)): CPG, DMPs, the stop's posture */
#define CPG_FIELDS(X)                                                                            \
    X(double, phi, [NJ_MAX]) X(double, phi_ref, ) X(double, omega_ref, ) X(double, r, )          \
    X(double, y, [NJ_MAX]) X(double, z, [NJ_MAX]) X(double, yd, [NJ_MAX]) X(long, stopping, )   \
    /* stopping (CPGController.begin_stop): the offsets y_m = stand + r ym_per_r, r0 = 0 */       \
    X(double, r0, ) X(double, stand, [NJ_MAX]) X(double, ym_per_r, [NJ_MAX]) X(long, n_updates, )

/* the detector's state (sim/detector.py DetectorState; off_time NaN: never off the ground) */
#define DET_FIELDS(X)                                                                            \
    X(long, contact, [NLEG_MAX]) X(double, off_time, [NLEG_MAX]) X(double, last_time, )          \
    X(long, last_leg, )

#define DECLARE(type, name, dims) type name dims;
typedef struct { CPG_FIELDS(DECLARE) } CpgState;
typedef struct { DET_FIELDS(DECLARE) } DetectorState;

#define PARAM_FIELDS(X)                                                                          \
    /* the CPG and the DMPs (controller.CPGController) */                                        \
    X(double, dt, ) X(double, kappa, ) X(double, k_ref, ) X(double, mu, )                        \
    X(double, alpha_z, ) X(double, beta_z, ) X(double, table_scale, )                            \
    /* the robot (robot.description): joints, legs, columns of a logged row (loop's log columns) */ \
    X(long, nj, ) X(long, nleg, ) X(long, ncol, )                                                \
    X(double, coupling, [NJ_MAX][NJ_MAX]) X(double, offset, [NJ_MAX]) X(double, y_m, [NJ_MAX])   \
    X(const double *, g, [NJ_MAX])                                                               \
    /* the state buffers, read and written in place */                                          \
    X(CpgState *, cpg, ) X(DetectorState *, det, )                                                    \
    /* the servo: ctrl = ctrl_kp y + ctrl_kd dy/dt; joint torques kp, kd, limit (the log) */     \
    X(double, ctrl_kp, [NJ_MAX]) X(double, ctrl_kd, [NJ_MAX]) X(double, kp, [NJ_MAX])            \
    X(double, kd, [NJ_MAX]) X(double, limit, [NJ_MAX])                                           \
    /* torque motors (motor 1): the PD here, ctrl = sign tau / scale clipped to ctrl_lo..ctrl_hi;    \
       every joint: q in the paper's convention = sign (q_model - zero) (robot/actuation.py) */       \
    X(long, motor, ) X(double, sign, [NJ_MAX]) X(double, zero, [NJ_MAX]) X(double, scale, [NJ_MAX]) \
    X(double, ctrl_lo, [NJ_MAX]) X(double, ctrl_hi, [NJ_MAX])                                    \
    /* heel-strike detector, fall */                                                             \
    X(double, on_thr, ) X(double, off_thr, ) X(double, min_air, ) X(double, refractory, )        \
    X(long, must_lead, ) X(long, alternate, ) X(double, z_off, ) X(double, fall_h, ) X(double, fall_p, ) \
    /* the ground's height profile under the robot (terrain.Terrain; n_ground 0: flat at 0) */   \
    X(long, n_ground, ) X(const double *, ground_x, ) X(const double *, ground_z, )              \
    /* indices into mjData (robot.Biped, from names) */                                          \
    X(long, qpos_x, ) X(long, qpos_z, ) X(long, qpos_pitch, ) X(long, qpos_joint, [NJ_MAX])      \
    X(long, qvel_joint, [NJ_MAX]) X(long, actuator, [NJ_MAX]) X(long, touch, [NLEG_MAX])         \
    X(long, foot_site, [NLEG_MAX]) X(long, nq, ) X(long, nv, )                                   \
    /* the push: xfrc_applied[push_body][push_axis] (0-2 force, 3-5 torque) */                   \
    X(long, push_body, ) X(long, push_axis, )                                                    \
    /* MuJoCo */                                                                                 \
    X(mj_step_fn, step, ) X(const void *, m, ) X(void *, d, )                                    \
    X(const double *, qpos, ) X(const double *, qvel, ) X(const double *, sensordata, )          \
    X(const double *, site_xpos, ) X(double *, ctrl, ) X(double *, xfrc_applied, )               \
    X(const int *, warning_count, [NWARN])                                                       \
    /* this run() call */                                                                        \
    X(long, n_steps, ) X(double, push_start, ) X(double, push_end, ) X(double, push_force, )     \
    X(long, has_stop, ) X(double, stop_phase, ) X(long, log_every, ) X(double *, log, )          \
    X(long, log_capacity, ) X(long, check_fall, ) X(long, warnings_before, )                     \
    X(long, tick_every, )

#define STATE_FIELDS(X)                                                                          \
    /* this run() call: the simulation's time, its counters */                                   \
    X(double, t, ) X(long, pushing, ) X(long, k, ) X(long, resume, ) X(long, n_rows, )          \
    /* out: the heel strikes of the iteration, the fall */                                       \
    X(long, n_strikes, ) X(long, strike_leg, [NLEG_MAX]) X(double, strike_x, [NLEG_MAX])         \
    X(double, strike_period, [NLEG_MAX]) X(long, fall, )

typedef struct { PARAM_FIELDS(DECLARE) } BipedParams;
typedef struct { STATE_FIELDS(DECLARE) } BipedState;

enum { DONE = 0, STRIKE = 1, FALL = 2, STOP = 3, TICK = 4, BAD_CALL = 5 };
enum { NO_FALL = 0, FALL_LOW = 1, FALL_PITCH = 2, FALL_DIVERGED = 3 };

static double pymod(double x, double y) { /* Python's float % */
    double m = fmod(x, y);
    if (m != 0.0) {
        if ((y < 0) != (m < 0)) m += y;
    } else {
        m = copysign(0.0, y);
    }
    return m;
}

/* g(phi) by linear interpolation in the table (CPGController._g) */
static double lookup(const double *g, double phi, double scale) {
    const double x = pymod(phi, 2.0 * M_PI) * scale;
    long i;
    if (x != x) return NAN; /* a non-finite phase (a diverged CPG) */
    i = (long)x;
    return g[i] + (x - (double)i) * (g[i + 1] - g[i]);
}

/* CPGController.step */
static void cpg_step(const BipedParams *P, CpgState *S) {
    const double dt = P->dt, w = S->omega_ref;
    const double dtw = dt * w, dtk = dt * P->kappa, dtr = dt * P->k_ref;
    const double pr = S->phi_ref;
    const long nj = P->nj;
    double coupling[NJ_MAX] = {0.0}, r, dtwaz;
    int i, j;
    /* eq 10-11: sum_j C_ij sin(phi_j - phi_i), each pair's sine once (sin(phi_i - phi_j) = -that) */
    for (i = 0; i < nj; i++) {
        for (j = i + 1; j < nj; j++) {
            const double v = sin(S->phi[j] - S->phi[i]);
            coupling[i] += P->coupling[i][j] * v;
            coupling[j] += P->coupling[j][i] * -v;
        }
    }
    S->phi_ref = pr + dt * w;
    /* eq 2 */
    r = S->r;
    S->r = r = r + dtw * (-P->mu * (r - S->r0));
    dtwaz = dtw * P->alpha_z;
    for (i = 0; i < nj; i++) {
        /* eq 10 with the reference coupling k_ref sin(phi_ref + psi_i - phi_i) */
        const double p = S->phi[i] + (dtw + dtk * coupling[i] + dtr * sin(pr + P->offset[i] - S->phi[i]));
        /* eq 4-5 with f = r g(phi), tau = 1 / omega */
        const double f = r * lookup(P->g[i], p, P->table_scale);
        const double zi = S->z[i];
        const double ydot = w * (zi + f);
        /* the offset: the walking one, or while stopping the one that follows r */
        const double ym = S->stopping ? S->stand[i] + r * S->ym_per_r[i] : P->y_m[i];
        S->phi[i] = p;
        S->z[i] = zi + dtwaz * (P->beta_z * ym - P->beta_z * S->y[i] - zi);
        S->y[i] += dt * ydot;
        S->yd[i] = ydot;
    }
}

static double foot_x(const BipedParams *P, int leg) { return P->site_xpos[3 * P->foot_site[leg]]; }

/* Detector.update, with every confirmed strike accepted (the CPG is on) */
static void detect(const BipedParams *P, BipedState *S, double t) {
    DetectorState *D = P->det;
    int leg;
    S->n_strikes = 0;
    for (leg = 0; leg < P->nleg; leg++) {
        const double force = P->sensordata[P->touch[leg]];
        if (D->contact[leg]) {
            if (force < P->off_thr) {
                D->contact[leg] = 0;
                D->off_time[leg] = t;
            }
        } else if (force > P->on_thr) {
            D->contact[leg] = 1;
            if (t - D->off_time[leg] >= P->min_air && t - D->last_time >= P->refractory) {
                const double x = foot_x(P, leg);
                if ((!P->must_lead || x > foot_x(P, 1 - leg)) && !(P->alternate && D->last_leg == leg)) {
                    const long n = S->n_strikes++;
                    S->strike_leg[n] = leg;
                    S->strike_x[n] = x;
                    S->strike_period[n] = (D->last_leg >= 0 && D->last_leg != leg) ? t - D->last_time : NAN;
                    D->last_time = t;
                    D->last_leg = leg;
                }
            }
        }
    }
}

/* robot.actuation.motor_ctrl: a torque motor's ctrl from the paper's PD at the joint */
static double motor_ctrl(const BipedParams *P, int i, double y, double yd) {
    const double q = P->qpos[P->qpos_joint[i]], v = P->qvel[P->qvel_joint[i]];
    const double u = P->kp[i] * (y - P->sign[i] * (q - P->zero[i])) + P->kd[i] * (yd - P->sign[i] * v);
    const double c = P->sign[i] * u / P->scale[i];
    return c > P->ctrl_hi[i] ? P->ctrl_hi[i] : (c < P->ctrl_lo[i] ? P->ctrl_lo[i] : c);
}

/* WalkSimulation._servo */
static void servo(const BipedParams *P, const double *target, const double *target_v) {
    int i;
    if (P->motor) {
        for (i = 0; i < P->nj; i++) P->ctrl[P->actuator[i]] = motor_ctrl(P, i, target[i], target_v[i]);
        return;
    }
    for (i = 0; i < P->nj; i++) P->ctrl[P->actuator[i]] = P->ctrl_kp[i] * target[i] + P->ctrl_kd[i] * target_v[i];
}

/* WalkSimulation._log (CPGController.torques for the torques) */
static void log_row(const BipedParams *P, BipedState *S, double t) {
    const CpgState *C = P->cpg;
    double *row = P->log + S->n_rows * P->ncol;
    const double *q = P->qpos;
    const long nj = P->nj;
    int i, c = 0;
    row[c++] = t;
    row[c++] = 1.0;
    row[c++] = C->phi_ref;
    row[c++] = C->omega_ref;
    for (i = 0; i < nj; i++) row[c++] = C->phi[i];
    for (i = 0; i < nj; i++) row[c++] = C->y[i];
    for (i = 0; i < nj; i++) row[c++] = P->sign[i] * (q[P->qpos_joint[i]] - P->zero[i]);
    for (i = 0; i < nj; i++) {
        const double qp = P->sign[i] * (q[P->qpos_joint[i]] - P->zero[i]);
        const double u = P->kp[i] * (C->y[i] - qp) + P->kd[i] * (C->yd[i] - P->sign[i] * P->qvel[P->qvel_joint[i]]);
        const double lo = u < P->limit[i] ? u : P->limit[i]; /* Python's min(limit, u) */
        if (P->motor) { /* the torque sent, at the joint in the paper's convention */
            row[c++] = P->sign[i] * P->ctrl[P->actuator[i]] * P->scale[i];
            continue;
        }
        row[c++] = lo > -P->limit[i] ? lo : -P->limit[i];     /* max(-limit, .) */
    }
    for (i = 0; i < P->nleg; i++) row[c++] = P->sensordata[P->touch[i]];
    for (i = 0; i < P->nleg; i++) row[c++] = P->det->contact[i] ? 1.0 : 0.0;
    row[c++] = q[P->qpos_x];
    row[c++] = q[P->qpos_z] + P->z_off;
    row[c++] = q[P->qpos_pitch];
    row[c++] = S->pushing ? P->push_force : 0.0;
    S->n_rows++;
}

/* terrain.Terrain.height_at: linear between profile points, the end values beyond (bisect_right) */
static double ground_at(const BipedParams *P, double x) {
    const double *xs = P->ground_x, *zs = P->ground_z;
    long lo = 0, hi = P->n_ground, i;
    while (lo < hi) { /* the first index with xs[index] > x */
        const long mid = (lo + hi) / 2;
        if (x < xs[mid]) hi = mid;
        else lo = mid + 1;
    }
    i = lo - 1;
    if (i < 0) return zs[0];
    if (i >= P->n_ground - 1) return zs[P->n_ground - 1];
    return zs[i] + (x - xs[i]) * (zs[i + 1] - zs[i]) / (xs[i + 1] - xs[i]);
}

/* WalkSimulation._fall_reason, after mj_step: diverged (MuJoCo's warnings, a non-finite state), else the pose */
static long fall_reason(const BipedParams *P) {
    const double pitch = P->qpos[P->qpos_pitch];
    double z = P->qpos[P->qpos_z] + P->z_off;
    long i, warnings = 0;
    if (P->n_ground) z -= ground_at(P, P->qpos[P->qpos_x]); /* the height above the ground under the torso */
    for (i = 0; i < NWARN; i++) warnings += *P->warning_count[i];
    if (warnings != P->warnings_before) return FALL_DIVERGED;
    for (i = 0; i < P->nq; i++) {
        if (!isfinite(P->qpos[i])) return FALL_DIVERGED;
    }
    for (i = 0; i < P->nv; i++) {
        if (!isfinite(P->qvel[i])) return FALL_DIVERGED;
    }
    if (z < P->fall_h || z != z) return FALL_LOW;
    if (pitch > P->fall_p || pitch < -P->fall_p) return FALL_PITCH;
    return NO_FALL;
}

/* Run iterations S->k .. P->n_steps - 1 of a run() call, until one needs Python. */
int biped_run(const BipedParams *P, BipedState *S) {
    if (P->log_every < 0 || (P->log_every && (P->n_steps + P->log_every - 1) / P->log_every > P->log_capacity))
        return BAD_CALL;
    /* the robot's sizes: within the arrays, and a logged row as log_row writes it */
    if (P->nj < 1 || P->nj > NJ_MAX || P->nleg != NLEG_MAX || P->ncol != 4 + 4 * P->nj + 2 * P->nleg + 4 ||
        P->push_axis < 0 || P->push_axis > 5 || !P->cpg || !P->det || (P->log_every && !P->log))
        return BAD_CALL;
    while (S->k < P->n_steps) {
        const double t = S->t;
        if (!S->resume) {
            detect(P, S, t);
            if (S->n_strikes) {
                S->resume = 1;
                return STRIKE;
            }
        }
        S->resume = 0;
        cpg_step(P, P->cpg);
        servo(P, P->cpg->y, P->cpg->yd);
        if (P->push_end > 0) {
            const long now = P->push_start <= t && t < P->push_end;
            if (now != S->pushing) {
                P->xfrc_applied[6 * P->push_body + P->push_axis] = now ? P->push_force : 0.0;
                S->pushing = now;
            }
        }
        if (P->log_every && S->k % P->log_every == 0) log_row(P, S, t);
        P->step(P->m, P->d);
        S->t = t + P->dt;
        S->k++;
        if (P->check_fall) {
            S->fall = fall_reason(P);
            if (S->fall) return FALL;
        }
        if (P->has_stop && P->cpg->phi_ref >= P->stop_phase) return STOP;
        if (P->tick_every && (S->k - 1) % P->tick_every == 0) return TICK;
    }
    return DONE;
}

/* "name:offset:size;" for every field of both structures (checked against the ctypes mirror) */
#define LAYOUT_P(type, name, dims) \
    n += snprintf(buf + n, sizeof buf - n, #name ":%zu:%zu;", offsetof(BipedParams, name), sizeof(((BipedParams *)0)->name));
#define LAYOUT_S(type, name, dims) \
    n += snprintf(buf + n, sizeof buf - n, #name ":%zu:%zu;", offsetof(BipedState, name), sizeof(((BipedState *)0)->name));
#define LAYOUT_C(type, name, dims) \
    n += snprintf(buf + n, sizeof buf - n, #name ":%zu:%zu;", offsetof(CpgState, name), sizeof(((CpgState *)0)->name));
#define LAYOUT_D(type, name, dims) \
    n += snprintf(buf + n, sizeof buf - n, #name ":%zu:%zu;", offsetof(DetectorState, name), sizeof(((DetectorState *)0)->name));

const char *biped_layout(void) {
    static char buf[8192];
    size_t n = 0;
    n += snprintf(buf + n, sizeof buf - n, "BipedParams:%zu;", sizeof(BipedParams));
    PARAM_FIELDS(LAYOUT_P)
    n += snprintf(buf + n, sizeof buf - n, "BipedState:%zu;", sizeof(BipedState));
    STATE_FIELDS(LAYOUT_S)
    n += snprintf(buf + n, sizeof buf - n, "CpgState:%zu;", sizeof(CpgState));
    CPG_FIELDS(LAYOUT_C)
    n += snprintf(buf + n, sizeof buf - n, "DetectorState:%zu;", sizeof(DetectorState));
    DET_FIELDS(LAYOUT_D)
    n += snprintf(buf + n, sizeof buf - n, "NJ_MAX:%d;NLEG_MAX:%d;", NJ_MAX, NLEG_MAX);
    return buf;
}

const char *biped_source_hash(void) { return BIPED_SOURCE_HASH; }

/* An importable (empty) module, so that Python can find this library's file. */
static struct PyModuleDef cpgloop_module = {PyModuleDef_HEAD_INIT, "_cpgloop",
                                            "C kernel of the CPG walking loop (loaded with ctypes).", -1, NULL};

PyMODINIT_FUNC PyInit__cpgloop(void) { return PyModule_Create(&cpgloop_module); }
