/**
 * @file nnsim_plant.h
 * @brief Internal API of the C plant (nnsim_plant.c): one function per method of
 *        modelgen.sim.plant.Plant, with the same name and the same effect.
 */
#ifndef NNSIM_PLANT_H
#define NNSIM_PLANT_H

#include "nnsim.h"

/** Plant.__init__: encoders at q0, commands q0, object at its initial pose, first contacts. */
void nnsim_plant_init(nnsim_plant_state *s, const nnsim_plant_params *p);

/** Plant.read_sensors: raw F/T readings [f; tau] of both sensors, with the noise z (12). */
void nnsim_plant_read_sensors(const nnsim_plant_state *s, const nnsim_plant_params *p,
                              const double *z, double *w1, double *w2);

/** Plant.command: queue this cycle's joint commands (applied after the delay). */
void nnsim_plant_command(nnsim_plant_state *s, const nnsim_plant_params *p, const double *q1,
                         const double *q2);

/** Plant.advance: one control period (n_sub sub-steps). */
void nnsim_plant_advance(nnsim_plant_state *s, const nnsim_plant_params *p);

/** ObjectParams.width: the true width w(t) (m). */
double nnsim_plant_width(const nnsim_plant_params *p, double t);

/** push_force: the sum of the push profiles at t (N along +Z). */
double nnsim_push_force(const nnsim_plant_params *p, double t);

/** Plant.object_pose: [p; rpy] of the object (m, rad). */
void nnsim_plant_object_pose(const nnsim_plant_state *s, double *pose);

#endif /* NNSIM_PLANT_H */
