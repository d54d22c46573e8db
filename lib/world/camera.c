/* MORSE's CameraFP, headless (camera.h). */
#include "world/camera.h"

#include <math.h>
#include <string.h>

void morsim__camera_euler_to_R(const double euler[3], double R[9]) {
  double cr = cos(euler[0]), sr = sin(euler[0]);
  double cp = cos(euler[1]), sp = sin(euler[1]);
  double cy = cos(euler[2]), sy = sin(euler[2]);
  double m[9] = {cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
                 sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
                 -sp,     cp * sr,                cp * cr};
  memcpy(R, m, sizeof m);
}

void morsim__camera_place(morsim__camera *c, const double p[3], const double euler[3]) {
  memcpy(c->p, p, sizeof c->p);
  morsim__camera_euler_to_R(euler, c->R);
  memcpy(c->start_p, c->p, sizeof c->p);
  memcpy(c->start_R, c->R, sizeof c->R);
}

void morsim__camera_default(morsim__camera *c) {
  static const double p[3] = MORSIM__CAMERA_LOCATION, e[3] = MORSIM__CAMERA_ROTATION;
  memset(c, 0, sizeof *c);
  morsim__camera_place(c, p, e);
  c->lens = MORSIM__CAMERA_FOCAL_LENGTH;
  c->near = MORSIM__CAMERA_CLIP_START;
  c->far = MORSIM__CAMERA_CLIP_END;
}

void morsim__camera_projection(const morsim__camera *c, double m[16]) {
  if (c->proj_set) {
    memcpy(m, c->proj, sizeof c->proj);
    return;
  }
  /* RAS_FramingManager::ComputeDefaultFrustum, sensor fit AUTO with a
   * landscape view: the sensor width spans the view's width. */
  double half = (MORSIM__CAMERA_SENSOR_WIDTH / 2.0) * c->near / c->lens;
  double right = half, left = -half;
  double top = half / MORSIM__CAMERA_ASPECT, bottom = -top;
  double n = c->near, f = c->far;
  double out[16] = {2.0 * n / (right - left), 0.0, (right + left) / (right - left), 0.0,
                    0.0, 2.0 * n / (top - bottom), (top + bottom) / (top - bottom), 0.0,
                    0.0, 0.0, -(f + n) / (f - n), -2.0 * f * n / (f - n),
                    0.0, 0.0, -1.0, 0.0};
  memcpy(m, out, sizeof out);
}

void morsim__camera_transform(const morsim__camera *c, double m[16]) {
  for (int i = 0; i < 3; i++) {
    for (int j = 0; j < 3; j++) m[4 * i + j] = c->R[3 * i + j];
    m[4 * i + 3] = c->p[i];
  }
  m[12] = m[13] = m[14] = 0.0;
  m[15] = 1.0;
}
