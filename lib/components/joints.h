/*
 * What the jointed types share with the sensors that read them: the PTU
 * (ptu.c) with PTUPosture (ptu_posture.c), the Armature (armature.c, the
 * KUKA LWR arm) with ArmaturePose (armature_pose.c). As in MORSE, such a
 * sensor is mounted on (a descendant of) the unit it reads
 * (morsim__object.parent); these find the unit up that chain.
 */
#ifndef MORSIM_COMPONENTS_JOINTS_H
#define MORSIM_COMPONENTS_JOINTS_H

#include "components/component.h"

extern const morsim__type morsim__type_ptu;
extern const morsim__type morsim__type_armature;

/* The nearest component of type `t` among `o`'s parents, or NULL. */
static inline const morsim__object *morsim__mount_of_type(const morsim__object *o,
                                                          const morsim__type *t) {
  int depth = 0;
  for (const morsim__object *p = o->parent; p && depth < 64; p = p->parent, depth++)
    if (p->type == t) return p;
  return NULL;
}

/* A PTU's current pan and tilt (radians), what get_pan_tilt answers. */
void morsim__ptu_pan_tilt(const morsim__object *ptu, double *pan, double *tilt);

/* The KUKA LWR's joints, root to tip: kuka_1 .. kuka_7. */
#define MORSIM__KUKA_JOINTS 7
/* Joint `i`'s name ("kuka_1"...). */
const char *morsim__armature_joint_name(int i);
/* Its index, or -1 when the arm has no joint of that name. */
int morsim__armature_joint_index(const char *name);
/* Its current value (radians, revolute joints) on armature `arm`. */
double morsim__armature_joint_value(const morsim__object *arm, int i);
/* The length of its bone, metres (MORSE's get_joints_length). */
double morsim__armature_joint_length(int i);

#endif
