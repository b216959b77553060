/**
 * @file fuzz_step.c
 * @brief Structure-aware fuzz target of the whole API: the bytes are a program of calls on one
 *        context, built from mostly-valid values, checked against a model of the contract.
 *
 * The bytes choose a method, parameter changes and then a long sequence of operations:
 * cycles (a resting or servoed arm, a squeeze near the force limit in compression or
 * tension, faults injected one at a time, sequence numbers that advance, repeat, go back,
 * toggle or wrap), resets, nnvsic_set_params, re-inits (good, unknown method, NULL, bad
 * params, another ABI), nnvsic_set_state and the small calls. Parameter changes walk the
 * generated table nnvsic_param_ranges (the map of every value of nnvsic_params): each picks
 * an entry and sets one of its values on, inside or just beyond a bound, or far away, so the
 * safety, sensor, x_o0 and gain parameters are all varied. Past the end of the bytes every
 * further operation is a plain good cycle, so even a short input gives a long run.
 *
 * The model checked at every call (a violation aborts, so the sanitizer or the driver reports
 * it): the status is one of the enum and out->status repeats it; the step's input checks give
 * exactly the status of the first failing check (NaN, joint range, wrench range, watchdog in
 * serial-number order); a fault leaves the state as it was; a success gives finite commands
 * within qd_max dt of the reference and |f_I| <= f_internal_max; once latched, every cycle that
 * passes the input checks retreats until a reset; init and set_params accept a parameter set
 * exactly when every entry of the table holds (checked here independently of the library),
 * and a refused set changes nothing; a context whose init failed answers NNVSIC_E_NOT_INIT.
 *
 * Built as a libFuzzer target with clang (-DNNVSIC_LIBFUZZER -fsanitize=fuzzer,...), or with
 * any compiler as a seeded random-bytes driver (main below: `fuzz_step N SEED`;
 * `fuzz_step --replay FILE...` runs saved inputs, for coverage; `fuzz_step --seeds DIR N`
 * writes the first N inputs of the seeded driver, libFuzzer's seed corpus), which
 * `make runtime-tests` runs under -fsanitize=address,undefined. It prints the statuses every call returned.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "nnvsic.h"

#define N_STATUS 16
#define LOWEST_STATUS NNVSIC_E_PHASE
/* Statuses returned by any call (index status - LOWEST_STATUS), to show which paths were
 * reached. */
static long status_count[N_STATUS];
/* Phases that steps ran in (out.phase), to show that the lifecycle was driven through. */
static long phase_count[NNVSIC_N_PHASES];

typedef struct {
    const uint8_t *data;
    size_t size, pos;
} reader;

static uint8_t take(reader *r)
{
    return r->pos < r->size ? r->data[r->pos++] : 0;
}

static uint32_t take32(reader *r)
{
    uint32_t v = take(r);
    v |= (uint32_t)take(r) << 8;
    v |= (uint32_t)take(r) << 16;
    return v | (uint32_t)take(r) << 24;
}

static void fail(const char *what)
{
    fprintf(stderr, "contract violation: %s\n", what);
    abort();
}

static nnvsic_status seen(nnvsic_status st)
{
    if (st < LOWEST_STATUS || st > NNVSIC_W_TRACKING) {
        fail("status outside nnvsic_status");
    }
    status_count[st - LOWEST_STATUS]++;
    return st;
}

static int finite_all(const nnvsic_real *v, int n)
{
    int i;
    for (i = 0; i < n; ++i) {
        if (!isfinite(v[i])) {
            return 0;
        }
    }
    return 1;
}

/* --- parameters through the generated table ------------------------------------------- */

static nnvsic_real *at(nnvsic_params *p, int32_t offset)
{
    return (nnvsic_real *)(void *)((char *)p + offset);
}

/* The table's verdict on p, written here apart from nnvsic_check_params. */
static int params_ok(const nnvsic_params *p)
{
    int32_t k, i;
    for (k = 0; k < nnvsic_n_param_ranges; ++k) {
        const nnvsic_param_range *r = &nnvsic_param_ranges[k];
        const nnvsic_real *v = at((nnvsic_params *)(uintptr_t)p, r->offset);
        if (r->kind == NNVSIC_RANGE_INT || r->kind == NNVSIC_RANGE_INT_ORDER) {
            int32_t n, u = INT32_MAX;
            memcpy(&n, v, sizeof n);
            if (r->kind == NNVSIC_RANGE_INT_ORDER) {
                memcpy(&u, at((nnvsic_params *)(uintptr_t)p, r->upper), sizeof u);
            }
            if ((double)n < (double)r->lo || (double)n > (double)r->hi || n > u) {
                return 0;
            }
            continue;
        }
        for (i = 0; i < r->size; ++i) {
            double x = (double)v[i];
            if (!isfinite(x)) {
                return 0;
            }
            if (r->kind == NNVSIC_RANGE_SIGN && fabs(x) != 1.0) {
                return 0;
            }
            if (r->kind == NNVSIC_RANGE_FLAG && x != 0.0 && x != 1.0) {
                return 0;
            }
            if (r->kind == NNVSIC_RANGE_REAL && (x < (double)r->lo || x > (double)r->hi)) {
                return 0;
            }
            if (r->kind == NNVSIC_RANGE_ORDER) {
                double u = (double)at((nnvsic_params *)(uintptr_t)p, r->upper)[i];
                if (!isfinite(u) || x > u || x < (double)r->lo || x > (double)r->hi) {
                    return 0;
                }
            }
        }
    }
    return 1;
}

