/* controller_quadflat.c: quadflat's flatness-based HOSM controller as an out-of-tree controller of
 * the Crazyflie firmware (bitcraze/crazyflie-firmware, release 2026.08: controller.h's
 * controllerOutOfTreeInit / controllerOutOfTreeTest / controllerOutOfTree with a
 * stabilizerStep_t). Build and flash: examples/crazyflie/README.md.
 *
 * What it does, every second stabilizer step (ATTITUDE_RATE, 500 Hz: the controller's Ts):
 *   - the measured state chi = [x y z phi theta psi xdot ydot zdot p q r] from the estimator's
 *     state_t (position, velocity: world frame, z up, m and m/s, as ours) and attitude
 *     quaternion (body to world), as our ZXY Euler angles R = Rz(psi) Rx(phi) Ry(theta), and the
 *     gyro's body rates (deg/s, converted to rad/s);
 *   - the reference jet from a position setpoint (mode.x, y, z == modeAbs): position, velocity,
 *     acceleration and jerk, snap 0 (the rule's feedforward is the rate of the jerk), the yaw
 *     setpoint in degrees (modeAbs, with attitudeRate.yaw as its rate) or a yaw rate
 *     (modeVelocity, integrated here from the yaw at the start), converted to rad;
 *   - the command in force/torque mode: control->thrustSi [N] and control->torque [N m] about
 *     the body axes (x forward, y left, z up: the body frame of the quaternion and of ours), which
 *     the firmware's power distribution turns into motor commands.
 * Without a position setpoint, or when the controller refuses a sample (a state or reference
 * outside its domain: tilt beyond 85 deg, thrust not positive, non-finite input), the command is
 * zero thrust and torque and the controller is reset on the next position setpoint.
 *
 * The yaw: the firmware's yaw (setpoint and legacy attitude) is the ZYX heading; ours is the
 * ZXY psi. They are equal at zero roll and pitch and differ by O(phi theta) when tilted; the
 * setpoint's yaw is taken as psi*.
 *
 * The vehicle: the firmware's platform constants (platform_defaults.h: CF_MASS, ARM_LENGTH,
 * THRUST_MIN, THRUST_MAX, THRUST2TORQUE; the defaults below are the Crazyflie 2.1+'s of
 * platform_defaults_cf2.h, 2026.08), the inertia of Foerster's identification (the firmware's
 * controller_lee.c), the motors' X layout and spin as power_distribution_quadrotor.c mixes them,
 * and RotorPy's motor time constant of the Crazyflie; issue 8's design rule
 * (quadflat_config_design) turns them into gains, time scales and differentiator constants. */
#include <math.h>
#include <stdbool.h>
#include <stdint.h>

#include "controller.h"
#include "quadflat.h"
#include "stabilizer_types.h"

#ifdef CRAZYFLIE_FW
#define DEBUG_MODULE "QUADFLAT"
#include "debug.h"
#include "platform_defaults.h"
#endif

#ifndef DEBUG_PRINT
#define DEBUG_PRINT(...) ((void)0)
#endif
#ifndef CF_MASS
#define CF_MASS 0.029f /* kg */
#endif
#ifndef ARM_LENGTH
#define ARM_LENGTH 0.046f /* m */
#endif
#ifndef THRUST_MIN
#define THRUST_MIN 0.012817578393224994f /* N per motor */
#endif
#ifndef THRUST_MAX
#define THRUST_MAX 0.12f /* N per motor */
#endif
#ifndef THRUST2TORQUE
#define THRUST2TORQUE 0.0069928948992470565f /* m: reaction moment per unit thrust */
#endif
/* RotorPy's crazyflie_params.py tau_m (Eschmann et al. 2024) [s]. */
#define QUADFLAT_MOTOR_TIME_CONSTANT 0.072
#define QUADFLAT_GRAVITY 9.81

/* Zeroed: holds no controller until init. Not `controller`: controller.h declares the
 * stabilizer's controller(). */
static QuadflatController oot_controller;
static bool initialized;              /* controllerOutOfTreeInit built it */
static bool running;                  /* reset on the current run of position setpoints */
static float yaw_reference;           /* psi* [rad] while the setpoint gives a yaw rate */

static float radians_of(float degrees) { return degrees * (float)(3.14159265358979323846 / 180.0); }

