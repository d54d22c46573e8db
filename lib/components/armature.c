/* Armature: MORSE's generic kinematic chain (actuators/armature.py,
 * reference §4.2) with the one model morsim has, the KUKA LWR arm of the
 * builder's KukaLWR (data/actuators/kuka_lwr.blend): seven revolute joints
 * kuka_1 .. kuka_7, their axes, bone lengths and limits read from that
 * file. The record holds each joint's target; every tick each joint turns
 * towards it at RotationSpeed (or the speed a service gave), and whatever
 * is mounted on the arm (morsim__object.parent: a Gripper, a Pose,
 * ArmaturePose) moves with its end effector (the kuka_7 segment). No
 * inverse kinematics: the IK services answer FAILED. */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "components/joints.h"

#define NJ MORSIM__KUKA_JOINTS
#define TRAJ_MAX 256 /* waypoints of one trajectory */

/* kuka_lwr.blend, in the armature's frame with every joint at 0: the
 * bones stand on its z axis, joint i turns about `axis[i]` through
 * (0, 0, head[i]); the tip of kuka_7 is at z = 1.3105. The limits are the
 * blend's IK limits (float32: 170 and 120 degrees). */
static const char *const joint_names[NJ] = {"kuka_1", "kuka_2", "kuka_3", "kuka_4",
                                            "kuka_5", "kuka_6", "kuka_7"};
static const double head_z[NJ] = {0.0, 0.3105, 0.5105, 0.7105, 0.9105, 1.1005, 1.1785};
/* (the tip of kuka_7, where the gripper of MORSE's tests sits, is at z = 1.3105) */
/* The world axis of each joint at rest (bone Y for the odd joints, which
 * points up; bone Z for the even ones, which is -y, +y, -y). */
static const double axis[NJ][3] = {{0, 0, 1}, {0, -1, 0}, {0, 0, 1}, {0, 1, 0},
                                   {0, 0, 1}, {0, -1, 0}, {0, 0, 1}};
/* Which of the bone's x, y, z is free (get_dofs). */
static const int dof_axis[NJ] = {1, 2, 1, 2, 1, 2, 1};
#define LIM_ODD 2.9670610427856445 /* float32(radians(170)) */
#define LIM_EVEN 2.0943961143493652 /* float32(radians(120)) */
static const double limit[NJ] = {LIM_ODD, LIM_EVEN, LIM_ODD, LIM_EVEN, LIM_ODD, LIM_EVEN, LIM_ODD};
/* |pose_head - pose_tail| of each bone (get_joints_length). */
static const double bone_length[NJ] = {0.31049999594688416, 0.20000001788139343,
                                       0.19999998807907104, 0.19999998807907104,
                                       0.1899999976158142,  0.07800006866455078,
                                       0.13199996948242188};

typedef struct traj_point {
  double pos[NJ];
  int npos;
  double tfs; /* time_from_start */
  int started;
} traj_point;

typedef struct armature_state {
  double target[NJ]; /* the record: kuka_1 .. kuka_7 */
  /* properties */
  double distance_tolerance, angle_tolerance, radial_speed, linear_speed, ik_radial_speed,
      ik_linear_speed;
  /* internal */
  double cur[NJ];
  double speed[NJ]; /* a service's speed for the joint; 0: RotationSpeed */
  double now; /* the time of the last tick */
  int traj_active;
  double traj_start;
  int traj_n;
  traj_point traj[TRAJ_MAX];
} armature_state;

