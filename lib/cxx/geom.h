/* Rigid-body geometry for the C layers, computed with Eigen behind this
 * C interface. Conventions (MORSE reference §4.0): rotation matrices are
 * 3x3 row-major double[9]; Euler angles are MORSE's roll about X, pitch
 * about Y, yaw about Z with R = Rz(yaw) * Ry(pitch) * Rx(roll); quaternions
 * are double[4] in the order x, y, z, w. */
#ifndef MORSIM_CXX_GEOM_H
#define MORSIM_CXX_GEOM_H

#ifdef __cplusplus
extern "C" {
#endif

/* A rigid transform: position plus rotation. */
typedef struct morsim__xform {
  double p[3];
  double R[9];
} morsim__xform;

void morsim__xform_identity(morsim__xform *t);
void morsim__xform_from_euler(morsim__xform *t, const double p[3], double roll, double pitch,
                              double yaw);
void morsim__xform_to_euler(const morsim__xform *t, double *roll, double *pitch, double *yaw);
/* out = a * b (b expressed in a's frame, e.g. world = robot * local). */
void morsim__xform_compose(const morsim__xform *a, const morsim__xform *b, morsim__xform *out);
/* out = inverse(a) * b (b expressed in a's frame). */
void morsim__xform_relative(const morsim__xform *a, const morsim__xform *b, morsim__xform *out);
/* v_out = R * v (rotate only) and its inverse R^T * v. */
void morsim__rotate(const double R[9], const double v[3], double out[3]);
void morsim__rotate_inv(const double R[9], const double v[3], double out[3]);

void morsim__quat_from_rot(const double R[9], double q[4]);
void morsim__rot_from_quat(const double q[4], double R[9]);

/* The rotation vector of R (its axis times its angle in [0, pi], radians):
 * the log map, so R = exp([w]x). A relative rotation over dt seconds,
 * divided by dt, is the angular velocity in the frame it is expressed in. */
void morsim__rot_log(const double R[9], double w[3]);
/* out = a x b (out may alias a or b). */
void morsim__cross(const double a[3], const double b[3], double out[3]);

/* Angle normalised to (-pi, pi]. */
double morsim__angle_normalize(double a);

#ifdef __cplusplus
}
#endif

#endif
