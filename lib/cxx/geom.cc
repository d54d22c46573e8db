#include "cxx/geom.h"

#include <Eigen/Geometry>
#include <cmath>

namespace {

using Mat3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
using Vec3 = Eigen::Vector3d;

Eigen::Map<Mat3> mat(double *R) { return Eigen::Map<Mat3>(R); }
Eigen::Map<const Mat3> mat(const double *R) { return Eigen::Map<const Mat3>(R); }
Eigen::Map<Vec3> vec(double *v) { return Eigen::Map<Vec3>(v); }
Eigen::Map<const Vec3> vec(const double *v) { return Eigen::Map<const Vec3>(v); }

}  // namespace

extern "C" {

void morsim__xform_identity(morsim__xform *t) {
  vec(t->p).setZero();
  mat(t->R).setIdentity();
}

void morsim__xform_from_euler(morsim__xform *t, const double p[3], double roll, double pitch,
                              double yaw) {
  vec(t->p) = vec(p);
  mat(t->R) = (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
               Eigen::AngleAxisd(roll, Vec3::UnitX()))
                  .toRotationMatrix();
}

void morsim__xform_to_euler(const morsim__xform *t, double *roll, double *pitch, double *yaw) {
  auto R = mat(t->R);
  // A level rotation (a kinematic robot's, a yaw alone): the same numbers
  // without hypot and two of the atan2s. atan2(+-0, x > 0) is +-0 (C's
  // Annex F), and hypot(a, b) >= max(|a|, |b|) decides the branch below.
  if (R(2, 0) == 0 && R(2, 1) == 0 && R(2, 2) > 0 &&
      (std::fabs(R(0, 0)) > 16 * 1e-12 || std::fabs(R(1, 0)) > 16 * 1e-12)) {
    *roll = R(2, 1);
    *pitch = -R(2, 0);
    *yaw = std::atan2(R(1, 0), R(0, 0));
    return;
  }
  // Blender's Matrix.to_euler('XYZ') for R = Rz * Ry * Rx.
  double cy = std::hypot(R(0, 0), R(1, 0));
  if (cy > 16 * 1e-12) {
    *roll = std::atan2(R(2, 1), R(2, 2));
    *pitch = std::atan2(-R(2, 0), cy);
    *yaw = std::atan2(R(1, 0), R(0, 0));
  } else {  // gimbal lock: put everything in roll
    *roll = std::atan2(-R(1, 2), R(1, 1));
    *pitch = std::atan2(-R(2, 0), cy);
    *yaw = 0.0;
  }
}

void morsim__xform_compose(const morsim__xform *a, const morsim__xform *b, morsim__xform *out) {
  Mat3 R = mat(a->R) * mat(b->R);
  Vec3 p = mat(a->R) * vec(b->p) + vec(a->p);
  mat(out->R) = R;
  vec(out->p) = p;
}

void morsim__xform_relative(const morsim__xform *a, const morsim__xform *b, morsim__xform *out) {
  Mat3 Rt = mat(a->R).transpose();
  Mat3 R = Rt * mat(b->R);
  Vec3 p = Rt * (vec(b->p) - vec(a->p));
  mat(out->R) = R;
  vec(out->p) = p;
}

void morsim__rotate(const double R[9], const double v[3], double out[3]) {
  Vec3 r = mat(R) * vec(v);
  vec(out) = r;
}

void morsim__rotate_inv(const double R[9], const double v[3], double out[3]) {
  Vec3 r = mat(R).transpose() * vec(v);
  vec(out) = r;
}

void morsim__quat_from_rot(const double R[9], double q[4]) {
  Eigen::Quaterniond Q(Mat3(mat(R)));
  Q.normalize();
  q[0] = Q.x();
  q[1] = Q.y();
  q[2] = Q.z();
  q[3] = Q.w();
}

void morsim__rot_from_quat(const double q[4], double R[9]) {
  Eigen::Quaterniond Q(q[3], q[0], q[1], q[2]);
  if (Q.squaredNorm() < 1e-300) Q = Eigen::Quaterniond::Identity();
  mat(R) = Q.normalized().toRotationMatrix();
}

void morsim__rot_log(const double R[9], double w[3]) {
  Eigen::AngleAxisd aa{Mat3(mat(R))};
  Vec3 r = aa.axis() * aa.angle();
  if (!r.allFinite()) r.setZero();
  vec(w) = r;
}

void morsim__cross(const double a[3], const double b[3], double out[3]) {
  Vec3 c = vec(a).cross(vec(b));
  vec(out) = c;
}

double morsim__angle_normalize(double a) {
  if (!std::isfinite(a)) return a;
  a = std::fmod(a, 2 * M_PI);
  if (a <= -M_PI) a += 2 * M_PI;
  if (a > M_PI) a -= 2 * M_PI;
  return a;
}

}  // extern "C"
