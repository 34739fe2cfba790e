/* A C program closing a loop through the C ABI (quadflat.h): RotorPy's Crazyflie under the
 * design rule at 500 Hz (quadflat_config_design), in f32 through libquadflat_ffi, flying model (1)
 * (plant.h, double precision, the vehicle's mass and inertia 5 % above the controller's model)
 * along a circle of 0.5 m radius at 1 rad/s with a turning yaw, from 5 cm and 0.1 rad off it,
 * for 10 s. Run by ffi/tests/c_programs.rs.
 *
 *   closed_loop [degrees | estimator | estimator-in-g]
 *
 * Exit status 0 if the loop converged (every step succeeded and the largest position error over
 * the last 2 s is below a tenth of the initial one), 1 if not, 2 if a check of the API's error
 * paths failed. `degrees` hands the controller the body rates in deg/s (the Crazyflie gyro's
 * unit) instead of rad/s: a convention error the criterion must catch (the test requires status
 * 1 then). `estimator` puts the state and disturbance estimator in place of the differentiators
 * (RotorPy's stated motion-capture and accelerometer noise densities) and hands it, before each
 * step, the specific force of the last sample (model (1)'s: thrust / mass along z_B, what an
 * accelerometer on this plant reads); `estimator-in-g` hands it that force in g (the Crazyflie
 * accelerometer's unit): a convention error the criterion must catch too. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "plant.h"
#include "quadflat.h"

#define SAMPLE_TIME 2e-3
#define SUBSTEPS 4
#define DURATION 10.0
#define WINDOW 2.0

static QuadflatController controller;

static QuadflatVehicle crazyflie(void) {
  const double d = 0.043 * 0.70710678118;
  const QuadflatVehicle v = {
      .mass = 0.03,
      .has_gravity = true,
      .gravity = 9.81,
      .inertia = {1.43e-5, 1.43e-5, 2.89e-5},
      .rotor_positions = {{d, d, 0}, {d, -d, 0}, {-d, -d, 0}, {-d, d, 0}},
      .rotor_directions = {1, -1, 1, -1},
      .thrust_curve = {2.3e-8, 0},
      .moment_curve = {7.8e-10, 0},
      .rotor_speed_range = {0, 2500},
      .motor_time_constant = 0.072,
  };
  return v;
}

static const circle reference = {.radius = 0.5, .rate = 1.0, .altitude = 1.0, .yaw = 0.2, .yaw_rate = 0.3};

static void reference_jet(double t, float jet[QUADFLAT_REFERENCE_LEN]) {
  const int start[3] = {QUADFLAT_REFERENCE_X, QUADFLAT_REFERENCE_Y, QUADFLAT_REFERENCE_Z};
  for (int axis = 0; axis < 3; axis++) {
    double d[5];
    circle_axis(&reference, axis, t, d);
    for (int k = 0; k < 5; k++) jet[start[axis] + k] = (float)d[k];
  }
  jet[QUADFLAT_REFERENCE_PSI] = (float)(reference.yaw + reference.yaw_rate * t);
  jet[QUADFLAT_REFERENCE_PSI_D1] = (float)reference.yaw_rate;
  jet[QUADFLAT_REFERENCE_PSI_D2] = 0.0f;
}

static double position_error(const double x[12], const float jet[QUADFLAT_REFERENCE_LEN]) {
  const double e[3] = {x[0] - jet[QUADFLAT_REFERENCE_X], x[1] - jet[QUADFLAT_REFERENCE_Y],
                       x[2] - jet[QUADFLAT_REFERENCE_Z]};
  return sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
}

/* The error paths: zeroed storage, a non-finite measurement, the texts. */
static int check_errors(const float chi[QUADFLAT_STATE_LEN], const float jet[QUADFLAT_REFERENCE_LEN]) {
  static QuadflatController zeroed;
  QuadflatCommand command;
  char text[96];
  if (quadflat_controller_step(&zeroed, 0.0f, chi, jet, &command) != QUADFLAT_STATUS_NOT_INITIALIZED) return 1;
  if (strcmp(quadflat_status_message(QUADFLAT_STATUS_NOT_RESET), "controller stepped before reset") != 0) return 1;
  float bad[QUADFLAT_STATE_LEN];
  memcpy(bad, chi, sizeof bad);
  bad[QUADFLAT_STATE_R] = NAN;
  if (quadflat_controller_step(&controller, 0.0f, bad, jet, &command) != QUADFLAT_STATUS_NON_FINITE) return 1;
  quadflat_controller_error(&controller, text, sizeof text);
  if (strcmp(text, "non-finite state") != 0) return 1;
  return 0;
}

/* The estimator on RotorPy's stated noise densities (its MotionCapture and Imu: position
 * 5e-4 m/sqrt(Hz), velocity 1e-3 m/s/sqrt(Hz), attitude 5e-4 rad/sqrt(Hz), accelerometer
 * 0.038^2 m/s^2/sqrt(Hz) as RotorPy writes it), the disturbance's q = 10^(3/4) (mcu/replay's
 * DISTURBANCE_DENSITY, derived there), the vehicle's motor lag and the disturbance's prior at
 * the reset sigma_d0 = g (the schema's default). */
