/*
 * nnvsic generated file: DO NOT EDIT, regenerate with `make generate`.
 * file:      example_main.c (example firmware main: a control loop around nnvsic_step; not in the library)
 * made by:   template templates/example_main.c.j2
 * generator: nnvsic 0.1.0 (CasADi 3.8.2, Pinocchio 4.1.0, Jinja2 3.1.6)
 * model:     scene 'default' from default.toml
 * digest:    sha256(config, URDFs) = 52503e6bde6a5dd75d3957c9726b6a5f0a710aad46a6a2a6784238915ccd759e
 */
/**
 * @file example_main.c
 * @brief Example firmware main of scene 'default': a 200 Hz loop around nnvsic_step
 *        and the task lifecycle (docs/firmware.md, section 4).
 *
 * Not part of the library (it defines main): `make firmware-check` compiles it for the
 * Cortex-M targets and links it into a complete image with firmware/startup.c. The hardware
 * is stubbed by weak functions; a board support package overrides them with real drivers:
 *   wait_for_tick        block until the next control period (a 200 Hz timer)
 *   read_encoders        joint positions of both arms (rad|m)
 *   read_ft_sensor       raw F/T wrench of one arm in its sensor frame, and its sample number
 *   plan_object_pose     desired object pose, rate and acceleration, `cycle` cycles into the
 *                        hold (the path starts when the grasp holds)
 *   send_joint_commands  joint position commands to the servo drives
 *   grasp_pressed        the operator's grasp button (1: pressed since the last call)
 *   release_pressed      the operator's release button (1: pressed since the last call)
 *   fault_acknowledged   the operator acknowledged a force fault (1: since the last call)
 *   on_fault             report a fault (log, LED, fieldbus)
 *   on_warning           report a joint at its limit or a tool off its command
 *   enter_safe_state     brakes on after a second of faults that do not clear
 * The task is a state machine on the controller's phase (out.phase): IDLE waits for the grasp
 * button; TARE, APPROACH, SQUEEZE and HOLD run until the release button, or a second of
 * warnings that the arm cannot do what it is told, releases; RELEASE returns to IDLE by
 * itself; after NNVSIC_E_FORCE_LIMIT the retreat runs (RETREAT), then FAULT waits for the
 * operator's acknowledgement and NNVSIC_CMD_CLEAR returns to IDLE.
 * Arm 1 has 9 joints, arm 2 9; methods in this build: cic, vdic, vsic, nnvsic.
 */
#include <stdint.h>

#include "nnvsic.h"

/** Cycles of a fault that does not clear, or of a warning in a task (200 = 1 s). */
#define EXAMPLE_PERSIST_LIMIT 200u

static nnvsic_ctx ctx;       /* caller-owned controller state, no heap */
static nnvsic_params params; /* a copy of the defaults; tune it, then nnvsic_set_params */
static nnvsic_input in;
static nnvsic_output out;
static uint32_t path_cycle, consecutive_faults, consecutive_warnings;

__attribute__((weak)) void wait_for_tick(void)
{
}

/* Stub: the arms stand still at their rest posture. */
__attribute__((weak)) void read_encoders(nnvsic_real q1[NNVSIC_NQ1], nnvsic_real q2[NNVSIC_NQ2])
{
    int i;
    for (i = 0; i < NNVSIC_NQ1; ++i) {
        q1[i] = params.cycle[NNVSIC_PARAM_ARM1_Q_REST + i];
    }
    for (i = 0; i < NNVSIC_NQ2; ++i) {
        q2[i] = params.cycle[NNVSIC_PARAM_ARM2_Q_REST + i];
    }
}

/* Stub: no contact; the sample number advances, as a live sensor's does. */
__attribute__((weak)) void read_ft_sensor(int arm, nnvsic_real w[6], uint32_t *seq)
{
    static uint32_t count[2];
    int i;
    for (i = 0; i < 6; ++i) {
        w[i] = 0;
    }
    *seq = ++count[arm & 1];
}

/* Stub: hold the object at its initial pose. */
__attribute__((weak)) void plan_object_pose(uint32_t cycle, nnvsic_real xod[6],
                                            nnvsic_real dxod[6], nnvsic_real ddxod[6])
{
    int i;
    (void)cycle;
    for (i = 0; i < 6; ++i) {
        xod[i] = params.x_o0[i];
        dxod[i] = 0;
        ddxod[i] = 0;
    }
}

