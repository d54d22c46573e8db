/* A sensor's own motion for the ComputationMode sensors (kinematics.h). */
#include "components/kinematics.h"

#include <string.h>

static const morsim__body *body_of(const morsim__object *self) {
  if (self->body) return self->body;
  return self->robot ? self->robot->body : NULL;
}

morsim__kin_mode morsim__kin_resolve(const morsim__object *self, const char *computation_mode) {
  int physics = body_of(self) != NULL;
  if (strcmp(computation_mode, "Automatic") == 0)
    return physics ? MORSIM__KIN_VELOCITY : MORSIM__KIN_POSITION;
  if (strcmp(computation_mode, "Velocity") == 0 && physics) return MORSIM__KIN_VELOCITY;
  return MORSIM__KIN_POSITION;
}

/* MORSE logged "Invalid configuration : Velocity computation without
 * physics" and left the component half initialised: the same error, once,
 * then Position. */
static morsim__kin_mode resolve_logged(morsim__kin *k, const morsim__object *self,
                                       const morsim__ctx *ctx, const char *computation_mode) {
  morsim__kin_mode mode = morsim__kin_resolve(self, computation_mode);
  if (mode == MORSIM__KIN_POSITION && strcmp(computation_mode, "Velocity") == 0 && !k->warned) {
    k->warned = 1;
    morsim__ctx_log(ctx, MORSIM_LOG_ERROR,
                    "%s: Invalid configuration : Velocity computation without physics "
                    "(finite differences of poses instead)",
                    self->name);
  }
  return mode;
}

/* The body's velocities moved to the sensor's point (world frame). */
static void body_velocity_at(const morsim__object *self, const morsim__xform *pose, double v[3],
                             double w[3]) {
  double lin[3], ang[3];
  morsim__object_velocity(self, lin, ang);
  morsim__xform robot;
  morsim__object_world_xform(self->robot ? self->robot : self, &robot);
  double r[3] = {pose->p[0] - robot.p[0], pose->p[1] - robot.p[1], pose->p[2] - robot.p[2]};
  double wr[3];
  morsim__cross(ang, r, wr);
  for (int i = 0; i < 3; i++) {
    v[i] = lin[i] + wr[i];
    w[i] = ang[i];
  }
}

static void keep(morsim__kin *k, morsim__kin_mode mode, double t, const morsim__xform *pose,
                 const double v[3], const double w[3], int have_vel) {
  k->mode = (int)mode;
  k->t = t;
  k->pose = *pose;
  for (int i = 0; i < 3; i++) {
    k->v[i] = have_vel ? v[i] : 0.0;
    k->w[i] = have_vel ? w[i] : 0.0;
  }
  k->have_vel = have_vel;
  if (k->n < 2) k->n++;
}

/* A first sample (no previous one): the pose, and the body's velocities
 * in Velocity mode. */
static void first(morsim__kin *k, const morsim__object *self, const morsim__ctx *ctx,
                  morsim__kin_mode mode, morsim__kin_sample *out) {
  k->n = 0;
  if (mode == MORSIM__KIN_VELOCITY) {
    body_velocity_at(self, &out->pose, out->v, out->w);
    out->has_vel = 1;
  }
  keep(k, mode, ctx->now, &out->pose, out->v, out->w, out->has_vel);
}

static void sample_init(morsim__kin_sample *out, const morsim__object *self,
                        morsim__kin_mode mode) {
  memset(out, 0, sizeof *out);
  out->mode = mode;
  morsim__object_world_xform(self, &out->pose);
  out->prev = out->pose;
}

void morsim__kin_start(morsim__kin *k, const morsim__object *self, const morsim__ctx *ctx,
                       const char *computation_mode) {
  morsim__kin_mode mode = resolve_logged(k, self, ctx, computation_mode);
  morsim__kin_sample s;
  sample_init(&s, self, mode);
  first(k, self, ctx, mode, &s);
}

int morsim__kin_update(morsim__kin *k, const morsim__object *self, const morsim__ctx *ctx,
                       const char *computation_mode, morsim__kin_sample *out) {
  morsim__kin_mode mode = resolve_logged(k, self, ctx, computation_mode);
  sample_init(out, self, mode);
  if (k->n == 0 || k->mode != (int)mode) {
    first(k, self, ctx, mode, out);
    return 0;
  }
  double dt = ctx->now - k->t;
  if (!(dt >= 1e-6)) {
    /* MORSE's `if self.dt < 1e-6: return` */
    out->pose = out->prev = k->pose;
    return 1;
  }
  out->dt = dt;
  out->prev = k->pose;
  if (mode == MORSIM__KIN_VELOCITY) {
    body_velocity_at(self, &out->pose, out->v, out->w);
  } else {
    morsim__xform rel;
    double rv[3];
    morsim__xform_relative(&k->pose, &out->pose, &rel);
    morsim__rot_log(rel.R, rv); /* in the previous sensor frame */
    morsim__rotate(k->pose.R, rv, out->w);
    for (int i = 0; i < 3; i++) {
      out->v[i] = (out->pose.p[i] - k->pose.p[i]) / dt;
      out->w[i] /= dt;
    }
  }
  out->has_vel = 1;
  if (k->have_vel) {
    for (int i = 0; i < 3; i++) {
      out->a[i] = (out->v[i] - k->v[i]) / dt;
      out->alpha[i] = (out->w[i] - k->w[i]) / dt;
    }
    out->has_acc = 1;
  }
  keep(k, mode, ctx->now, &out->pose, out->v, out->w, 1);
  return 0;
}