/* One value of one entry of the table, on, inside or beyond a bound, or far away. */
static void mutate(nnvsic_params *p, reader *r)
{
    const nnvsic_param_range *e =
        &nnvsic_param_ranges[(take(r) | take(r) << 8) % nnvsic_n_param_ranges];
    int i = take(r) % e->size, all = take(r) & 1, j;
    uint8_t how = take(r);
    nnvsic_real *v = at(p, e->offset), x;
    double lo = (double)e->lo, hi = (double)e->hi, cur, y;
    if (e->kind == NNVSIC_RANGE_INT || e->kind == NNVSIC_RANGE_INT_ORDER) {
        static const int32_t ints[8] = {1, 2, 3, 10, 25, 0, -1, INT32_MAX};
        int32_t n = ints[how % 8];
        memcpy(v, &n, sizeof n);
        return;
    }
    x = v[i];
    cur = (double)x;
    switch (how % 14) {
    case 0: y = isfinite(lo) ? lo : -1.0; break;
    case 1: y = isfinite(hi) ? hi : 1e3; break;
    case 2: y = isfinite(lo) ? lo - (fabs(lo) * 1e-6 + 1e-12) : -1e30; break;
    case 3: y = isfinite(hi) ? hi + (fabs(hi) * 1e-6 + 1e-12) : 1e30; break;
    case 4: y = cur * 0.5; break;
    case 5: y = cur * 2.0 + 0.01; break;
    case 6: y = cur * 10.0; break;
    case 7: y = cur + (double)(int8_t)take(r) * 1e-3; break;
    case 8: y = -cur; break;
    case 9: y = NAN; break;
    case 10: y = (how & 16) ? INFINITY : -INFINITY; break;
    case 11: y = (how & 16) ? 1e100 : 1e200; break; /* finite, but overflows the cycle */
    case 12: y = (how & 16) ? 1.0 : 0.0; break;     /* a flag or sign value */
    default:
        y = e->kind == NNVSIC_RANGE_ORDER ? (double)at(p, e->upper)[i] : -1.0;
        break;
    }
    for (j = all ? 0 : i; j < (all ? e->size : i + 1); ++j) {
        v[j] = (nnvsic_real)y;
    }
}

/* --- the model of the context --------------------------------------------------------- */

typedef struct {
    nnvsic_ctx ctx;
    nnvsic_params params;  /* what the context should be running on */
    int initialised, latched, have_cmd, seen_seq, phase;
    uint32_t last_seq[2];
    int64_t stale[2];
    nnvsic_real last_cmd1[NNVSIC_NQ1], last_cmd2[NNVSIC_NQ2];
    long steps;
} model;

static void model_reset(model *m)
{
    m->phase = NNVSIC_PHASE_IDLE;
    m->latched = 0;
    m->have_cmd = 0;
    m->seen_seq = 0;
    m->last_seq[0] = m->last_seq[1] = 0;
    m->stale[0] = m->stale[1] = 0;
}

static void check_init(model *m, const nnvsic_params *p, int method, nnvsic_status st)
{
    nnvsic_status want = NNVSIC_OK;
    if (p == NULL || method < 0 || method >= NNVSIC_N_METHODS) {
        want = NNVSIC_E_ARG;
    } else if (!nnvsic_cycle_has_method(method)) {
        want = NNVSIC_E_METHOD;
    } else if (!params_ok(p)) {
        want = NNVSIC_E_PARAMS;
    }
    if (st != want) {
        fail("init status");
    }
    m->initialised = st == NNVSIC_OK;
    if (m->initialised) {
        m->params = *p;
        model_reset(m);
        if (memcmp(nnvsic_get_params(&m->ctx), p, sizeof *p) != 0) {
            fail("init did not copy the params");
        }
    }
}

