/* Model (1) of the paper in C, written from its equations (src/model.rs documents the same
 * model in Rust; this is an independent transcription for the C tests): state
 * chi = [x y z phi theta psi xdot ydot zdot p q r], ZXY Euler angles R = Rz(psi) Rx(phi) Ry(theta),
 * body rates w = (p, q, r):
 *   m qddot = -m g e3 + u1 R e3,   I wdot = u2 - w x (I w),   w = M(phi, theta) (phidot, thetadot, psidot)
 * with M = [[c_theta, 0, -c_phi s_theta], [0, 1, s_phi], [s_theta, 0, c_phi c_theta]], inverted as
 * phidot = c_theta p + s_theta r, psidot = (-s_theta p + c_theta r) / c_phi, thetadot = q - s_phi psidot.
 * RK4 with the command held. */
#ifndef QUADFLAT_TEST_PLANT_H
#define QUADFLAT_TEST_PLANT_H

#include <math.h>

typedef struct {
  double mass, gravity, inertia[3];
} plant_params;

static void plant_derivative(const plant_params *p, const double x[12], double u1, const double u2[3],
                             double dx[12]) {
  const double phi = x[3], theta = x[4], psi = x[5];
  const double sp = sin(phi), cp = cos(phi), st = sin(theta), ct = cos(theta);
  const double ss = sin(psi), cs = cos(psi);
  /* R e3, the third column of Rz(psi) Rx(phi) Ry(theta). */
  const double b3[3] = {cs * st + ss * sp * ct, ss * st - cs * sp * ct, cp * ct};
  const double w[3] = {x[9], x[10], x[11]};
  const double *I = p->inertia;
  for (int i = 0; i < 3; i++) {
    dx[i] = x[6 + i];
    dx[6 + i] = u1 / p->mass * b3[i];
  }
  dx[8] -= p->gravity;
  dx[3] = ct * w[0] + st * w[2];
  dx[5] = (-st * w[0] + ct * w[2]) / cp;
  dx[4] = w[1] - sp * dx[5];
  dx[9] = (u2[0] - (w[1] * I[2] * w[2] - w[2] * I[1] * w[1])) / I[0];
  dx[10] = (u2[1] - (w[2] * I[0] * w[0] - w[0] * I[2] * w[2])) / I[1];
  dx[11] = (u2[2] - (w[0] * I[1] * w[1] - w[1] * I[0] * w[0])) / I[2];
}

static void plant_step(const plant_params *p, double x[12], double u1, const double u2[3], double h) {
  double k[4][12], y[12];
  plant_derivative(p, x, u1, u2, k[0]);
  for (int i = 0; i < 12; i++) y[i] = x[i] + 0.5 * h * k[0][i];
  plant_derivative(p, y, u1, u2, k[1]);
  for (int i = 0; i < 12; i++) y[i] = x[i] + 0.5 * h * k[1][i];
  plant_derivative(p, y, u1, u2, k[2]);
  for (int i = 0; i < 12; i++) y[i] = x[i] + h * k[2][i];
  plant_derivative(p, y, u1, u2, k[3]);
  for (int i = 0; i < 12; i++) x[i] += h / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]);
}

/* The reference of the tests: a circle of radius r at angular rate w about (0, 0, z0), its yaw
 * turning at yaw_rate from yaw0; every derivative up to the fourth analytic. */
typedef struct {
  double radius, rate, altitude, yaw, yaw_rate;
} circle;

/* Position, velocity, acceleration, jerk, snap of axis x (0), y (1), z (2) at t. */
static void circle_axis(const circle *c, int axis, double t, double d[5]) {
  const double a = c->rate * t, r = c->radius, w = c->rate;
  const double s = sin(a), co = cos(a);
  if (axis == 0) {
    const double v[5] = {r * co, -r * w * s, -r * w * w * co, r * w * w * w * s, r * w * w * w * w * co};
    for (int i = 0; i < 5; i++) d[i] = v[i];
  } else if (axis == 1) {
    const double v[5] = {r * s, r * w * co, -r * w * w * s, -r * w * w * w * co, r * w * w * w * w * s};
    for (int i = 0; i < 5; i++) d[i] = v[i];
  } else {
    const double v[5] = {c->altitude, 0, 0, 0, 0};
    for (int i = 0; i < 5; i++) d[i] = v[i];
  }
}

#endif
