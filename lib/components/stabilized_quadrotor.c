/* StabilizedQuadrotor: a stabilized quadrotor as a linear model (MORSE
 * actuators/stabilized_quadrotor.py and helpers/filt2.py, reference §4.2),
 * kinematic, for the QUAD2012 robot (no body): it writes the robot's
 * position and orientation every tick. Second-order filters (wn 10,
 * zeta 0.7 for roll phi, pitch theta and yaw psi; wn 3, zeta 0.5 for the
 * altitude) follow the commands; psi_c is a yaw increment (the yaw filter
 * chases its own value minus psi_c). The vertical acceleration
 * 10 + 9 (h_c - h) - 4.2 vz, in the body frame, rotated into the world
 * frame, minus 10, is integrated into the velocity, the velocity into the
 * position; there is no friction, so a zero theta_c keeps the speed.
 *
 * Services: set_cons(phi, theta, psi, h), psi added to psi_c, as MORSE's;
 * stop(), which works here (MORSE's called Filt2.init, declared without
 * `self`, and always failed): the velocity is zeroed, the roll and pitch
 * filters and their commands go back to 0, the yaw filter comes to rest at
 * the current yaw with psi_c 0, and the altitude command stays, so the
 * robot hovers where it is (doc/compatibility.md). */
#include <math.h>

#include "components/component.h"

/* helpers/filt2.py's Filt2, Yann's second-order filter. */
typedef struct filt2 {
  double wn, ksi;
  double x[4], xn[2];
} filt2;

static void filt2_simulate(filt2 *f, double u, double dt) {
  f->xn[0] = f->x[0] + (f->x[3] + f->x[1]) * dt / 2.0;
  f->xn[1] += (f->x[2] + f->wn * f->wn * (u - f->x[0]) - 2.0 * f->ksi * f->wn * f->x[1]) * dt / 2.0;
  f->x[2] = f->wn * f->wn * (u - f->x[0]) - 2.0 * f->ksi * f->wn * f->x[1];
  f->x[3] = f->x[1];
  f->x[0] = f->xn[0];
  f->x[1] = f->xn[1];
}

/* At rest at `value` (MORSE's intended init, the xn half included). */
static void filt2_rest(filt2 *f, double value) {
  f->x[0] = f->xn[0] = value;
  f->x[1] = f->x[2] = f->x[3] = f->xn[1] = 0.0;
}

typedef struct stabilized_quadrotor_state {
  double theta_c, phi_c, psi_c, h_c;
  /* internal */
  double v[3];
  filt2 f_phi, f_theta, f_psi, f_h;
} stabilized_quadrotor_state;

#define ST stabilized_quadrotor_state

/* MORSE's doc strings, byte for byte. */
static const morsim__field stabilized_quadrotor_fields[] = {
    MORSIM__F(ST, theta_c, MORSIM__F_DOUBLE, .unit = "rad",
              .doc = "Commands the pitch of the quadrotor. It is directly                      "
                     "related to the quadrotor acceleration on the x axis."),
    MORSIM__F(ST, phi_c, MORSIM__F_DOUBLE, .unit = "rad",
              .doc = "Commands the roll of the quadrotor. It is directly                      "
                     "related to the quadrotor acceleration on the y axis."),
    MORSIM__F(ST, psi_c, MORSIM__F_DOUBLE, .unit = "rad",
              .doc = "Commands the yaw of the quadrotor."),
    MORSIM__F(ST, h_c, MORSIM__F_DOUBLE, .unit = "m", .doc = "Commands the z of the quadrotor."),
};

static int stabilized_quadrotor_init(morsim__object *self, morsim__ctx *ctx) {
  (void)ctx;
  ST *s = MORSIM__STATE(self, ST);
  s->f_phi = (filt2){.wn = 10.0, .ksi = 0.7};
  s->f_theta = (filt2){.wn = 10.0, .ksi = 0.7};
  s->f_psi = (filt2){.wn = 10.0, .ksi = 0.7};
  s->f_h = (filt2){.wn = 3.0, .ksi = 0.5};
  return 0;
}

static void stabilized_quadrotor_tick(morsim__object *self, morsim__ctx *ctx) {
  ST *s = MORSIM__STATE(self, ST);
  morsim__object *robot = self->robot;
  if (!robot) return;
  double dt = self->frequency > 0 ? 1.0 / self->frequency : ctx->dt;
  filt2_simulate(&s->f_phi, s->phi_c, dt);
  filt2_simulate(&s->f_theta, s->theta_c, dt);
  filt2_simulate(&s->f_psi, s->f_psi.x[0] - s->psi_c, dt);
  filt2_simulate(&s->f_h, s->h_c, dt);

  morsim__xform t, rot;
  morsim__object_world_xform(robot, &t);
  const double zero[3] = {0, 0, 0};
  morsim__xform_from_euler(&rot, zero, s->f_phi.x[0], s->f_theta.x[0], s->f_psi.x[0]);
  double h = t.p[2];
  const double acc_b[3] = {0.0, 0.0, 10.0 + 9.0 * (s->h_c - h) - 2.0 * 0.7 * 3.0 * s->v[2]};
  double acc_i[3];
  morsim__rotate(rot.R, acc_b, acc_i);
  s->v[0] += dt * acc_i[0];
  s->v[1] += dt * acc_i[1];
  s->v[2] += dt * (acc_i[2] - 10.0);
  double p[3];
  for (int i = 0; i < 3; i++) p[i] = t.p[i] + dt * s->v[i];
  /* A position outside the world leaves the robot where it is. */
  morsim__robot_force_pose(self, ctx, p, rot.R);
}

static const morsim__param cons_params[] = {
    {"phi", MORSIM__P_NUMBER, NULL},
    {"theta", MORSIM__P_NUMBER, NULL},
    {"psi", MORSIM__P_NUMBER, NULL},
    {"h", MORSIM__P_NUMBER, NULL},
};

/* set_cons(phi, theta, psi, h): as the stream's fields, psi added to psi_c. */
static morsim__call_status set_cons(morsim__call *call, morsim__object *self,
                                    const morsim__arg *a) {
  (void)call;
  ST *s = MORSIM__STATE(self, ST);
  s->phi_c = a[0].num;
  s->theta_c = a[1].num;
  s->psi_c = s->psi_c + a[2].num;
  s->h_c = a[3].num;
  return MORSIM__CALL_DONE;
}

static morsim__call_status stop(morsim__call *call, morsim__object *self, const morsim__arg *a) {
  (void)call;
  (void)a;
  ST *s = MORSIM__STATE(self, ST);
  s->v[0] = s->v[1] = s->v[2] = 0.0;
  s->phi_c = s->theta_c = s->psi_c = 0.0;
  filt2_rest(&s->f_phi, 0.0);
  filt2_rest(&s->f_theta, 0.0);
  filt2_rest(&s->f_psi, s->f_psi.x[0]);
  return MORSIM__CALL_DONE;
}

static const morsim__service stabilized_quadrotor_services[] = {
    MORSIM__SERVICE("set_cons", set_cons, cons_params, 0, MORSIM__POLICY_NONE),
    MORSIM__SERVICE_NOARGS("stop", stop),
};

const morsim__type morsim__type_stabilized_quadrotor = {
    .name = "StabilizedQuadrotor",
    .kind = MORSIM_KIND_ACTUATOR,
    .state_size = sizeof(ST),
    MORSIM__FIELDS(stabilized_quadrotor_fields),
    MORSIM__SERVICES(stabilized_quadrotor_services),
    .frequency = 60.0,
    .init = stabilized_quadrotor_init,
    .tick = stabilized_quadrotor_tick,
};