/* The status that step 3 of docs/runtime.md must give for in (0: none). */
static nnvsic_status input_verdict(const model *m, const nnvsic_input *in)
{
    const nnvsic_safety *s = &m->params.safety;
    int i;
    if (!finite_all(in->q1, NNVSIC_NQ1) || !finite_all(in->q2, NNVSIC_NQ2) ||
        !finite_all(in->w1, 6) || !finite_all(in->w2, 6) || !finite_all(in->xod, 6) ||
        !finite_all(in->dxod, 6) || !finite_all(in->ddxod, 6)) {
        return NNVSIC_E_NONFINITE;
    }
    for (i = 0; i < NNVSIC_NQ1; ++i) {
        if (in->q1[i] < s->q_lower1[i] - s->q_fault_margin ||
            in->q1[i] > s->q_upper1[i] + s->q_fault_margin) {
            return NNVSIC_E_JOINT_RANGE;
        }
    }
    for (i = 0; i < NNVSIC_NQ2; ++i) {
        if (in->q2[i] < s->q_lower2[i] - s->q_fault_margin ||
            in->q2[i] > s->q_upper2[i] + s->q_fault_margin) {
            return NNVSIC_E_JOINT_RANGE;
        }
    }
    for (i = 0; i < 3; ++i) {
        if (fabs((double)in->w1[i]) > (double)s->force_range ||
            fabs((double)in->w2[i]) > (double)s->force_range ||
            fabs((double)in->w1[i + 3]) > (double)s->torque_range ||
            fabs((double)in->w2[i + 3]) > (double)s->torque_range) {
            return NNVSIC_E_WRENCH_RANGE;
        }
    }
    if (m->stale[0] >= s->stale_cycles || m->stale[1] >= s->stale_cycles) {
        return NNVSIC_E_STALE_SENSOR;
    }
    return NNVSIC_OK;
}

/* The watchdog of the model: serial-number order modulo 2^32, in 64-bit arithmetic. */
static void model_watchdog(model *m, const nnvsic_input *in)
{
    uint32_t seq[2];
    int k;
    seq[0] = in->seq1;
    seq[1] = in->seq2;
    for (k = 0; k < 2; ++k) {
        int64_t ahead = ((int64_t)seq[k] - (int64_t)m->last_seq[k]) & 0xFFFFFFFFLL;
        if (!m->seen_seq || (ahead >= 1 && ahead <= 0x7FFFFFFFLL)) {
            m->stale[k] = 0;
            m->last_seq[k] = seq[k];
        } else if (m->stale[k] < INT32_MAX) {
            m->stale[k]++;
        }
    }
    m->seen_seq = 1;
}

/* A new command: finite, each increment within qd_max dt of the reference (the last command, or
 * the measured q before the first), and between the reference and the command range
 * [q_lo, q_hi] of the params (the joint stage clamps into it, the limits only shorten). */
static void check_command(const model *m, const nnvsic_real *q, const nnvsic_real *ref, int n,
                          int lo_at, int hi_at)
{
    const nnvsic_real *c = m->params.cycle;
    double dq_max = (double)m->params.safety.qd_max * (double)c[NNVSIC_PARAM_SCENE_DT],
           tol = dq_max * 1e-9 + 1e-12;
    int i;
    if (!finite_all(q, n)) {
        fail("a non-finite command");
    }
    for (i = 0; i < n; ++i) {
        double lo = fmin((double)c[lo_at + i], (double)ref[i]);
        double hi = fmax((double)c[hi_at + i], (double)ref[i]);
        if (fabs((double)(q[i] - ref[i])) > dq_max + tol) {
            fail("a joint increment beyond qd_max dt");
        }
        if ((double)q[i] < lo - 1e-9 || (double)q[i] > hi + 1e-9) {
            fail("a command outside [q_lo, q_hi] and the reference");
        }
    }
}

/* A command of the lifecycle: its status is the one of the table of docs/runtime.md
 * ("Lifecycle"), written here apart from the library; a refused one changes nothing. */
static void do_command(model *m, reader *r)
{
    static nnvsic_ctx before;
    int cmd = take(r) % 6; /* 0 and 5: no command */
    int ph = m->phase, next = -1;
    nnvsic_status st, want;
    before = m->ctx;
    st = seen(nnvsic_command(&m->ctx, cmd));
    if (seen(nnvsic_command(NULL, NNVSIC_CMD_GRASP)) != NNVSIC_E_ARG) {
        fail("command with NULL");
    }
    if (!m->initialised) {
        if (st != NNVSIC_E_NOT_INIT || nnvsic_phase(&m->ctx) != -1) {
            fail("command on an uninitialised context");
        }
        return;
    }
    if (nnvsic_phase(&before) != ph) {
        fail("the phase of the model");
    }
    want = NNVSIC_E_PHASE;
    if (cmd < NNVSIC_CMD_GRASP || cmd > NNVSIC_CMD_CLEAR) {
        want = NNVSIC_E_ARG;
    } else if (cmd == NNVSIC_CMD_TARE && m->params.ft.tare_cycles < 1) {
        want = NNVSIC_E_ARG;
    } else if (cmd == NNVSIC_CMD_GRASP && ph == NNVSIC_PHASE_IDLE) {
        next = m->params.ft.tare_cycles >= 1 ? NNVSIC_PHASE_TARE : NNVSIC_PHASE_APPROACH;
    } else if (cmd == NNVSIC_CMD_RELEASE && ph == NNVSIC_PHASE_TARE) {
        next = NNVSIC_PHASE_IDLE;
    } else if (cmd == NNVSIC_CMD_RELEASE &&
               (ph == NNVSIC_PHASE_APPROACH || ph == NNVSIC_PHASE_SQUEEZE ||
                ph == NNVSIC_PHASE_HOLD)) {
        next = NNVSIC_PHASE_RELEASE;
    } else if (cmd == NNVSIC_CMD_TARE && ph == NNVSIC_PHASE_IDLE) {
        next = NNVSIC_PHASE_TARE;
    } else if (cmd == NNVSIC_CMD_CLEAR && ph == NNVSIC_PHASE_FAULT) {
        next = NNVSIC_PHASE_IDLE;
    }
    if (next >= 0) {
        want = NNVSIC_OK;
    }
    if (st != want) {
        fail("command status");
    }
    if (st != NNVSIC_OK) {
        if (memcmp(&before, &m->ctx, sizeof before) != 0) {
            fail("a refused command changed the context");
        }
        return;
    }
    if (nnvsic_phase(&m->ctx) != next) {
        fail("the phase after a command");
    }
    if (cmd == NNVSIC_CMD_CLEAR) {
        m->latched = 0;
    }
    m->phase = next;
}