/* The Crazyflie 2.x as the design rule reads it (the header comment: the sources). Motor i
 * (M1..M4) sits at (+a, -a), (-a, -a), (-a, +a), (+a, +a) with a = ARM_LENGTH / sqrt 2, and its
 * reaction moment has the sign -1, +1, -1, +1: the mixing of power_distribution_quadrotor.c,
 * F_i = T/4 - (y_i tau_x - x_i tau_y) / (4 a^2) ... - d_i tau_z / (4 THRUST2TORQUE). Its thrust
 * is described on a normalised command u in [sqrt(THRUST_MIN / THRUST_MAX), 1]:
 * F(u) = THRUST_MAX u^2, M(u) = THRUST2TORQUE THRUST_MAX u^2. */
static QuadflatVehicle crazyflie(void) {
  const double a = 0.70710678118654752 * (double)ARM_LENGTH;
  const QuadflatVehicle vehicle = {
      .mass = (double)CF_MASS,
      .has_gravity = true,
      .gravity = QUADFLAT_GRAVITY,
      .inertia = {16.571710e-6, 16.655602e-6, 29.261652e-6},
      .rotor_positions = {{a, -a, 0.0}, {-a, -a, 0.0}, {-a, a, 0.0}, {a, a, 0.0}},
      .rotor_directions = {-1.0, 1.0, -1.0, 1.0},
      .thrust_curve = {(double)THRUST_MAX, 0.0},
      .moment_curve = {(double)THRUST2TORQUE * (double)THRUST_MAX, 0.0},
      .rotor_speed_range = {sqrt((double)THRUST_MIN / (double)THRUST_MAX), 1.0},
      .motor_time_constant = QUADFLAT_MOTOR_TIME_CONSTANT,
      .has_motor_time_constant_down = false,
      .has_rotor_drag = false,
  };
  return vehicle;
}

/* Our ZXY Euler angles of the body-to-world rotation of the unit quaternion q: with
 * R = Rz(psi) Rx(phi) Ry(theta), R21 = sin phi, (R20, R22) = cos phi (-sin theta, cos theta),
 * (R01, R11) = cos phi (-sin psi, cos psi); R from q as the firmware's math3d.h quat2rotmat. */
static void euler_zxy(const quaternion_t *q, float *phi, float *theta, float *psi) {
  const float x = q->x, y = q->y, z = q->z, w = q->w;
  const float r01 = 2.0f * (x * y - z * w);
  const float r11 = 1.0f - 2.0f * (x * x + z * z);
  const float r20 = 2.0f * (x * z - y * w);
  const float r21 = 2.0f * (y * z + x * w);
  const float r22 = 1.0f - 2.0f * (x * x + y * y);
  *phi = atan2f(r21, hypotf(r20, r22));
  *theta = atan2f(-r20, r22);
  *psi = atan2f(-r01, r11);
}

/* chi from the estimator's state and the gyro. */
static void measured_state(const state_t *state, const sensorData_t *sensors, float chi[QUADFLAT_STATE_LEN]) {
  chi[QUADFLAT_STATE_X] = state->position.x;
  chi[QUADFLAT_STATE_Y] = state->position.y;
  chi[QUADFLAT_STATE_Z] = state->position.z;
  euler_zxy(&state->attitudeQuaternion, &chi[QUADFLAT_STATE_PHI], &chi[QUADFLAT_STATE_THETA],
            &chi[QUADFLAT_STATE_PSI]);
  chi[QUADFLAT_STATE_X_D1] = state->velocity.x;
  chi[QUADFLAT_STATE_Y_D1] = state->velocity.y;
  chi[QUADFLAT_STATE_Z_D1] = state->velocity.z;
  chi[QUADFLAT_STATE_P] = radians_of(sensors->gyro.x);
  chi[QUADFLAT_STATE_Q] = radians_of(sensors->gyro.y);
  chi[QUADFLAT_STATE_R] = radians_of(sensors->gyro.z);
}

/* The reference jet of a position setpoint; false for any other setpoint. dt: the time since the
 * last sample (the yaw rate's integration). */
