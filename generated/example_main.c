/*
 * nnvsic generated file: DO NOT EDIT, regenerate with `make generate`.
 * file:      example_main.c (example firmware main: a control loop around nnvsic_step; not in the library)
 * made by:   template templates/example_main.c.j2
 * generator: modelgen 0.1.0 (CasADi 3.8.2, Pinocchio 4.1.0, Jinja2 3.1.6)
 * model:     scene 'default' from default.toml
 * digest:    sha256(config, URDFs) = 52503e6bde6a5dd75d3957c9726b6a5f0a710aad46a6a2a6784238915ccd759e
 */
/**
 * @file example_main.c
 * @brief Example firmware main of scene 'default': a 200 Hz loop around nnvsic_step.
 *
 * Not part of the library (it defines main): `make firmware-check` compiles it for the
 * Cortex-M targets and links it into a complete image with firmware/startup.c. The hardware
 * is stubbed by weak functions; a board support package overrides them with real drivers:
 *   wait_for_tick        block until the next control period (a 200 Hz timer)
 *   read_encoders        joint positions of both arms (rad|m)
 *   read_ft_sensor       raw F/T wrench of one arm in its sensor frame, and its sample number
 *   plan_object_pose     desired object pose, rate and acceleration for this cycle
 *   send_joint_commands  joint position commands to the servo drives
 *   on_fault             report a fault (log, LED, fieldbus)
 *   on_warning           report a joint at its limit or a tool off its command (the task
 *                        may stop; docs/firmware.md, "What each status means")
 *   enter_safe_state     brakes on after too many consecutive faults
 * Arm 1 has 9 joints, arm 2 9; methods in this build: cic, vdic, vsic, nnvsic.
 */
#include <stdint.h>

#include "nnvsic.h"

/** Consecutive faulty cycles before the brakes go on (200 cycles = 1 s). */
#define EXAMPLE_FAULT_LIMIT 200u

static nnvsic_ctx ctx;       /* caller-owned controller state, no heap */
static nnvsic_params params; /* a copy of the defaults; tune it, then nnvsic_set_params */
static nnvsic_input in;
static nnvsic_output out;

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

int main(void)
{
    uint32_t cycle = 0, consecutive_faults = 0, consecutive_warnings = 0;
    const uint32_t off_task = NNVSIC_FLAG_JOINT_LIMIT1 | NNVSIC_FLAG_JOINT_LIMIT2 |
                              NNVSIC_FLAG_TRACKING1 | NNVSIC_FLAG_TRACKING2;
    nnvsic_status st;

    params = nnvsic_default_params;
    if (nnvsic_init(&ctx, &params, NNVSIC_METHOD_NNVSIC) != NNVSIC_OK) {
        enter_safe_state();
    }
    for (;;) {
        wait_for_tick();
        read_encoders(in.q1, in.q2);
        read_ft_sensor(0, in.w1, &in.seq1);
        read_ft_sensor(1, in.w2, &in.seq2);
        plan_object_pose(cycle, in.xod, in.dxod, in.ddxod);
        st = nnvsic_step(&ctx, &in, &out);
        if (st < 0) {
            /* A fault: the state is unchanged and out.q_cmd* hold the last safe command (the
             * retreat for NNVSIC_E_FORCE_LIMIT, latched until nnvsic_reset). */
            ++consecutive_faults;
            on_fault(st, consecutive_faults);
            if (consecutive_faults >= EXAMPLE_FAULT_LIMIT && st != NNVSIC_E_FORCE_LIMIT) {
                enter_safe_state();
            }
        } else {
            consecutive_faults = 0;
            /* The command is safe to send, but the arm cannot do all that it is told. */
            if ((out.flags & off_task) != 0) {
                on_warning(st, out.flags, ++consecutive_warnings);
            } else {
                consecutive_warnings = 0;
            }
        }
        if (out.have_command) {
            send_joint_commands(out.q_cmd1, out.q_cmd2);
        }
        ++cycle;
    }
}