/* After a step: it ran in the model's phase (RETREAT when it latched), the phase it moves
 * to is one the lifecycle allows, IDLE and TARE keep the state, and a tare window never
 * runs in a cycle whose command moved. */
static void check_phase_step(model *m, const nnvsic_input *in, const nnvsic_output *out,
                             nnvsic_status st, const nnvsic_real *before)
{
    int ran = out->phase, next = nnvsic_phase(&m->ctx), ok, i, moved = 0;
    if (ran < 0 || ran >= NNVSIC_N_PHASES) {
        fail("out.phase outside the phases");
    }
    phase_count[ran]++;
    if (ran != m->phase && !(ran == NNVSIC_PHASE_RETREAT && st == NNVSIC_E_FORCE_LIMIT)) {
        fail("out.phase is not the phase the step ran in");
    }
    switch (ran) {
    case NNVSIC_PHASE_TARE:
        ok = next == ran || next == NNVSIC_PHASE_IDLE || next == NNVSIC_PHASE_APPROACH;
        break;
    case NNVSIC_PHASE_APPROACH:
        ok = next == ran || next == NNVSIC_PHASE_SQUEEZE;
        break;
    case NNVSIC_PHASE_SQUEEZE:
        ok = next == ran || next == NNVSIC_PHASE_HOLD;
        break;
    case NNVSIC_PHASE_RELEASE:
        ok = next == ran || next == NNVSIC_PHASE_IDLE;
        break;
    case NNVSIC_PHASE_RETREAT:
        ok = next == ran || next == NNVSIC_PHASE_FAULT;
        break;
    default: /* IDLE, HOLD, FAULT: until a command */
        ok = next == ran;
        break;
    }
    if (!ok && !(st == NNVSIC_E_FORCE_LIMIT && next == NNVSIC_PHASE_RETREAT)) {
        fail("a phase transition the lifecycle does not have");
    }
    if ((next == NNVSIC_PHASE_RETREAT || next == NNVSIC_PHASE_FAULT) !=
        (st == NNVSIC_E_FORCE_LIMIT || m->latched)) {
        fail("RETREAT or FAULT without the latch");
    }
    if (st >= 0 && (ran == NNVSIC_PHASE_IDLE || ran == NNVSIC_PHASE_TARE) &&
        memcmp(before, nnvsic_state(&m->ctx), sizeof(nnvsic_real) * NNVSIC_STATE_SIZE) != 0) {
        fail("IDLE or TARE changed the controller state");
    }
    if ((out->flags & NNVSIC_FLAG_TARING) != 0) {
        const nnvsic_real *r1 = m->have_cmd ? m->last_cmd1 : in->q1;
        const nnvsic_real *r2 = m->have_cmd ? m->last_cmd2 : in->q2;
        for (i = 0; i < NNVSIC_NQ1; ++i) {
            moved |= out->q_cmd1[i] != r1[i];
        }
        for (i = 0; i < NNVSIC_NQ2; ++i) {
            moved |= out->q_cmd2[i] != r2[i];
        }
        if (moved || (ran != NNVSIC_PHASE_IDLE && ran != NNVSIC_PHASE_TARE)) {
            fail("a tare window while the command moved");
        }
    }
    m->phase = next;
}