#define JOINT_F(i)                                                                       \
  {.name = "kuka_" #i, .type = MORSIM__F_DOUBLE,                                         \
   .offset = offsetof(armature_state, target) + ((i) - 1) * sizeof(double),             \
   .size = sizeof(double), .unit = "rad",                                                \
   .doc = "the rotation of joint kuka_" #i " (root to tip), in radians"}

static const morsim__field armature_fields[] = {JOINT_F(1), JOINT_F(2), JOINT_F(3), JOINT_F(4),
                                                JOINT_F(5), JOINT_F(6), JOINT_F(7)};

static const morsim__field armature_props[] = {
    MORSIM__P(armature_state, distance_tolerance, "DistanceTolerance", MORSIM__F_DOUBLE,
              .def = 0.005, .unit = "m", .min = 0.0, .max = 1e3, .attr = "distance_tolerance",
              .doc = "Tolerance in meters when translating a joint"),
    MORSIM__P(armature_state, angle_tolerance, "AngleTolerance", MORSIM__F_DOUBLE, .def = 0.01,
              .unit = "rad", .min = 0.0, .max = M_PI, .attr = "angle_tolerance",
              .doc = "Tolerance in radians when rotating a joint"),
    MORSIM__P(armature_state, radial_speed, "RotationSpeed", MORSIM__F_DOUBLE, .def = 0.8,
              .unit = "rad/s", .min = 0.0, .max = 1e6, .attr = "radial_speed",
              .doc = "Global rotation speed for the armature rotational joints (in rad/s)"),
    MORSIM__P(armature_state, linear_speed, "LinearSpeed", MORSIM__F_DOUBLE, .def = 0.05,
              .unit = "m/s", .min = 0.0, .max = 1e6, .attr = "linear_speed",
              .doc = "Global linear speed for the armature prismatic joints (in m/s)"),
    MORSIM__P(armature_state, ik_radial_speed, "IKRotationSpeed", MORSIM__F_DOUBLE, .def = 0.5,
              .unit = "rad/s", .attr = "ik_target_radial_speed",
              .doc = "Default speed of IK target rotation (in rad/s)"),
    MORSIM__P(armature_state, ik_linear_speed, "IKLinearSpeed", MORSIM__F_DOUBLE, .def = 0.5,
              .unit = "m/s", .attr = "ik_target_linear_speed",
              .doc = "Default speed of IK target motion (in m/s)"),
};

const char *morsim__armature_joint_name(int i) { return i >= 0 && i < NJ ? joint_names[i] : NULL; }

int morsim__armature_joint_index(const char *name) {
  for (int i = 0; i < NJ; i++)
    if (strcmp(name, joint_names[i]) == 0) return i;
  return -1;
}

double morsim__armature_joint_value(const morsim__object *arm, int i) {
  return MORSIM__STATE(arm, armature_state)->cur[i];
}

double morsim__armature_joint_length(int i) { return bone_length[i]; }

static double clamp_joint(int i, double v) { return fmax(-limit[i], fmin(v, limit[i])); }

/* A rotation of `angle` about unit `axis`. */
static void axis_rotation(const double a[3], double angle, const double p[3], morsim__xform *out) {
  double c = cos(angle), s = sin(angle), t = 1.0 - c;
  double x = a[0], y = a[1], z = a[2];
  double R[9] = {t * x * x + c,     t * x * y - s * z, t * x * z + s * y,
                 t * x * y + s * z, t * y * y + c,     t * y * z - s * x,
                 t * x * z - s * y, t * y * z + s * x, t * z * z + c};
  memcpy(out->R, R, sizeof R);
  memcpy(out->p, p, sizeof out->p);
}

/* The end effector's motion: the chain's pose now times its pose at rest
 * inverted (a translation up to the tip of kuka_7). */
static void armature_child_xform(const morsim__object *self, morsim__xform *out) {
  const armature_state *s = MORSIM__STATE(self, armature_state);
  morsim__xform acc, step, tmp;
  morsim__xform_identity(&acc);
  double prev = 0.0;
  for (int i = 0; i < NJ; i++) {
    const double off[3] = {0, 0, head_z[i] - prev};
    axis_rotation(axis[i], s->cur[i], off, &step);
    morsim__xform_compose(&acc, &step, &tmp);
    acc = tmp;
    prev = head_z[i];
  }
  const double back[3] = {0, 0, -prev};
  morsim__xform to_rest;
  morsim__xform_identity(&to_rest);
  memcpy(to_rest.p, back, sizeof back);
  morsim__xform_compose(&acc, &to_rest, out);
}

static int armature_init(morsim__object *self, morsim__ctx *ctx) {
  armature_state *s = MORSIM__STATE(self, armature_state);
  for (int i = 0; i < NJ; i++) {
    s->cur[i] = 0.0;
    s->speed[i] = 0.0;
  }
  s->now = ctx->now;
  s->traj_active = 0;
  return 0;
}

/* MORSE's _exec_traj: starts each waypoint when its turn comes, with the
 * joint speeds that reach it on time, and completes the request after the
 * last one's time. */
static void exec_trajectory(morsim__object *self, armature_state *s, const morsim__ctx *ctx) {
  double t = ctx->now;
  if (t < s->traj_start) return;
  if (t > s->traj_start + s->traj[s->traj_n - 1].tfs) {
    s->traj_active = 0;
    if (self->running) morsim__ctx_complete(ctx, self, MORSIM__STATUS_SUCCESS, NULL);
  }
  for (int k = 0; k < s->traj_n; k++) {
    traj_point *p = &s->traj[k];
    double end = s->traj_start + p->tfs;
    if (p->started && end > t) break; /* on its way to this one */
    if (!p->started && end > t) {
      double allocated = end - t;
      for (int i = 0; i < p->npos; i++) {
        s->target[i] = clamp_joint(i, p->pos[i]);
        s->speed[i] = (s->target[i] - s->cur[i]) / allocated;
      }
      p->started = 1;
      break;
    }
    if (!p->started && t > end) p->started = 1; /* skipped (MORSE warned) */
  }
}

static void armature_tick(morsim__object *self, morsim__ctx *ctx) {
  armature_state *s = MORSIM__STATE(self, armature_state);
  s->now = ctx->now;
  if (s->traj_active) exec_trajectory(self, s, ctx);
  double f = self->frequency > 0 ? self->frequency : 1.0 / ctx->dt;
  int reached = 1;
  for (int i = 0; i < NJ; i++) {
    /* a target from the stream is clamped as the services clamp theirs */
    s->target[i] = clamp_joint(i, s->target[i]);
    double dist = s->target[i] - s->cur[i];
    if (fabs(dist) < s->angle_tolerance) continue;
    reached = 0;
    double speed = s->speed[i] != 0.0 ? fabs(s->speed[i]) : s->radial_speed;
    /* one step of speed / frequency, the last one stopping on the target
     * (MORSE's stepped over it by up to a step) */
    s->cur[i] += copysign(fmin(speed / f, fabs(dist)), dist);
  }
  if (reached) {
    if (!s->traj_active && self->running)
      morsim__ctx_complete(ctx, self, MORSIM__STATUS_SUCCESS, NULL);
    if (!s->traj_active)
      for (int i = 0; i < NJ; i++) s->speed[i] = 0.0;
  }
}

/* MORSE's interrupt: the joints stay where they are. */
static void armature_interrupt(morsim__object *self, morsim__ctx *ctx) {
  armature_state *s = MORSIM__STATE(self, armature_state);
  for (int i = 0; i < NJ; i++) {
    s->target[i] = s->cur[i];
    s->speed[i] = 0.0;
  }
  s->traj_active = 0;
}

/* ------------------------------------------------------------ services */

static int need_joint(morsim__call *call, const morsim__object *self, const char *joint) {
  int i = morsim__armature_joint_index(joint);
  if (i < 0)
    morsim__buf_printf(call->error, "Joint <%s> does not exist in armature %s", joint, self->name);
  return i;
}

/* Every joint of the arm is revolute: the prismatic services refuse each
 * one as MORSE's _get_prismatic did. */
static morsim__call_status not_prismatic(morsim__call *call, const morsim__object *self,
                                         const char *joint, const char *what) {
  if (need_joint(call, self, joint) < 0) return MORSIM__CALL_FAILED;
  morsim__buf_printf(call->error, "Joint %s is not a prismatic joint! %s", joint, what);
  return MORSIM__CALL_FAILED;
}

/* A speed argument: null (the property's) or a number. */
static int speed_arg(morsim__call *call, const morsim__arg *a, double *out) {
  *out = 0.0;
  if (!a->json || cJSON_IsNull(a->json)) return 0;
  if (!cJSON_IsNumber(a->json) || !isfinite(a->json->valuedouble)) {
    morsim__buf_puts(call->error, "speed must be a number or null");
    return -1;
  }
  *out = fabs(a->json->valuedouble);
  return 0;
}

static const morsim__param joint_value_params[] = {
    {"joint", MORSIM__P_STRING, NULL},
    {"rotation", MORSIM__P_NUMBER, NULL},
};

static morsim__call_status set_rotation(morsim__call *call, morsim__object *self,
                                        const morsim__arg *a) {
  armature_state *s = MORSIM__STATE(self, armature_state);
  int i = need_joint(call, self, a[0].str);
  if (i < 0) return MORSIM__CALL_FAILED;
  s->target[i] = s->cur[i] = clamp_joint(i, a[1].num);
  return MORSIM__CALL_DONE;
}

/* A JSON list of at most `max` numbers into v; its length, or -1. */
static int number_list(const cJSON *l, double *v, int max) {
  if (!cJSON_IsArray(l)) return -1;
  int n = 0;
  for (const cJSON *e = l->child; e; e = e->next) {
    if (!cJSON_IsNumber(e) || !isfinite(e->valuedouble)) return -1;
    if (n < max) v[n] = e->valuedouble;
    n++;
  }
  return n < max ? n : max; /* extra values are discarded, as MORSE's */
}

static const morsim__param rotations_params[] = {
    {"rotations", MORSIM__P_ANY, NULL},
};

static morsim__call_status set_rotations(morsim__call *call, morsim__object *self,
                                         const morsim__arg *a) {
  armature_state *s = MORSIM__STATE(self, armature_state);
  double v[NJ];
  int n = number_list(a[0].json, v, NJ);
  if (n < 0) {
    morsim__buf_puts(call->error, "rotations must be a list of numbers (radians, root to tip)");
    return MORSIM__CALL_FAILED;
  }
  for (int i = 0; i < n; i++) s->target[i] = s->cur[i] = clamp_joint(i, v[i]);
  return MORSIM__CALL_DONE;
}

static const morsim__param rotate_params[] = {
    {"joint", MORSIM__P_STRING, NULL},
    {"rotation", MORSIM__P_NUMBER, NULL},
    {"speed", MORSIM__P_ANY, "null"},
};

static morsim__call_status rotate(morsim__call *call, morsim__object *self, const morsim__arg *a) {
  armature_state *s = MORSIM__STATE(self, armature_state);
  int i = need_joint(call, self, a[0].str);
  double speed;
  if (i < 0 || speed_arg(call, &a[2], &speed) < 0) return MORSIM__CALL_FAILED;
  s->target[i] = clamp_joint(i, a[1].num);
  s->speed[i] = speed;
  return MORSIM__CALL_PENDING;
}

static const morsim__param rotate_joints_params[] = {
    {"joint_rotations", MORSIM__P_ANY, NULL},
    {"speed", MORSIM__P_ANY, "null"},
};

static morsim__call_status rotate_joints(morsim__call *call, morsim__object *self,
                                         const morsim__arg *a) {
  armature_state *s = MORSIM__STATE(self, armature_state);
  const cJSON *m = a[0].json;
  double speed;
  if (!cJSON_IsObject(m)) {
    morsim__buf_puts(call->error, "joint_rotations must be a mapping {joint: rotation}");
    return MORSIM__CALL_FAILED;
  }
  if (speed_arg(call, &a[1], &speed) < 0) return MORSIM__CALL_FAILED;
  /* all checked before any is applied */
  for (const cJSON *e = m->child; e; e = e->next) {
    if (need_joint(call, self, e->string) < 0) return MORSIM__CALL_FAILED;
    if (!cJSON_IsNumber(e) || !isfinite(e->valuedouble)) {
      morsim__buf_printf(call->error, "the rotation of %s must be a number", e->string);
      return MORSIM__CALL_FAILED;
    }
  }
  for (const cJSON *e = m->child; e; e = e->next) {
    int i = morsim__armature_joint_index(e->string);
    s->target[i] = clamp_joint(i, e->valuedouble);
    s->speed[i] = speed;
  }
  return MORSIM__CALL_PENDING;
}

static const morsim__param translation_params[] = {
    {"joint", MORSIM__P_STRING, NULL},
    {"translation", MORSIM__P_NUMBER, NULL},
};

static morsim__call_status set_translation(morsim__call *call, morsim__object *self,
                                           const morsim__arg *a) {
  return not_prismatic(call, self, a[0].str, "Can not set the translation");
}

static const morsim__param translate_params[] = {
    {"joint", MORSIM__P_STRING, NULL},
    {"translation", MORSIM__P_NUMBER, NULL},
    {"speed", MORSIM__P_ANY, "null"},
};

static morsim__call_status translate(morsim__call *call, morsim__object *self,
                                     const morsim__arg *a) {
  return not_prismatic(call, self, a[0].str, "Can not set the translation");
}

static const morsim__param translations_params[] = {
    {"translations", MORSIM__P_ANY, NULL},
};

static morsim__call_status set_translations(morsim__call *call, morsim__object *self,
                                            const morsim__arg *a) {
  double v[NJ];
  int n = number_list(a[0].json, v, NJ);
  if (n < 0) {
    morsim__buf_puts(call->error, "translations must be a list of numbers (meters, root to tip)");
    return MORSIM__CALL_FAILED;
  }
  if (n == 0) return MORSIM__CALL_DONE;
  morsim__buf_printf(call->error,
                     "Joint %s is not a prismatic joint! Can not apply the translation set",
                     joint_names[0]);
  return MORSIM__CALL_FAILED;
}

static const morsim__param translate_joints_params[] = {
    {"joint_translations", MORSIM__P_ANY, NULL},
    {"speed", MORSIM__P_ANY, "null"},
};

static morsim__call_status translate_joints(morsim__call *call, morsim__object *self,
                                            const morsim__arg *a) {
  const cJSON *m = a[0].json;
  if (!cJSON_IsObject(m)) {
    morsim__buf_puts(call->error, "joint_translations must be a mapping {joint: translation}");
    return MORSIM__CALL_FAILED;
  }
  if (!m->child) return MORSIM__CALL_PENDING; /* nothing to move: done on the next tick */
  return not_prismatic(call, self, m->child->string, "Can not set the translation");
}

static morsim__call_status get_joints(morsim__call *call, morsim__object *self,
                                      const morsim__arg *a) {
  morsim__jw_array_begin(&call->result);
  for (int i = 0; i < NJ; i++) morsim__jw_string(&call->result, joint_names[i]);
  morsim__jw_array_end(&call->result);
  return MORSIM__CALL_DONE;
}

static morsim__call_status get_dofs(morsim__call *call, morsim__object *self,
                                    const morsim__arg *a) {
  morsim__jw *jw = &call->result;
  morsim__jw_object_begin(jw);
  for (int i = 0; i < NJ; i++) {
    morsim__jw_key(jw, joint_names[i]);
    morsim__jw_array_begin(jw);
    for (int k = 0; k < 3; k++) morsim__jw_bool(jw, k == dof_axis[i]);
    morsim__jw_array_end(jw);
  }
  morsim__jw_object_end(jw);
  return MORSIM__CALL_DONE;
}

static const morsim__param joint_params[] = {
    {"joint", MORSIM__P_STRING, NULL},
};

static morsim__call_status get_ik_limits(morsim__call *call, morsim__object *self,
                                         const morsim__arg *a) {
  int i = need_joint(call, self, a[0].str);
  if (i < 0) return MORSIM__CALL_FAILED;
  double v[2] = {-limit[i], limit[i]};
  morsim__jw_vec(&call->result, v, 2);
  return MORSIM__CALL_DONE;
}

/* morsim has no IK solver, so the arm has no IK target to offer. */
static morsim__call_status list_ik_targets(morsim__call *call, morsim__object *self,
                                           const morsim__arg *a) {
  morsim__jw_array_begin(&call->result);
  morsim__jw_array_end(&call->result);
  return MORSIM__CALL_DONE;
}

static morsim__call_status no_ik(morsim__call *call, const morsim__object *self,
                                 const char *target) {
  morsim__buf_printf(call->error,
                     "IK target <%s> does not exist for armature %s: morsim has no inverse "
                     "kinematics; set the joints instead (set_rotation, rotate, trajectory)",
                     target, self->name);
  return MORSIM__CALL_FAILED;
}

static const morsim__param place_ik_params[] = {
    {"name", MORSIM__P_STRING, NULL},
    {"translation", MORSIM__P_ANY, NULL},
    {"euler_rotation", MORSIM__P_ANY, "null"},
    {"relative", MORSIM__P_ANY, "true"},
};

static morsim__call_status place_ik_target(morsim__call *call, morsim__object *self,
                                           const morsim__arg *a) {
  return no_ik(call, self, a[0].str);
}

static const morsim__param move_ik_params[] = {
    {"name", MORSIM__P_STRING, NULL},
    {"translation", MORSIM__P_ANY, NULL},
    {"euler_rotation", MORSIM__P_ANY, "null"},
    {"relative", MORSIM__P_ANY, "true"},
    {"linear_speed", MORSIM__P_ANY, "null"},
    {"radial_speed", MORSIM__P_ANY, "null"},
};

static morsim__call_status move_ik_target(morsim__call *call, morsim__object *self,
                                          const morsim__arg *a) {
  return no_ik(call, self, a[0].str);
}

static const morsim__param trajectory_params[] = {
    {"trajectory", MORSIM__P_ANY, NULL},
};

/* MORSE's KeyError text, checked up front instead of on the first tick. */
static morsim__call_status bad_trajectory(morsim__call *call, const char *key) {
  morsim__buf_printf(call->error, "Error: invalid trajectory: key '%s' was expected.", key);
  return MORSIM__CALL_FAILED;
}

static morsim__call_status trajectory(morsim__call *call, morsim__object *self,
                                      const morsim__arg *a) {
  armature_state *s = MORSIM__STATE(self, armature_state);
  const cJSON *t = a[0].json;
  if (!cJSON_IsObject(t)) {
    morsim__buf_puts(call->error, "trajectory must be a mapping {'points': [...]}");
    return MORSIM__CALL_FAILED;
  }
  const cJSON *points = cJSON_GetObjectItemCaseSensitive(t, "points");
  if (!points) return bad_trajectory(call, "points");
  int n = cJSON_IsArray(points) ? cJSON_GetArraySize(points) : -1;
  if (n < 1 || n > TRAJ_MAX) {
    morsim__buf_printf(call->error, "trajectory: 'points' must be a list of 1 to %d waypoints",
                       TRAJ_MAX);
    return MORSIM__CALL_FAILED;
  }
  const cJSON *st = cJSON_GetObjectItemCaseSensitive(t, "starttime");
  if (st && (!cJSON_IsNumber(st) || !isfinite(st->valuedouble))) {
    morsim__buf_puts(call->error, "trajectory: 'starttime' must be a number (seconds)");
    return MORSIM__CALL_FAILED;
  }
  /* checked whole before the running one is replaced */
  static traj_point pts[TRAJ_MAX];
  int k = 0;
  for (const cJSON *p = points->child; p; p = p->next, k++) {
    if (!cJSON_IsObject(p)) {
      morsim__buf_puts(call->error, "trajectory: each waypoint must be a mapping");
      return MORSIM__CALL_FAILED;
    }
    const cJSON *pos = cJSON_GetObjectItemCaseSensitive(p, "positions");
    const cJSON *tfs = cJSON_GetObjectItemCaseSensitive(p, "time_from_start");
    if (!pos) return bad_trajectory(call, "positions");
    if (!tfs) return bad_trajectory(call, "time_from_start");
    pts[k].npos = number_list(pos, pts[k].pos, NJ);
    if (pts[k].npos < 0 || !cJSON_IsNumber(tfs) || !isfinite(tfs->valuedouble)) {
      morsim__buf_puts(call->error, "trajectory: 'positions' must be a list of numbers and "
                                    "'time_from_start' a number");
      return MORSIM__CALL_FAILED;
    }
    pts[k].tfs = tfs->valuedouble;
    pts[k].started = 0;
  }
  memcpy(s->traj, pts, (size_t)n * sizeof pts[0]);
  s->traj_n = n;
  /* the time of the last tick, as robot_parent.gettime() was */
  double now = s->traj_start = s->now;
  if (st) s->traj_start = fmax(now, st->valuedouble);
  s->traj_active = 1;
  return MORSIM__CALL_PENDING;
}

static const morsim__service armature_services[] = {
    MORSIM__SERVICE("set_rotation", set_rotation, joint_value_params, 0, MORSIM__POLICY_NONE),
    MORSIM__SERVICE("set_rotations", set_rotations, rotations_params, 0, MORSIM__POLICY_NONE),
    MORSIM__SERVICE("rotate", rotate, rotate_params, 1, MORSIM__POLICY_INTERRUPTIBLE),
    MORSIM__SERVICE("rotate_joints", rotate_joints, rotate_joints_params, 1,
                    MORSIM__POLICY_INTERRUPTIBLE),
    MORSIM__SERVICE("set_translation", set_translation, translation_params, 0,
                    MORSIM__POLICY_NONE),
    MORSIM__SERVICE("set_translations", set_translations, translations_params, 0,
                    MORSIM__POLICY_NONE),
    MORSIM__SERVICE("translate", translate, translate_params, 1, MORSIM__POLICY_INTERRUPTIBLE),
    MORSIM__SERVICE("translate_joints", translate_joints, translate_joints_params, 1,
                    MORSIM__POLICY_INTERRUPTIBLE),
    MORSIM__SERVICE_NOARGS("get_joints", get_joints),
    MORSIM__SERVICE_NOARGS("get_dofs", get_dofs),
    MORSIM__SERVICE("get_IK_limits", get_ik_limits, joint_params, 0, MORSIM__POLICY_NONE),
    MORSIM__SERVICE_NOARGS("list_IK_targets", list_ik_targets),
    MORSIM__SERVICE("place_IK_target", place_ik_target, place_ik_params, 0, MORSIM__POLICY_NONE),
    MORSIM__SERVICE("move_IK_target", move_ik_target, move_ik_params, 1,
                    MORSIM__POLICY_INTERRUPTIBLE),
    MORSIM__SERVICE("trajectory", trajectory, trajectory_params, 1, MORSIM__POLICY_NONE),
};

const morsim__type morsim__type_armature = {
    .name = "KukaLWR",
    .morse_class = "Armature",
    .kind = MORSIM_KIND_ACTUATOR,
    .state_size = sizeof(armature_state),
    MORSIM__FIELDS(armature_fields),
    MORSIM__PROPS(armature_props),
    MORSIM__SERVICES(armature_services),
    .frequency = 60.0,
    .init = armature_init,
    .tick = armature_tick,
    .interrupt = armature_interrupt,
    .child_xform = armature_child_xform,
};
