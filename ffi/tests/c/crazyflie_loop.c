/* The Crazyflie out-of-tree controller (examples/crazyflie/controller_quadflat.c) driven as the
 * firmware's stabilizer drives it: controllerOutOfTreeInit, controllerOutOfTreeTest, then
 * controllerOutOfTree every 1 ms stabilizer step with the firmware's types (setpoint_t, state_t,
 * sensorData_t in its units: degrees, deg/s, the attitude as a body-to-world quaternion x, y, z,
 * w), its force/torque command (control_t.thrustSi, torque) flying model (1) (plant.h; the
 * example's vehicle, mass and inertia 5 % above it) for 10 s along a circle setpoint of 0.5 m
 * radius at 1 rad/s with a turning yaw, from 5 cm and 0.1 rad off. Run by
 * ffi/tests/c_programs.rs.
 *
 *   crazyflie_loop [conjugate]
 *
 * Exit status 0 if the loop converged (the largest position error over the last 2 s below a
 * tenth of the initial one), 1 if not, 2 if a check of the example's behaviour failed (test
 * function, no command without a position setpoint). `conjugate` gives the estimator's
 * quaternion as world-to-body: a convention error the criterion must catch. The quaternion is
 * built here as the Hamilton product q_z(psi) q_x(phi) q_y(theta) of R = Rz(psi) Rx(phi) Ry(theta),
 * not from the example's rotation formulas. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "controller.h"
#include "plant.h"
#include "stabilizer_types.h"

/* The example's vehicle constants (its defaults: the Crazyflie 2.1+). */
#define CF_MASS 0.029
#define DURATION 10.0
#define WINDOW 2.0
#define PI 3.14159265358979323846

typedef struct {
  double w, x, y, z;
} quat;

