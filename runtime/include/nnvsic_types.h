/**
 * @file nnvsic_types.h
 * @brief The real type and the status codes of every nnvsic function.
 */
#ifndef NNVSIC_TYPES_H
#define NNVSIC_TYPES_H

#ifdef __cplusplus
extern "C" {
#endif

#ifdef NNVSIC_FLOAT32
/** Floating-point type of every nnvsic interface (the generated code's casadi_real). */
typedef float nnvsic_real;
/** A real constant of nnvsic_real's precision: NNVSIC_R(0.5) is (float)(0.5) in float32
 *  builds. Any constant expression works (NNVSIC_R(DT), NNVSIC_R(1.0 / 3.0)): a cast, not
 *  token pasting, and still a constant expression for static initialisers. */
#define NNVSIC_R(x) ((nnvsic_real)(x))
#else
typedef double nnvsic_real;
#define NNVSIC_R(x) ((nnvsic_real)(x))
#endif

/**
 * Status of a call: 0 ok, positive a warning (the outputs are valid), negative a fault (the
 * controller state is left as it was and the outputs hold the last safe command). When
 * several warnings hold in one cycle the status is the largest of them; every one that holds
 * is a bit of nnvsic_output.flags (NNVSIC_FLAG_*).
 */
typedef enum {
    NNVSIC_OK = 0,               /**< success */
    NNVSIC_W_CMD_LIMITED = 1,    /**< a joint speed or the tool speed of the command was
                                      limited to qd_max / v_tool_max */
    NNVSIC_W_JOINT_LIMIT = 2,    /**< a joint command sits at its command limit (joint limit
                                      - q_margin): the arm cannot follow the commanded tool
                                      pose along that joint (out.sat_joint names it) */
    NNVSIC_W_TRACKING = 3,       /**< a measured tool point has been farther than track_warn
                                      from its commanded point for track_time
                                      (out.track_err) */
    NNVSIC_E_ARG = -1,           /**< a NULL pointer, an unknown method or arm index */
    NNVSIC_E_EVAL = -2,          /**< a generated function failed or produced NaN/Inf */
    NNVSIC_E_NONFINITE = -3,     /**< NaN or Inf in an input */
    NNVSIC_E_JOINT_RANGE = -4,   /**< a measured joint beyond its limits + q_fault_margin */
    NNVSIC_E_WRENCH_RANGE = -5,  /**< a sensor force or torque component beyond its range */
    NNVSIC_E_STALE_SENSOR = -6,  /**< a sensor sequence number did not advance for
                                      stale_cycles cycles */
    NNVSIC_E_FORCE_LIMIT = -7,   /**< internal force beyond f_internal_max: latched, the arms
                                      retreat along the grasp normals until nnvsic_reset */
    NNVSIC_E_PARAMS = -8,        /**< a parameter out of its range (nnvsic_init,
                                      nnvsic_set_params; see nnvsic_param_ranges) */
    NNVSIC_E_NOT_INIT = -9,      /**< the context was not initialised by nnvsic_init */
    NNVSIC_E_ABI = -10,          /**< nnvsic_init: the program was compiled against the headers
                                      of another build (scene, precision or struct layout
                                      differ from the library's); the context stays
                                      uninitialised, so nnvsic_step never runs */
    NNVSIC_E_METHOD = -11,       /**< a known method (NNVSIC_METHOD_*) that this build does
                                      not hold: generate with --methods naming it */
    NNVSIC_E_PHASE = -12         /**< nnvsic_command (nnvsic_tare): a command that the current
                                      phase does not allow; nothing changed (docs/runtime.md,
                                      "Lifecycle") */
} nnvsic_status;

/**
 * Phases of the task lifecycle (nnvsic_output.phase, nnvsic_phase). After nnvsic_init and
 * nnvsic_reset the context is IDLE; nnvsic_command moves it on (docs/runtime.md, "Lifecycle").
 */
typedef enum {
    NNVSIC_PHASE_IDLE = 0,     /**< holds q_rest, no squeeze; the object command stays at x_o0 */
    NNVSIC_PHASE_TARE = 1,     /**< as IDLE while a tare window runs with the arms still */
    NNVSIC_PHASE_APPROACH = 2, /**< the tools close the stand-off at approach_speed, f_d = 0 */
    NNVSIC_PHASE_SQUEEZE = 3,  /**< f_d ramps up over ramp_time; HOLD once done and both tools
                                    in contact */
    NNVSIC_PHASE_HOLD = 4,     /**< full f_d; the trajectory inputs are followed */
    NNVSIC_PHASE_RELEASE = 5,  /**< f_d ramps down over ramp_time, then the tools back off to
                                    the stand-off; then IDLE */
    NNVSIC_PHASE_RETREAT = 6,  /**< NNVSIC_E_FORCE_LIMIT latched: the retreat runs */
    NNVSIC_PHASE_FAULT = 7     /**< the retreat ended; NNVSIC_CMD_CLEAR (or nnvsic_reset) goes
                                    back to IDLE */
} nnvsic_phase_id;

/** Number of phases (NNVSIC_PHASE_* are 0 .. NNVSIC_N_PHASES - 1). */
#define NNVSIC_N_PHASES 8

/** Commands of nnvsic_command (0 is none: an unset int is refused). */
typedef enum {
    NNVSIC_CMD_GRASP = 1,   /**< IDLE: tare at rest (when tare is on), approach, squeeze, hold */
    NNVSIC_CMD_RELEASE = 2, /**< APPROACH, SQUEEZE, HOLD: release, back off, IDLE; TARE: cancel
                                 the window (the old bias stays), IDLE */
    NNVSIC_CMD_TARE = 3,    /**< IDLE: a tare window at rest, then IDLE (as nnvsic_tare) */
    NNVSIC_CMD_CLEAR = 4    /**< FAULT: clear the latched force fault, IDLE */
} nnvsic_command_id;

#ifdef __cplusplus
}
#endif

#endif /* NNVSIC_TYPES_H */