static void do_step(model *m, const nnvsic_input *in)
{
    static nnvsic_real before[NNVSIC_STATE_SIZE];
    nnvsic_output out;
    nnvsic_status st, pre;
    const nnvsic_safety *s = &m->params.safety;
    memcpy(before, nnvsic_state(&m->ctx), sizeof before);
    st = seen(nnvsic_step(&m->ctx, in, &out));
    m->steps++;
    if (!m->initialised) {
        if (st != NNVSIC_E_NOT_INIT) {
            fail("step on an uninitialised context");
        }
        return;
    }
    if (out.status != (int32_t)st) {
        fail("out.status");
    }
    check_phase_step(m, in, &out, st, before);
    model_watchdog(m, in);
    pre = input_verdict(m, in);
    if (pre != NNVSIC_OK) {
        if (st != pre) {
            fail("input check status");
        }
    } else if (st < 0 && st != NNVSIC_E_EVAL && st != NNVSIC_E_FORCE_LIMIT) {
        fail("a fault on good inputs");
    } else if (m->latched && st != NNVSIC_E_FORCE_LIMIT && st != NNVSIC_E_EVAL) {
        fail("a latched context did not retreat");
    }
    if (st >= 0 || st == NNVSIC_E_FORCE_LIMIT) { /* a new command (the retreat's too) */
        check_command(m, out.q_cmd1, m->have_cmd ? m->last_cmd1 : in->q1, NNVSIC_NQ1,
                      NNVSIC_PARAM_IK_Q_LO1, NNVSIC_PARAM_IK_Q_HI1);
        check_command(m, out.q_cmd2, m->have_cmd ? m->last_cmd2 : in->q2, NNVSIC_NQ2,
                      NNVSIC_PARAM_IK_Q_LO2, NNVSIC_PARAM_IK_Q_HI2);
    }
    if (st >= 0) {
        if (!finite_all(nnvsic_state(&m->ctx), NNVSIC_STATE_SIZE)) {
            fail("non-finite state on success");
        }
        if (fabs((double)out.diag[NNVSIC_DIAG_F_I]) > (double)s->f_internal_max) {
            fail("|f_I| beyond f_internal_max without a latch");
        }
        if (out.have_command != 1) {
            fail("have_command after a success");
        }
    } else if (memcmp(before, nnvsic_state(&m->ctx), sizeof before) != 0) {
        fail("state changed on a fault");
    }
    if (st == NNVSIC_E_FORCE_LIMIT) {
        if (!m->latched &&
            !(fabs((double)out.diag[NNVSIC_DIAG_F_I]) > (double)s->f_internal_max)) {
            fail("a latch without |f_I| beyond f_internal_max");
        }
        m->latched = 1;
    }
    if (out.have_command) {
        memcpy(m->last_cmd1, out.q_cmd1, sizeof m->last_cmd1);
        memcpy(m->last_cmd2, out.q_cmd2, sizeof m->last_cmd2);
        m->have_cmd = 1;
    } else if (m->have_cmd) {
        fail("have_command went back to 0 without a reset");
    }
}