static quat product(quat a, quat b) {
  const quat q = {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
                  a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
  return q;
}

static quat attitude(double phi, double theta, double psi) {
  const quat qz = {cos(psi / 2), 0, 0, sin(psi / 2)};
  const quat qx = {cos(phi / 2), sin(phi / 2), 0, 0};
  const quat qy = {cos(theta / 2), 0, sin(theta / 2), 0};
  return product(product(qz, qx), qy);
}

static const circle reference = {.radius = 0.5, .rate = 1.0, .altitude = 1.0, .yaw = 0.2, .yaw_rate = 0.3};

static void position_setpoint(double t, setpoint_t *sp) {
  double d[3][5];
  for (int axis = 0; axis < 3; axis++) circle_axis(&reference, axis, t, d[axis]);
  memset(sp, 0, sizeof *sp);
  sp->position.x = (float)d[0][0], sp->position.y = (float)d[1][0], sp->position.z = (float)d[2][0];
  sp->velocity.x = (float)d[0][1], sp->velocity.y = (float)d[1][1], sp->velocity.z = (float)d[2][1];
  sp->acceleration.x = (float)d[0][2], sp->acceleration.y = (float)d[1][2], sp->acceleration.z = (float)d[2][2];
  sp->jerk.x = (float)d[0][3], sp->jerk.y = (float)d[1][3], sp->jerk.z = (float)d[2][3];
  sp->attitude.yaw = (float)((reference.yaw + reference.yaw_rate * t) * 180.0 / PI);
  sp->attitudeRate.yaw = (float)(reference.yaw_rate * 180.0 / PI);
  sp->mode.x = sp->mode.y = sp->mode.z = modeAbs;
  sp->mode.yaw = modeAbs;
}

static void measure(const double x[12], int conjugate, state_t *state, sensorData_t *sensors) {
  memset(state, 0, sizeof *state);
  memset(sensors, 0, sizeof *sensors);
  quat q = attitude(x[3], x[4], x[5]);
  if (conjugate) q.x = -q.x, q.y = -q.y, q.z = -q.z;
  state->attitudeQuaternion.x = (float)q.x;
  state->attitudeQuaternion.y = (float)q.y;
  state->attitudeQuaternion.z = (float)q.z;
  state->attitudeQuaternion.w = (float)q.w;
  state->position.x = (float)x[0], state->position.y = (float)x[1], state->position.z = (float)x[2];
  state->velocity.x = (float)x[6], state->velocity.y = (float)x[7], state->velocity.z = (float)x[8];
  sensors->gyro.x = (float)(x[9] * 180.0 / PI);
  sensors->gyro.y = (float)(x[10] * 180.0 / PI);
  sensors->gyro.z = (float)(x[11] * 180.0 / PI);
}

static double position_error(const double x[12], const setpoint_t *sp) {
  const double e[3] = {x[0] - sp->position.x, x[1] - sp->position.y, x[2] - sp->position.z};
  return sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
}

int main(int argc, char **argv) {
  const int conjugate = argc > 1 && strcmp(argv[1], "conjugate") == 0;
  controllerOutOfTreeInit();
  if (!controllerOutOfTreeTest()) {
    printf("controllerOutOfTreeTest failed\n");
    return 2;
  }
  const plant_params plant = {.mass = 1.05 * CF_MASS,
                              .gravity = 9.81,
                              .inertia = {1.05 * 16.571710e-6, 1.05 * 16.655602e-6, 1.05 * 29.261652e-6}};
  setpoint_t setpoint;
  state_t state;
  sensorData_t sensors;
  control_t control;
  memset(&control, 0, sizeof control);
  position_setpoint(0.0, &setpoint);
  double x[12] = {0};
  x[0] = setpoint.position.x + 0.05;
  x[1] = setpoint.position.y - 0.03;
  x[2] = setpoint.position.z + 0.04;
  x[5] = 0.2 + 0.1;
  x[6] = setpoint.velocity.x;
  x[7] = setpoint.velocity.y;
  /* No position setpoint: no thrust. */
  setpoint_t idle;
  memset(&idle, 0, sizeof idle);
  measure(x, conjugate, &state, &sensors);
  control.thrustSi = 1.0f;
  controllerOutOfTree(&control, &idle, &sensors, &state, 2);
  if (control.controlMode != controlModeForceTorque || control.thrustSi != 0.0f) {
    printf("a command without a position setpoint\n");
    return 2;
  }
  const double initial = position_error(x, &setpoint);
  double worst = 0.0;
  const stabilizerStep_t steps = (stabilizerStep_t)(DURATION * RATE_MAIN_LOOP);
  const double h = 1.0 / RATE_MAIN_LOOP;
  for (stabilizerStep_t step = 0; step < steps; step++) {
    /* The stabilizer's time of this step (the example's t = step / 1000). */
    const double t = (double)step * h;
    position_setpoint(t, &setpoint);
    measure(x, conjugate, &state, &sensors);
    controllerOutOfTree(&control, &setpoint, &sensors, &state, step);
    const double u2[3] = {control.torqueX, control.torqueY, control.torqueZ};
    plant_step(&plant, x, control.thrustSi, u2, h);
    if (!isfinite(x[0]) || fabs(x[3]) > 1.5 || fabs(x[4]) > 1.5) {
      printf("crazyflie loop%s: left the domain at t = %.3f s\n", conjugate ? " (conjugate quaternion)" : "", t);
      return 1;
    }
    if (t + h > DURATION - WINDOW) {
      position_setpoint(t + h, &setpoint);
      const double e = position_error(x, &setpoint);
      worst = e > worst ? e : worst;
    }
  }
  const int converged = isfinite(worst) && worst < 0.1 * initial;
  printf("crazyflie loop%s: initial position error %.3e m, largest over the last %.0f s %.3e m: %s\n",
         conjugate ? " (conjugate quaternion)" : "", initial, WINDOW, worst, converged ? "converged" : "not converged");
  return converged ? 0 : 1;
}
