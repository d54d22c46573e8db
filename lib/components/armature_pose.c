/* ArmaturePose: the joint state of the armature it is mounted on (MORSE
 * sensors/armature_pose.py, reference §4.1): one field per joint, radians
 * for the KUKA LWR's revolute joints. One mounted elsewhere reads 0 and its
 * services answer FAILED saying so (MORSE logged it at start). */
#include <string.h>

#include "components/joints.h"

#define NJ MORSIM__KUKA_JOINTS

typedef struct armature_pose_state {
  double joint[NJ];
} armature_pose_state;

#define POSE_F(i)                                                                        \
  {.name = "kuka_" #i, .type = MORSIM__F_DOUBLE,                                         \
   .offset = offsetof(armature_pose_state, joint) + ((i) - 1) * sizeof(double),         \
   .size = sizeof(double), .unit = "rad",                                                \
   .doc = "the rotation of joint kuka_" #i " of the parent armature, in radians"}

static const morsim__field armature_pose_fields[] = {POSE_F(1), POSE_F(2), POSE_F(3), POSE_F(4),
                                                     POSE_F(5), POSE_F(6), POSE_F(7)};

static const morsim__object *arm_of(const morsim__object *self) {
  return morsim__mount_of_type(self, &morsim__type_armature);
}

static void armature_pose_tick(morsim__object *self, morsim__ctx *ctx) {
  armature_pose_state *s = MORSIM__STATE(self, armature_pose_state);
  const morsim__object *arm = arm_of(self);
  if (!arm) return;
  for (int i = 0; i < NJ; i++) s->joint[i] = morsim__armature_joint_value(arm, i);
}

static int need_arm(morsim__call *call, const morsim__object *self) {
  if (arm_of(self)) return 0;
  morsim__buf_printf(call->error, "Could not find parent armature from armature sensor <%s>!",
                     self->name);
  return -1;
}

static morsim__call_status get_joints(morsim__call *call, morsim__object *self,
                                      const morsim__arg *a) {
  if (need_arm(call, self) < 0) return MORSIM__CALL_FAILED;
  morsim__jw_array_begin(&call->result);
  for (int i = 0; i < NJ; i++) morsim__jw_string(&call->result, morsim__armature_joint_name(i));
  morsim__jw_array_end(&call->result);
  return MORSIM__CALL_DONE;
}

static morsim__call_status get_state(morsim__call *call, morsim__object *self,
                                     const morsim__arg *a) {
  if (need_arm(call, self) < 0) return MORSIM__CALL_FAILED;
  const morsim__object *arm = arm_of(self);
  morsim__jw_object_begin(&call->result);
  for (int i = 0; i < NJ; i++) {
    morsim__jw_key(&call->result, morsim__armature_joint_name(i));
    morsim__jw_double(&call->result, morsim__armature_joint_value(arm, i));
  }
  morsim__jw_object_end(&call->result);
  return MORSIM__CALL_DONE;
}

static const morsim__param joint_params[] = {
    {"joint", MORSIM__P_STRING, NULL},
};

static morsim__call_status get_joint(morsim__call *call, morsim__object *self,
                                     const morsim__arg *a) {
  if (need_arm(call, self) < 0) return MORSIM__CALL_FAILED;
  const morsim__object *arm = arm_of(self);
  int i = morsim__armature_joint_index(a[0].str);
  if (i < 0) {
    morsim__buf_printf(call->error, "Joint <%s> does not exist in armature %s", a[0].str,
                       arm->name);
    return MORSIM__CALL_FAILED;
  }
  morsim__jw_double(&call->result, morsim__armature_joint_value(arm, i));
  return MORSIM__CALL_DONE;
}

static morsim__call_status get_joints_length(morsim__call *call, morsim__object *self,
                                             const morsim__arg *a) {
  if (need_arm(call, self) < 0) return MORSIM__CALL_FAILED;
  morsim__jw_object_begin(&call->result);
  for (int i = 0; i < NJ; i++) {
    morsim__jw_key(&call->result, morsim__armature_joint_name(i));
    morsim__jw_double(&call->result, morsim__armature_joint_length(i));
  }
  morsim__jw_object_end(&call->result);
  return MORSIM__CALL_DONE;
}

static const morsim__service armature_pose_services[] = {
    MORSIM__SERVICE_NOARGS("get_joints", get_joints),
    MORSIM__SERVICE_NOARGS("get_state", get_state),
    MORSIM__SERVICE("get_joint", get_joint, joint_params, 0, MORSIM__POLICY_NONE),
    MORSIM__SERVICE_NOARGS("get_joints_length", get_joints_length),
};

const morsim__type morsim__type_armature_pose = {
    .name = "ArmaturePose",
    .kind = MORSIM_KIND_SENSOR,
    .state_size = sizeof(armature_pose_state),
    MORSIM__FIELDS(armature_pose_fields),
    MORSIM__SERVICES(armature_pose_services),
    .frequency = 60.0,
    .tick = armature_pose_tick,
};
