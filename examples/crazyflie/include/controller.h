/* A minimal controller.h: the firmware's controller declarations and the out-of-tree
 * controller's entry points as
 * bitcraze/crazyflie-firmware release 2026.08 (commit 54f31e2) declares them in
 * src/modules/interface/controller/controller.h (the update's last argument is a
 * stabilizerStep_t since the stabilizer's tick was renamed; it was `const uint32_t tick`
 * before, the same type). Declared when CONFIG_CONTROLLER_OOT is set, as there. */
#ifndef __CONTROLLER_H__
#define __CONTROLLER_H__

#include "stabilizer_types.h"

/* The firmware's own controller selection, declared as there: an out-of-tree controller's file
 * sees these names (its globals must not collide with them, e.g. with controller()). */
typedef enum {
  ControllerTypeAutoSelect,
  ControllerTypePID,
  ControllerTypeMellinger,
  ControllerTypeINDI,
  ControllerTypeBrescianini,
  ControllerTypeLee,
#ifdef CONFIG_CONTROLLER_OOT
  ControllerTypeOot,
#endif
  ControllerType_COUNT,
} ControllerType;

void controllerInit(ControllerType controller);
bool controllerTest(void);
void controller(control_t *control, const setpoint_t *setpoint, const sensorData_t *sensors,
                const state_t *state, const stabilizerStep_t stabilizerStep);
ControllerType controllerGetType(void);
const char *controllerGetName(void);

#ifdef CONFIG_CONTROLLER_OOT
void controllerOutOfTreeInit(void);
bool controllerOutOfTreeTest(void);
void controllerOutOfTree(control_t *control, const setpoint_t *setpoint, const sensorData_t *sensors,
                         const state_t *state, const stabilizerStep_t stabilizerStep);
#endif

#endif /* __CONTROLLER_H__ */
