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
/** A real literal of nnvsic_real's precision: NNVSIC_R(0.5) is 0.5f in float32 builds. */
#define NNVSIC_R(x) x##f
#else
typedef double nnvsic_real;
#define NNVSIC_R(x) x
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
    NNVSIC_E_METHOD = -11        /**< a known method (NNVSIC_METHOD_*) that this build does
                                      not hold: generate with --methods naming it */
} nnvsic_status;

#ifdef __cplusplus
}
#endif

#endif /* NNVSIC_TYPES_H */