/* A mostly-valid input: the arm at rest or where it was commanded, a squeeze, one fault. */
static void make_input(model *m, reader *r, nnvsic_input *in, uint32_t *seq)
{
    const nnvsic_params *p = &m->params;
    uint8_t servo = take(r), force = take(r), spoil = take(r), seqm = take(r);
    nnvsic_real f = NNVSIC_R(30.0);
    int i;
    for (i = 0; i < NNVSIC_NQ1; ++i) {
        in->q1[i] = (m->have_cmd && servo < 200) ? m->last_cmd1[i]
                                                 : p->cycle[NNVSIC_PARAM_ARM1_Q_REST + i];
    }
    for (i = 0; i < NNVSIC_NQ2; ++i) {
        in->q2[i] = (m->have_cmd && servo < 200) ? m->last_cmd2[i]
                                                 : p->cycle[NNVSIC_PARAM_ARM2_Q_REST + i];
    }
    if (servo >= 240) { /* a small offset of one joint */
        in->q1[servo % NNVSIC_NQ1] += (nnvsic_real)(int8_t)take(r) * NNVSIC_R(1e-4);
    }
    switch (force % 12) {
    case 1: f = 0; break;
    case 2: f = p->cycle[NNVSIC_PARAM_FORCE_F_D]; break;
    case 3: f = p->safety.f_internal_max * NNVSIC_R(1.5); break;  /* compression: latch */
    case 4: f = -p->safety.f_internal_max * NNVSIC_R(1.5); break; /* tension: latch */
    case 5: f = p->safety.f_internal_max * NNVSIC_R(0.9); break;
    case 6: f = (nnvsic_real)(int8_t)take(r); break;
    default: break; /* 0 (past the end of the bytes): the resting 30 N */
    }
    memset(in->w1, 0, sizeof in->w1);
    memset(in->w2, 0, sizeof in->w2);
    in->w1[2] = f;
    in->w2[2] = f;
    for (i = 0; i < 6; ++i) {
        in->xod[i] = p->x_o0[i];
        in->dxod[i] = 0;
        in->ddxod[i] = 0;
    }
    if (force >= 200) { /* a moving target */
        in->xod[force % 3] += (nnvsic_real)(int8_t)take(r) * NNVSIC_R(1e-3);
        in->dxod[force % 6] = (nnvsic_real)(int8_t)take(r) * NNVSIC_R(1e-3);
    }
    switch (spoil % 24) { /* at most one fault, most cycles (and 0) none */
    case 5: {
        nnvsic_real *arrays[7];
        static const int sizes[7] = {NNVSIC_NQ1, NNVSIC_NQ2, 6, 6, 6, 6, 6};
        int a = take(r) % 7;
        arrays[0] = in->q1;
        arrays[1] = in->q2;
        arrays[2] = in->w1;
        arrays[3] = in->w2;
        arrays[4] = in->xod;
        arrays[5] = in->dxod;
        arrays[6] = in->ddxod;
        arrays[a][take(r) % sizes[a]] = (spoil & 32) ? (nnvsic_real)NAN
                                                     : (nnvsic_real)INFINITY;
        break;
    }
    case 1:
        in->q1[take(r) % NNVSIC_NQ1] = p->safety.q_upper1[0] + p->safety.q_fault_margin + 1;
        break;
    case 2:
        in->q2[take(r) % NNVSIC_NQ2] = p->safety.q_lower2[0] - p->safety.q_fault_margin - 1;
        break;
    case 3:
        in->w2[take(r) % 3] = p->safety.force_range * NNVSIC_R(1.01) + 1;
        break;
    case 4:
        in->w1[3 + take(r) % 3] = -p->safety.torque_range * NNVSIC_R(1.01) - 1;
        break;
    default:
        break;
    }
    switch (seqm % 16) { /* the sensors' numbers; 0 and most: both advance */
    case 6: break;                                 /* both repeat */
    case 1: seq[0] -= 1; break;                    /* sensor 1 goes back */
    case 2: seq[0] ^= 1u; seq[1] += 1; break;      /* toggles */
    case 3: seq[0] += 0x7FFFFFFFu; seq[1] += 1; break; /* the largest step ahead */
    case 4: seq[0] += 0x80000000u; seq[1] += 1; break; /* half way round: not ahead */
    case 5: seq[1] = 0xFFFFFFFFu - (seqm >> 4); seq[0] += 1; break; /* near the wrap */
    default: seq[0] += 1; seq[1] += 1; break;
    }
    in->seq1 = seq[0];
    in->seq2 = seq[1];
}

static void do_set_params(model *m, reader *r)
{
    nnvsic_params p = m->params, before;
    int n = 1 + take(r) % 3, k;
    nnvsic_status st;
    for (k = 0; k < n; ++k) {
        mutate(&p, r);
    }
    if (m->initialised) {
        before = *nnvsic_get_params(&m->ctx);
    }
    st = seen(nnvsic_set_params(&m->ctx, &p));
    if (!m->initialised) {
        if (st != NNVSIC_E_NOT_INIT) {
            fail("set_params on an uninitialised context");
        }
        return;
    }
    if (st != (params_ok(&p) ? NNVSIC_OK : NNVSIC_E_PARAMS)) {
        fail("set_params status");
    }
    if (st == NNVSIC_OK) {
        m->params = p;
    }
    if (memcmp(nnvsic_get_params(&m->ctx), st == NNVSIC_OK ? &p : &before, sizeof p) != 0) {
        fail("set_params: the params in force");
    }
}

static void do_reinit(model *m, reader *r, int method)
{
    uint8_t how = take(r);
    nnvsic_params p = m->initialised ? m->params : nnvsic_default_params;
    nnvsic_status st;
    switch (how % 6) {
    case 0:
        st = seen(nnvsic_init(&m->ctx, NULL, method));
        check_init(m, NULL, method, st);
        break;
    case 1:
        method = (how & 8) ? NNVSIC_N_METHODS + (how >> 4) : -1 - (how >> 4);
        st = seen(nnvsic_init(&m->ctx, &p, method));
        check_init(m, &p, method, st);
        break;
    case 2:
        mutate(&p, r);
        st = seen(nnvsic_init(&m->ctx, &p, method));
        check_init(m, &p, method, st);
        break;
    case 3: /* the headers of another build */
        st = seen(nnvsic_init_abi(&m->ctx, &p, method, (how & 8) ? "0" : NNVSIC_MODEL_DIGEST,
                                  (int32_t)sizeof(nnvsic_real) + ((how & 16) ? 4 : 0),
                                  (int32_t)sizeof(nnvsic_ctx) + ((how & 24) ? 0 : 8),
                                  (int32_t)sizeof(nnvsic_params) - ((how & 32) ? 8 : 0)));
        if (st != NNVSIC_E_ABI) {
            fail("init_abi status");
        }
        m->initialised = 0;
        break;
    default:
        st = seen(nnvsic_init(&m->ctx, &p, method));
        check_init(m, &p, method, st);
        break;
    }
}