static bool reference_jet(const setpoint_t *setpoint, float dt, float jet[QUADFLAT_REFERENCE_LEN]) {
  const setpoint_mode_t *mode = &setpoint->mode;
  if (mode->x != modeAbs || mode->y != modeAbs || mode->z != modeAbs) {
    return false;
  }
  const float position[3] = {setpoint->position.x, setpoint->position.y, setpoint->position.z};
  const float velocity[3] = {setpoint->velocity.x, setpoint->velocity.y, setpoint->velocity.z};
  const float acceleration[3] = {setpoint->acceleration.x, setpoint->acceleration.y,
                                 setpoint->acceleration.z};
  const float jerk[3] = {setpoint->jerk.x, setpoint->jerk.y, setpoint->jerk.z};
  const int start[3] = {QUADFLAT_REFERENCE_X, QUADFLAT_REFERENCE_Y, QUADFLAT_REFERENCE_Z};
  for (int axis = 0; axis < 3; axis++) {
    jet[start[axis] + 0] = position[axis];
    jet[start[axis] + 1] = velocity[axis];
    jet[start[axis] + 2] = acceleration[axis];
    jet[start[axis] + 3] = jerk[axis];
    jet[start[axis] + 4] = 0.0f;
  }
  float yaw_rate = 0.0f;
  if (mode->yaw == modeAbs) {
    yaw_reference = radians_of(setpoint->attitude.yaw);
    yaw_rate = radians_of(setpoint->attitudeRate.yaw);
  } else if (mode->yaw == modeVelocity) {
    yaw_rate = radians_of(setpoint->attitudeRate.yaw);
    yaw_reference += yaw_rate * dt;
  }
  jet[QUADFLAT_REFERENCE_PSI] = yaw_reference;
  jet[QUADFLAT_REFERENCE_PSI_D1] = yaw_rate;
  jet[QUADFLAT_REFERENCE_PSI_D2] = 0.0f;
  return true;
}

static void stop(control_t *control) {
  control->thrustSi = 0.0f;
  control->torqueX = 0.0f;
  control->torqueY = 0.0f;
  control->torqueZ = 0.0f;
}

void controllerOutOfTreeInit(void) {
  char message[160];
  const QuadflatVehicle vehicle = crazyflie();
  QuadflatDesignRule rule;
  QuadflatConfig config;
  initialized = false;
  running = false;
  if (quadflat_abi_version() != QUADFLAT_ABI_VERSION) {
    /* quadflat.h is not the library's: its structs may not be the library's size. */
    DEBUG_PRINT("quadflat: header ABI %u, library ABI %u\n", (unsigned)QUADFLAT_ABI_VERSION,
                (unsigned)quadflat_abi_version());
    return;
  }
  quadflat_design_rule_default(&rule);
  rule.sample_time = 1.0 / ATTITUDE_RATE;
  QuadflatStatus status =
      quadflat_config_design(&vehicle, &rule, QUADFLAT_MODEL_RIGID_BODY, &config, message, sizeof message);
  if (status == QUADFLAT_STATUS_OK) {
    status = quadflat_controller_init(&oot_controller, &config, message, sizeof message);
  }
  if (status != QUADFLAT_STATUS_OK) {
    DEBUG_PRINT("quadflat: no controller: %s\n", message);
    return;
  }
  initialized = true;
}

bool controllerOutOfTreeTest(void) { return initialized; }

void controllerOutOfTree(control_t *control, const setpoint_t *setpoint, const sensorData_t *sensors,
                         const state_t *state, const stabilizerStep_t stabilizerStep) {
  control->controlMode = controlModeForceTorque;
  if (!RATE_DO_EXECUTE(ATTITUDE_RATE, stabilizerStep)) {
    return; /* the last command stays in *control */
  }
  /* t only needs to be finite: a float holds the step exactly for 4.6 hours. */
  const float t = (float)stabilizerStep / RATE_MAIN_LOOP;
  float chi[QUADFLAT_STATE_LEN];
  float jet[QUADFLAT_REFERENCE_LEN];
  measured_state(state, sensors, chi);
  if (!running) {
    yaw_reference = chi[QUADFLAT_STATE_PSI];
  }
  if (!initialized || !reference_jet(setpoint, 1.0f / ATTITUDE_RATE, jet)) {
    stop(control);
    running = false;
    return;
  }
  QuadflatStatus status = QUADFLAT_STATUS_OK;
  if (!running) {
    status = quadflat_controller_reset(&oot_controller, t, chi, jet);
  }
  QuadflatCommand command;
  if (status == QUADFLAT_STATUS_OK) {
    status = quadflat_controller_step(&oot_controller, t, chi, jet, &command);
  }
  if (status != QUADFLAT_STATUS_OK) {
    if (running) {
      char message[160];
      quadflat_controller_error(&oot_controller, message, sizeof message);
      DEBUG_PRINT("quadflat: %s\n", message);
    }
    stop(control);
    running = false;
    return;
  }
  running = true;
  control->thrustSi = command.thrust;
  control->torqueX = command.torque[0];
  control->torqueY = command.torque[1];
  control->torqueZ = command.torque[2];
}