__attribute__((weak)) void send_joint_commands(const nnvsic_real q1[NNVSIC_NQ1],
                                               const nnvsic_real q2[NNVSIC_NQ2])
{
    (void)q1;
    (void)q2;
}

/* Stubs: no operator. */
__attribute__((weak)) int grasp_pressed(void)
{
    return 0;
}

__attribute__((weak)) int release_pressed(void)
{
    return 0;
}

__attribute__((weak)) int fault_acknowledged(void)
{
    return 0;
}

__attribute__((weak)) void on_fault(nnvsic_status status, uint32_t consecutive)
{
    (void)status;
    (void)consecutive;
}

__attribute__((weak)) void on_warning(nnvsic_status status, uint32_t flags, uint32_t consecutive)
{
    (void)status;
    (void)flags;
    (void)consecutive;
}

__attribute__((weak)) void enter_safe_state(void)
{
    for (;;) {
    }
}

/** Initialise the controller (IDLE: it holds the rest posture). */
void example_start(void)
{
    params = nnvsic_default_params;
    if (nnvsic_init(&ctx, &params, NNVSIC_METHOD_NNVSIC) != NNVSIC_OK) {
        enter_safe_state(); /* NNVSIC_E_ABI, _E_METHOD, _E_PARAMS or _E_ARG: a setup error */
    }
    path_cycle = consecutive_faults = consecutive_warnings = 0;
}

/** One control period: read, step, the task's state machine, send. */
void example_cycle(void)
{
    const uint32_t off_task = NNVSIC_FLAG_JOINT_LIMIT1 | NNVSIC_FLAG_JOINT_LIMIT2 |
                              NNVSIC_FLAG_TRACKING1 | NNVSIC_FLAG_TRACKING2;
    nnvsic_status st;

    wait_for_tick();
    read_encoders(in.q1, in.q2);
    read_ft_sensor(0, in.w1, &in.seq1);
    read_ft_sensor(1, in.w2, &in.seq2);
    /* the path runs from the hold on (the controller follows it in HOLD only) */
    path_cycle = nnvsic_phase(&ctx) == NNVSIC_PHASE_HOLD ? path_cycle + 1 : 0;
    plan_object_pose(path_cycle, in.xod, in.dxod, in.ddxod);
    st = nnvsic_step(&ctx, &in, &out);

    /* faults that do not latch (a sensor, a range, a NaN) hold the last safe command; one
     * that lasts a second puts the brakes on */
    consecutive_faults = (st < 0 && st != NNVSIC_E_FORCE_LIMIT) ? consecutive_faults + 1 : 0;
    if (st < 0) {
        on_fault(st, consecutive_faults);
    }
    if (consecutive_faults >= EXAMPLE_PERSIST_LIMIT) {
        enter_safe_state();
    }
    consecutive_warnings = (st > 0 && (out.flags & off_task) != 0) ? consecutive_warnings + 1 : 0;
    if (consecutive_warnings > 0) {
        on_warning(st, out.flags, consecutive_warnings);
    }

    /* the task, on the phase the next cycle runs in */
    switch (nnvsic_phase(&ctx)) {
    case NNVSIC_PHASE_IDLE: /* the rest posture: wait for the operator */
        if (grasp_pressed()) {
            (void)nnvsic_command(&ctx, NNVSIC_CMD_GRASP); /* tare at rest, approach, squeeze */
        }
        break;
    case NNVSIC_PHASE_TARE:
    case NNVSIC_PHASE_APPROACH:
    case NNVSIC_PHASE_SQUEEZE:
    case NNVSIC_PHASE_HOLD: /* a task: until the operator, or the arm, says stop */
        if (release_pressed() || consecutive_warnings >= EXAMPLE_PERSIST_LIMIT) {
            (void)nnvsic_command(&ctx, NNVSIC_CMD_RELEASE); /* ramp down, back off, IDLE */
        }
        break;
    case NNVSIC_PHASE_FAULT: /* the retreat has ended: the operator looks, then clears */
        if (fault_acknowledged()) {
            (void)nnvsic_command(&ctx, NNVSIC_CMD_CLEAR); /* IDLE: back to the rest posture */
        }
        break;
    default: /* RELEASE ends in IDLE by itself; RETREAT ends in FAULT (send its commands) */
        break;
    }
    if (out.have_command) {
        send_joint_commands(out.q_cmd1, out.q_cmd2); /* the last safe one on a fault */
    }
}

int main(void)
{
    example_start();
    for (;;) {
        example_cycle();
    }
}
