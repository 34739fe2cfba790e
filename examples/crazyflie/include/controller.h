/* A minimal controller.h: the out-of-tree controller's entry points as
 * bitcraze/crazyflie-firmware release 2026.08 (commit 54f31e2) declares them in
 * src/modules/interface/controller/controller.h (the update's last argument is a
 * stabilizerStep_t since the stabilizer's tick was renamed; it was `const uint32_t tick`
 * before, the same type). Declared when CONFIG_CONTROLLER_OOT is set, as there. */
#ifndef __CONTROLLER_H__
#define __CONTROLLER_H__

#include "stabilizer_types.h"

#ifdef CONFIG_CONTROLLER_OOT
void controllerOutOfTreeInit(void);
bool controllerOutOfTreeTest(void);
void controllerOutOfTree(control_t *control, const setpoint_t *setpoint, const sensorData_t *sensors,
                         const state_t *state, const stabilizerStep_t stabilizerStep);
#endif

#endif /* __CONTROLLER_H__ */