static void do_misc(model *m, reader *r)
{
    uint8_t how = take(r);
    nnvsic_input in;
    nnvsic_output out;
    uint32_t c, f, w;
    int32_t a, b, d, e;
    memset(&in, 0, sizeof in);
    switch (how % 9) {
    case 0:
        if (seen(nnvsic_step(NULL, &in, &out)) != NNVSIC_E_ARG ||
            seen(nnvsic_step(&m->ctx, NULL, &out)) != NNVSIC_E_ARG ||
            seen(nnvsic_step(&m->ctx, &in, NULL)) != NNVSIC_E_ARG) {
            fail("step with NULL");
        }
        break;
    case 1: {
        static nnvsic_real st[NNVSIC_STATE_SIZE];
        nnvsic_status s;
        memcpy(st, nnvsic_state(&m->ctx), sizeof st);
        st[take(r) % NNVSIC_STATE_SIZE] = (how & 8) ? (nnvsic_real)NAN : st[0];
        s = seen(nnvsic_set_state(&m->ctx, st));
        if (s != (!m->initialised ? NNVSIC_E_NOT_INIT
                                  : (how & 8) ? NNVSIC_E_NONFINITE : NNVSIC_OK)) {
            fail("set_state status");
        }
        if (seen(nnvsic_set_state(&m->ctx, NULL)) != NNVSIC_E_ARG ||
            seen(nnvsic_set_state(NULL, st)) != NNVSIC_E_ARG) {
            fail("set_state with NULL");
        }
        break;
    }
    case 2:
        if (seen(nnvsic_check_params(NULL)) != NNVSIC_E_ARG ||
            seen(nnvsic_set_params(&m->ctx, NULL)) != NNVSIC_E_ARG ||
            seen(nnvsic_set_params(NULL, &m->params)) != NNVSIC_E_ARG ||
            seen(nnvsic_reset(NULL)) != NNVSIC_E_ARG ||
            seen(nnvsic_init(NULL, &m->params, 0)) != NNVSIC_E_ARG ||
            seen(nnvsic_init_abi(NULL, &m->params, 0, NNVSIC_MODEL_DIGEST, 8, 0, 0)) !=
                NNVSIC_E_ARG ||
            nnvsic_state(NULL) != NULL || nnvsic_get_params(NULL) != NULL) {
            fail("NULL arguments");
        }
        break;
    case 3:
        nnvsic_counters(&m->ctx, &c, &f, &w);
        nnvsic_counters(&m->ctx, NULL, NULL, NULL);
        nnvsic_counters(NULL, &c, &f, &w);
        if (m->initialised && c > (uint32_t)m->steps) {
            fail("counters");
        }
        break;
    case 4: {
        int code = (int)(int8_t)take(r) % 14;
        if (nnvsic_status_name(code) == NULL || nnvsic_phase_name(code) == NULL) {
            fail("status name");
        }
        break;
    }
    case 6: { /* the F/T front-end's calls (nnvsic_ft.h) */
        nnvsic_real bias[6];
        int arm = take(r) % 3; /* 2 is no sensor */
        nnvsic_status want = !m->initialised                 ? NNVSIC_E_NOT_INIT
                             : m->params.ft.tare_cycles < 1     ? NNVSIC_E_ARG
                             : m->phase != NNVSIC_PHASE_IDLE    ? NNVSIC_E_PHASE
                                                                : NNVSIC_OK;
        if (seen(nnvsic_tare(&m->ctx)) != want || seen(nnvsic_tare(NULL)) != NNVSIC_E_ARG) {
            fail("tare status");
        }
        if (want == NNVSIC_OK) {
            m->phase = NNVSIC_PHASE_TARE;
        }
        want = arm == 2 ? NNVSIC_E_ARG : !m->initialised ? NNVSIC_E_NOT_INIT : NNVSIC_OK;
        if (seen(nnvsic_ft_bias(&m->ctx, arm, bias)) != want ||
            seen(nnvsic_ft_bias(NULL, 0, bias)) != NNVSIC_E_ARG ||
            seen(nnvsic_ft_bias(&m->ctx, 0, NULL)) != NNVSIC_E_ARG) {
            fail("ft_bias status");
        }
        break;
    }
    case 5:
        nnvsic_struct_sizes(&a, &b, &d, &e);
        nnvsic_struct_sizes(NULL, NULL, NULL, NULL);
        if (a != (int32_t)sizeof(nnvsic_ctx) || b != (int32_t)sizeof(nnvsic_params)) {
            fail("struct sizes");
        }
        break;
    default: {
        nnvsic_status s = seen(nnvsic_reset(&m->ctx));
        if (s != (m->initialised ? NNVSIC_OK : NNVSIC_E_NOT_INIT)) {
            fail("reset status");
        }
        if (m->initialised) {
            model_reset(m);
        }
        break;
    }
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static model m;
    reader r = {data, size, 0};
    nnvsic_input in;
    uint32_t seq[2];
    int method = take(&r) % NNVSIC_N_METHODS, n_mut = take(&r) % 4, k;
    long n_ops = 16 + (long)(take(&r) | (take(&r) & 1) << 8); /* 16 ... 527 */
    nnvsic_params p = nnvsic_default_params;
    nnvsic_status st;

    memset(&m, 0, sizeof m);
    for (k = 0; k < n_mut; ++k) {
        mutate(&p, &r);
    }
    st = seen(nnvsic_init(&m.ctx, &p, method));
    check_init(&m, &p, method, st);
    seq[0] = take32(&r);
    seq[1] = seq[0] + 1u;
    memset(&in, 0, sizeof in);
    for (k = 0; k < n_ops; ++k) {
        uint8_t op = take(&r);
        if (!m.initialised && op % 4 != 3) { /* most of the time, start again */
            nnvsic_params good = params_ok(&m.params) ? m.params : nnvsic_default_params;
            st = seen(nnvsic_init(&m.ctx, &good, method));
            check_init(&m, &good, method, st);
        }
        if (r.pos >= r.size || op < 200) {
            make_input(&m, &r, &in, seq);
            do_step(&m, &in);
        } else if (op < 212) {
            do_set_params(&m, &r);
        } else if (op < 222) {
            do_reinit(&m, &r, method);
        } else if (op < 236) {
            do_command(&m, &r);
        } else {
            do_misc(&m, &r);
        }
    }
    return 0;
}

static void print_statuses(void)
{
    int k, reached = 0;
    printf("statuses:");
    for (k = 0; k < N_STATUS; ++k) {
        if (status_count[k] > 0) {
            printf(" %s=%ld", nnvsic_status_name(k + LOWEST_STATUS), status_count[k]);
            reached++;
        }
    }
    printf(" (%d of %d); phases:", reached, NNVSIC_W_TRACKING - LOWEST_STATUS + 1);
    for (k = 0; k < NNVSIC_N_PHASES; ++k) {
        printf(" %s=%ld", nnvsic_phase_name(k) + 13, phase_count[k]);
    }
    printf("\n");
}

#ifdef NNVSIC_LIBFUZZER
/* libFuzzer's main runs the target; the histogram is printed when it exits. */
__attribute__((constructor)) static void at_start(void)
{
    atexit(print_statuses);
}
#else
/* One seeded input of 0 to 511 bytes into buf (a 64-bit LCG): the seeded run and the libFuzzer
 * seed corpus draw the same inputs. Returns its length. */
static size_t random_input(unsigned long *seed, uint8_t *buf)
{
    size_t len, i;
    *seed = *seed * 6364136223846793005UL + 1442695040888963407UL;
    len = (size_t)((*seed >> 33) % 512);
    for (i = 0; i < len; ++i) {
        *seed = *seed * 6364136223846793005UL + 1442695040888963407UL;
        buf[i] = (uint8_t)(*seed >> 56);
    }
    return len;
}

/* fuzz_step [EXECUTIONS] [SEED]: seeded random bytes; fuzz_step --replay FILE...: saved inputs
 * (a libFuzzer corpus), for the coverage report. */
int main(int argc, char **argv)
{
    static uint8_t buf[4096];
    long n = argc > 1 ? atol(argv[1]) : 2000, k;
    unsigned long seed = argc > 2 ? strtoul(argv[2], NULL, 10) : 1;
    if (argc > 3 && strcmp(argv[1], "--seeds") == 0) { /* a seed corpus for libFuzzer */
        n = atol(argv[3]);
        for (k = 0; k < n; ++k) {
            char name[4096];
            FILE *fh;
            size_t len = random_input(&seed, buf);
            snprintf(name, sizeof name, "%s/seed-%04ld", argv[2], k);
            fh = fopen(name, "wb");
            if (fh == NULL || fwrite(buf, 1, len, fh) != len) {
                fprintf(stderr, "cannot write %s\n", name);
                return 2;
            }
            fclose(fh);
        }
        return 0;
    }
    if (argc > 1 && strcmp(argv[1], "--replay") == 0) {
        for (k = 2; k < argc; ++k) {
            FILE *fh = fopen(argv[k], "rb");
            size_t len;
            if (fh == NULL) {
                fprintf(stderr, "cannot open %s\n", argv[k]);
                return 2;
            }
            len = fread(buf, 1, sizeof buf, fh);
            fclose(fh);
            LLVMFuzzerTestOneInput(buf, len);
        }
        printf("fuzz: %d inputs replayed, 0 contract violations; ", argc - 2);
        print_statuses();
        return 0;
    }
    for (k = 0; k < n; ++k) {
        size_t len = random_input(&seed, buf);
        LLVMFuzzerTestOneInput(buf, len);
    }
    printf("fuzz: %ld executions, 0 contract violations; ", n);
    print_statuses();
    return 0;
}
#endif
