/**
 * @file nnsim_plant.h
 * @brief Internal API of the C plant (nnsim_plant.c): one function per method of
 *        modelgen.sim.plants.analytic.Plant, with the same name and the same effect.
 */
#ifndef NNSIM_PLANT_H
#define NNSIM_PLANT_H

#include "nnsim.h"

/** Plant.__init__: encoders at q0, commands q0, object at its initial pose, first contacts. */
void nnsim_plant_init(nnsim_plant_state *s, const nnsim_plant_params *p);

/** Plant.read_sensors: the F/T readings [f; tau] the controller receives this period, with
 *  the period's random numbers z (NNSIM_NOISE_PER_PERIOD: noise z[0..11], jitter z[12..13]). */
void nnsim_plant_read_sensors(nnsim_plant_state *s, const nnsim_plant_params *p,
                              const double *z, double *w1, double *w2);

/** Plant.command: send this cycle's joint commands through the command links (jitter draws
 *  u[0], u[1]) and queue them for the servos (applied after the servo delay). */
void nnsim_plant_command(nnsim_plant_state *s, const nnsim_plant_params *p, const double *q1,
                         const double *q2, const double *u);

/** Plant.advance: one control period (n_sub sub-steps). */
void nnsim_plant_advance(nnsim_plant_state *s, const nnsim_plant_params *p);

/** ObjectParams.width: the true width w(t) (m). */
double nnsim_plant_width(const nnsim_plant_params *p, double t);

/** push_force: the sum of the profiles of the pushes along +Z at t (N; the trace's push_z). */
double nnsim_push_force(const nnsim_plant_params *p, double t);

/** push_wrench: the pushes' force (3) on the object's centre and torque (3) on it, in {W}, at
 * t; rot is R_WO (row-major 3 x 3, its column 1 y_O). */
void nnsim_push_wrench(const nnsim_plant_params *p, double t, const double *rot, double *force,
                       double *torque);

/** Plant.object_pose: [p; rpy] of the object (m, rad). */
void nnsim_plant_object_pose(const nnsim_plant_state *s, double *pose);

#endif /* NNSIM_PLANT_H */