static void use_estimator(QuadflatConfig *config, double motor_time_constant) {
  const QuadflatEstimator estimator = {
      .position_noise_density = 5e-4,
      .has_velocity_noise_density = true,
      .velocity_noise_density = 1e-3,
      .attitude_noise_density = 5e-4,
      .has_accelerometer = true,
      .accelerometer = {.noise_density = 0.038 * 0.038},
      .disturbance_density = 5.623413251903491,
      .motor_time_constant = motor_time_constant,
      .initial_disturbance = 9.81,
  };
  config->derivative_source = QUADFLAT_DERIVATIVE_SOURCE_ESTIMATOR;
  config->estimator = estimator;
}

int main(int argc, char **argv) {
  const char *mode = argc > 1 ? argv[1] : "";
  const int degrees = strcmp(mode, "degrees") == 0;
  const int in_g = strcmp(mode, "estimator-in-g") == 0;
  const int estimator = in_g || strcmp(mode, "estimator") == 0;
  char message[160];
  if (quadflat_abi_version() != QUADFLAT_ABI_VERSION) {
    printf("quadflat.h is ABI %u, the library %u\n", (unsigned)QUADFLAT_ABI_VERSION, (unsigned)quadflat_abi_version());
    return 2;
  }
  const QuadflatVehicle vehicle = crazyflie();
  QuadflatDesignRule rule;
  QuadflatConfig config;
  quadflat_design_rule_default(&rule);
  rule.sample_time = SAMPLE_TIME;
  if (quadflat_config_design(&vehicle, &rule, QUADFLAT_MODEL_RIGID_BODY, &config, message, sizeof message) != QUADFLAT_STATUS_OK) {
    printf("no configuration: %s\n", message);
    return 2;
  }
  if (estimator) use_estimator(&config, vehicle.motor_time_constant);
  if (quadflat_controller_init(&controller, &config, message, sizeof message) != QUADFLAT_STATUS_OK) {
    printf("no controller: %s\n", message);
    return 2;
  }
  const plant_params plant = {.mass = 1.05 * config.nominal.mass,
                              .gravity = config.nominal.gravity,
                              .inertia = {1.05 * config.nominal.inertia[0], 1.05 * config.nominal.inertia[1],
                                          1.05 * config.nominal.inertia[2]}};
  float jet[QUADFLAT_REFERENCE_LEN];
  reference_jet(0.0, jet);
  double x[12] = {0};
  x[0] = jet[QUADFLAT_REFERENCE_X] + 0.05;
  x[1] = jet[QUADFLAT_REFERENCE_Y] - 0.03;
  x[2] = jet[QUADFLAT_REFERENCE_Z] + 0.04;
  x[5] = jet[QUADFLAT_REFERENCE_PSI] + 0.1;
  x[6] = jet[QUADFLAT_REFERENCE_X_D1];
  x[7] = jet[QUADFLAT_REFERENCE_Y_D1];
  const double initial = position_error(x, jet);
  double worst = 0.0;
  const long samples = (long)(DURATION / SAMPLE_TIME + 0.5);
  QuadflatCommand command = {0};
  for (long k = 0; k < samples; k++) {
    const double t = (double)k * SAMPLE_TIME;
    reference_jet(t, jet);
    float chi[QUADFLAT_STATE_LEN];
    for (int i = 0; i < QUADFLAT_STATE_LEN; i++) chi[i] = (float)x[i];
    if (degrees) {
      for (int i = QUADFLAT_STATE_P; i <= QUADFLAT_STATE_R; i++) chi[i] = (float)(x[i] * 180.0 / 3.14159265358979323846);
    }
    QuadflatStatus status = QUADFLAT_STATUS_OK;
    if (k == 0) {
      status = quadflat_controller_reset(&controller, (float)t, chi, jet);
      if (status == QUADFLAT_STATUS_OK && check_errors(chi, jet) != 0) {
        printf("an error path misbehaved\n");
        return 2;
      }
    }
    if (status == QUADFLAT_STATUS_OK && estimator && k > 0) {
      /* The last sample's specific force: its thrust over the plant's mass, along z_B. */
      const float unit = in_g ? (float)(1.0 / plant.gravity) : 1.0f;
      const float force[3] = {0.0f, 0.0f, (float)(command.thrust / plant.mass) * unit};
      status = quadflat_controller_accelerometer(&controller, force);
    }
    if (status == QUADFLAT_STATUS_OK) status = quadflat_controller_step(&controller, (float)t, chi, jet, &command);
    if (status != QUADFLAT_STATUS_OK) {
      quadflat_controller_error(&controller, message, sizeof message);
      printf("step %ld (t = %.3f s): %s: %s\n", k, t, quadflat_status_message(status), message);
      return 1;
    }
    const double u2[3] = {command.torque[0], command.torque[1], command.torque[2]};
    for (int s = 0; s < SUBSTEPS; s++) plant_step(&plant, x, command.thrust, u2, SAMPLE_TIME / SUBSTEPS);
    reference_jet(t + SAMPLE_TIME, jet);
    if (t + SAMPLE_TIME > DURATION - WINDOW) {
      const double e = position_error(x, jet);
      worst = e > worst ? e : worst;
    }
  }
  const int converged = isfinite(worst) && worst < 0.1 * initial;
  printf("closed loop%s%s: initial position error %.3e m, largest over the last %.0f s %.3e m: %s\n",
         degrees ? " (body rates in deg/s)" : "",
         estimator ? (in_g ? " (estimator, accelerometer in g)" : " (estimator, accelerometer)") : "", initial, WINDOW, worst, converged ? "converged" : "not converged");
  return converged ? 0 : 1;
}
