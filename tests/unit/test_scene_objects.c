/* simulation get_scene_objects and set_object_position over a hierarchy of
 * mounts (MORSE's supervision_services.py, get_structured_children_of;
 * ledger CL-27): a component mounted on another (the scene's "parent",
 * the builder's ptu.append(camera)) is listed among its mount's children,
 * as Blender had it (under the PTU's TiltBase, the arm's end_effector:
 * model parts, which morsim does not list), with its world pose as its
 * mount's joints put it; set_object_position puts a mounted component
 * where it is told whatever its mount's joints are, and moves what is
 * mounted on what it moves, as BGE moved an object's children. */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "joints_support.h"

/* A FakeRobot (no body: its pose is exact) at (1, 2, 3), yaw 0.5. */
#define YAW 0.5
static const double T_R[3] = {1.0, 2.0, 3.0};
static const double PTU_AT[3] = {0.2, 0.0, 1.44};
static const double CAM_AT[3] = {0.3, 0.0, 1.5};
static const double TAG_AT[3] = {0.3, 0.1, 1.5};

static const char *scene =
    "{\"morsim_scene\": 1, \"robots\": ["
    "{\"name\": \"fake\", \"type\": \"FakeRobot\", \"pose\": [1, 2, 3, 0, 0, 0.5], "
    "\"components\": ["
    "{\"name\": \"fake.ptu\", \"type\": \"PTU\", \"translate\": [0.2, 0, 1.44], "
    " \"properties\": {\"Speed\": 2.0}, \"services\": true},"
    "{\"name\": \"fake.ptu.cam\", \"type\": \"Pose\", \"parent\": \"fake.ptu\", "
    " \"translate\": [0.3, 0, 1.5]},"
    "{\"name\": \"fake.base\", \"type\": \"Pose\", \"translate\": [0.2, 0, 1.44]},"
    "{\"name\": \"fake.ptu.cam.tag\", \"type\": \"Pose\", \"parent\": \"fake.ptu.cam\", "
    " \"translate\": [0.3, 0.1, 1.5]},"
    "{\"name\": \"fake.ptu.posture\", \"type\": \"PTUPosture\", \"parent\": \"fake.ptu\"},"
    "{\"name\": \"fake.arm\", \"type\": \"KukaLWR\", \"translate\": [0.5, 0, 0.9], "
    " \"services\": true},"
    "{\"name\": \"fake.arm.grip\", \"type\": \"Gripper\", \"parent\": \"fake.arm\", "
    " \"translate\": [0.5, 0, 2.18]},"
    "{\"name\": \"fake.same\", \"type\": \"Pose\", \"parent\": \"fake\"}]},"
    "{\"name\": \"other\", \"type\": \"ATRV\", \"translate\": [0, -5, 0], "
    " \"components\": [{\"name\": \"other.pose\", \"type\": \"Pose\"}]}]}";

static void setup_scene(void) { joints_start(scene); }

static cJSON *scene_objects(void) { return us_req_json(w, "s", "s simulation get_scene_objects"); }

/* The keys of `obj`, comma separated, in order. */
static void keys_are(const cJSON *obj, const char *expected) {
  char got[512] = "";
  size_t n = 0;
  for (const cJSON *k = obj->child; k; k = k->next) {
    int m = snprintf(got + n, sizeof got - n, "%s%s", n ? "," : "", k->string);
    ck_assert_int_gt(m, 0);
    n += (size_t)m;
    ck_assert_uint_lt(n, sizeof got);
  }
  ck_assert_str_eq(got, expected);
}

/* An entry's children ([{children}, [x, y, z], [qx, qy, qz, qw]]). */
static const cJSON *kids(const cJSON *entry) {
  ck_assert_ptr_nonnull(entry);
  ck_assert_int_eq(cJSON_GetArraySize(entry), 3);
  const cJSON *k = cJSON_GetArrayItem(entry, 0);
  ck_assert(cJSON_IsObject(k));
  return k;
}

static const cJSON *child(const cJSON *entry, const char *name) {
  const cJSON *c = cJSON_GetObjectItemCaseSensitive(kids(entry), name);
  ck_assert_msg(c != NULL, "%s not a child", name);
  return c;
}

static void entry_pose(const cJSON *entry, double p[3], double q[4]) {
  const cJSON *pos = cJSON_GetArrayItem(entry, 1), *quat = cJSON_GetArrayItem(entry, 2);
  ck_assert_int_eq(cJSON_GetArraySize(pos), 3);
  ck_assert_int_eq(cJSON_GetArraySize(quat), 4);
  for (int i = 0; i < 3; i++) p[i] = cJSON_GetArrayItem(pos, i)->valuedouble;
  for (int i = 0; i < 4; i++) q[i] = cJSON_GetArrayItem(quat, i)->valuedouble;
}

/* v rotated by yaw about z. */
static void rz(double yaw, const double v[3], double out[3]) {
  out[0] = cos(yaw) * v[0] - sin(yaw) * v[1];
  out[1] = sin(yaw) * v[0] + cos(yaw) * v[1];
  out[2] = v[2];
}

/* The world position of a point at `at` in the robot's frame at rest,
 * carried by the unit's pan (its tilt 0): robot * Rz(pan) about the unit. */
static void on_unit(double pan, const double at[3], double out[3]) {
  double d[3] = {at[0] - PTU_AT[0], at[1] - PTU_AT[1], at[2] - PTU_AT[2]}, r[3], in_robot[3], w_[3];
  rz(pan, d, r);
  for (int i = 0; i < 3; i++) in_robot[i] = PTU_AT[i] + r[i];
  rz(YAW, in_robot, w_);
  for (int i = 0; i < 3; i++) out[i] = T_R[i] + w_[i];
}

static void assert_at(const cJSON *entry, const double p[3], double yaw, double tol) {
  double got[3], q[4];
  entry_pose(entry, got, q);
  for (int i = 0; i < 3; i++)
    ck_assert_msg(fabs(got[i] - p[i]) <= tol, "[%d] %.12g, expected %.12g", i, got[i], p[i]);
  /* a rotation about z by yaw: (0, 0, sin(yaw / 2), cos(yaw / 2)), up to sign */
  double s = q[3] < 0 ? -1.0 : 1.0;
  ck_assert_double_eq_tol(q[0], 0.0, tol);
  ck_assert_double_eq_tol(q[1], 0.0, tol);
  ck_assert_double_eq_tol(s * q[2], sin(yaw / 2), tol);
  ck_assert_double_eq_tol(s * q[3], cos(yaw / 2), tol);
}

static double pan_to(double target) {
  char line[96];
  snprintf(line, sizeof line, "a fake.ptu set_pan_tilt [%.17g, 0.0]", target);
  int before = ncap;
  DISP_EQ(C1, line, "");
  step_until_captured(before + 1, 600);
  EXPECT_CAPTURED(C1, "a SUCCESS\n");
  cJSON *pt = us_req_json(w, "g", "g fake.ptu get_pan_tilt");
  double pan = cJSON_GetArrayItem(pt, 0)->valuedouble;
  ck_assert_double_eq(cJSON_GetArrayItem(pt, 1)->valuedouble, 0.0);
  cJSON_Delete(pt);
  ck_assert_double_eq_tol(pan, target, 0.011); /* within the unit's tolerance */
  return pan;
}

static const cJSON *cam_entry(const cJSON *objs) {
  return child(child(cJSON_GetObjectItemCaseSensitive(objs, "fake"), "fake.ptu"), "fake.ptu.cam");
}

START_TEST(test_mounted_components_nest_under_their_mount) {
  cJSON *objs = scene_objects();
  keys_are(objs, "fake,other");
  const cJSON *fake = cJSON_GetObjectItemCaseSensitive(objs, "fake");
  /* the robot's own children in the order they were given; the robot's
   * name as "parent" is the robot */
  keys_are(kids(fake), "fake.ptu,fake.base,fake.arm,fake.same");
  const cJSON *ptu = child(fake, "fake.ptu");
  keys_are(kids(ptu), "fake.ptu.cam,fake.ptu.posture");
  const cJSON *cam = child(ptu, "fake.ptu.cam");
  keys_are(kids(cam), "fake.ptu.cam.tag");
  keys_are(kids(child(cam, "fake.ptu.cam.tag")), "");
  keys_are(kids(child(ptu, "fake.ptu.posture")), "");
  keys_are(kids(child(fake, "fake.arm")), "fake.arm.grip");
  keys_are(kids(child(fake, "fake.base")), "");
  keys_are(kids(cJSON_GetObjectItemCaseSensitive(objs, "other")), "other.pose");
  cJSON_Delete(objs);
  /* details still lists every component of the robot (MORSE's
   * robot.components: every Component_Tag object under it) */
  cJSON *d = us_req_json(w, "d", "d simulation details");
  const cJSON *robots = cJSON_GetObjectItemCaseSensitive(d, "robots");
  keys_are(cJSON_GetObjectItemCaseSensitive(cJSON_GetArrayItem(robots, 0), "components"),
           "fake.ptu,fake.ptu.cam,fake.base,fake.ptu.cam.tag,fake.ptu.posture,fake.arm,"
           "fake.arm.grip,fake.same");
  cJSON_Delete(d);
}
END_TEST

START_TEST(test_mounted_poses_follow_the_joints) {
  /* at rest: robot * local */
  cJSON *objs = scene_objects();
  const cJSON *ptu = child(cJSON_GetObjectItemCaseSensitive(objs, "fake"), "fake.ptu");
  double p[3];
  on_unit(0.0, CAM_AT, p);
  assert_at(child(ptu, "fake.ptu.cam"), p, YAW, 1e-12);
  on_unit(0.0, PTU_AT, p);
  assert_at(ptu, p, YAW, 1e-12);
  cJSON_Delete(objs);

  double pan = pan_to(0.8);
  objs = scene_objects();
  const cJSON *fake = cJSON_GetObjectItemCaseSensitive(objs, "fake");
  ptu = child(fake, "fake.ptu");
  const cJSON *cam = child(ptu, "fake.ptu.cam");
  on_unit(pan, CAM_AT, p);
  assert_at(cam, p, YAW + pan, 1e-9);
  /* a mount on a mount: the tag turns with the unit under the camera */
  on_unit(pan, TAG_AT, p);
  assert_at(child(cam, "fake.ptu.cam.tag"), p, YAW + pan, 1e-9);
  /* the unit itself and what sits beside it do not turn */
  on_unit(0.0, PTU_AT, p);
  assert_at(ptu, p, YAW, 1e-12);
  assert_at(child(fake, "fake.base"), p, YAW, 1e-12);
  cJSON_Delete(objs);
  /* the Pose sensor on the unit reads the pose the listing gives */
  step(2);
  objs = scene_objects();
  double got[3], q[4];
  entry_pose(cam_entry(objs), got, q);
  cJSON *pose = joints_data("fake.ptu.cam");
  ck_assert_double_eq_tol(us_num(pose, "x"), got[0], 1e-9);
  ck_assert_double_eq_tol(us_num(pose, "y"), got[1], 1e-9);
  ck_assert_double_eq_tol(us_num(pose, "z"), got[2], 1e-9);
  ck_assert_double_eq_tol(us_num(pose, "yaw"), YAW + pan, 1e-9);
  cJSON_Delete(pose);
  cJSON_Delete(objs);
}
END_TEST

START_TEST(test_set_object_position_of_a_mounted_component) {
  double pan = pan_to(0.8);
  /* put where it is told, whatever the unit's pan (it was robot^-1 * to
   * as its pose in the robot at rest, the pan then added on top) */
  const double to[3] = {1.5, 2.5, 4.75};
  US_REQ_EQ(w, "m simulation set_object_position [\"fake.ptu.cam\", [1.5, 2.5, 4.75]]",
            "m SUCCESS\n");
  cJSON *objs = scene_objects();
  assert_at(cam_entry(objs), to, YAW + pan, 1e-9);
  /* what is mounted on it came with it: the tag 0.1 m to the camera's left */
  double left[3] = {0.0, 0.1, 0.0}, l[3];
  rz(YAW + pan, left, l);
  const double tag_at[3] = {to[0] + l[0], to[1] + l[1], to[2]};
  assert_at(child(cam_entry(objs), "fake.ptu.cam.tag"), tag_at, YAW + pan, 1e-9);
  cJSON_Delete(objs);

  /* and it turns with the unit from there: the pan back to 0 turns it
   * about the unit's axis by -pan */
  double back = pan_to(0.0);
  double d_w[3] = {to[0] - T_R[0], to[1] - T_R[1], to[2] - T_R[2]}, in_robot[3];
  rz(-YAW, d_w, in_robot);
  double moved[3];
  on_unit(back - pan, in_robot, moved);
  objs = scene_objects();
  assert_at(cam_entry(objs), moved, YAW + back, 1e-9);
  cJSON_Delete(objs);

  /* an orientation given is its world orientation */
  US_REQ_EQ(w, "o simulation set_object_position [\"fake.ptu.cam\", [1.5, 2.5, 4.75], "
               "[0, 0, 1.25]]", "o SUCCESS\n");
  objs = scene_objects();
  assert_at(cam_entry(objs), to, 1.25, 1e-9);
  cJSON_Delete(objs);
}
END_TEST

START_TEST(test_set_object_position_of_a_mount_carries_what_it_carries) {
  double pan = pan_to(0.8);
  cJSON *objs = scene_objects();
  double cam0[3], ptu0[3], q[4];
  entry_pose(cam_entry(objs), cam0, q);
  entry_pose(child(cJSON_GetObjectItemCaseSensitive(objs, "fake"), "fake.ptu"), ptu0, q);
  cJSON_Delete(objs);
  /* the unit 0.5 m up: the camera on it goes up with it, still panned */
  char line[160];
  snprintf(line, sizeof line, "u simulation set_object_position [\"fake.ptu\", [%.17g, %.17g, %.17g]]",
           ptu0[0], ptu0[1], ptu0[2] + 0.5);
  US_REQ_EQ(w, line, "u SUCCESS\n");
  objs = scene_objects();
  const double cam1[3] = {cam0[0], cam0[1], cam0[2] + 0.5};
  assert_at(cam_entry(objs), cam1, YAW + pan, 1e-9);
  cJSON_Delete(objs);
  /* and still turns about the unit's (moved) axis */
  double back = pan_to(0.0);
  double up[3] = {CAM_AT[0], CAM_AT[1], CAM_AT[2] + 0.5}, p[3];
  on_unit(back, up, p);
  objs = scene_objects();
  assert_at(cam_entry(objs), p, YAW + back, 1e-9);
  /* a Pose beside the unit stays */
  on_unit(0.0, PTU_AT, p);
  assert_at(child(cJSON_GetObjectItemCaseSensitive(objs, "fake"), "fake.base"), p, YAW, 1e-12);
  cJSON_Delete(objs);
}
END_TEST

/* A chain of mounts is listed nested to its end, as deep as JSON's writer
 * goes (64 levels: a robot and 30 components, each on the one before);
 * deeper, the answer is a FAILED that says so, not a truncated text. (The
 * walk keeps its own stack: a chain of any length costs no C stack.) */
static const char *chain(int depth) {
  static morsim__buf s = MORSIM__BUF_INIT;
  s.len = 0;
  morsim__buf_puts(&s, "{\"morsim_scene\": 1, \"robots\": [{\"name\": \"r\", \"type\": \"FakeRobot\", "
                       "\"components\": [{\"name\": \"r.c0\", \"type\": \"Pose\"}");
  for (int i = 1; i < depth; i++)
    morsim__buf_printf(&s, ", {\"name\": \"r.c%d\", \"type\": \"Pose\", \"parent\": \"r.c%d\"}", i,
                       i - 1);
  morsim__buf_puts(&s, "]}]}");
  return s.data;
}

START_TEST(test_a_chain_of_mounts) {
  teardown();
  enum { DEPTH = 30 };
  joints_start(chain(DEPTH));
  static char big[1 << 16];
  const char *req = "s simulation get_scene_objects";
  int n = morsim_world_request(w, req, strlen(req), big, sizeof big);
  ck_assert_int_gt(n, 0);
  /* s SUCCESS {"r": [{"r.c0": [{"r.c1": [{ ... "r.c29": [{}, [..], [..]]}, ...]}, ...]} */
  const char *at = big;
  ck_assert_msg(starts(at, "s SUCCESS {\"r\": [{"), "%.60s", at);
  at += strlen("s SUCCESS {\"r\": [{");
  for (int i = 0; i < DEPTH; i++) {
    char key[32];
    snprintf(key, sizeof key, "\"r.c%d\": [{", i);
    ck_assert_msg(starts(at, key), "level %d: %.40s", i, at);
    at += strlen(key);
  }
  ck_assert_msg(starts(at, "}, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]]}, ["), "%.60s", at);
  cJSON *objs = us_payload(big, "s");
  ck_assert_ptr_nonnull(objs);
  cJSON_Delete(objs);
  teardown();

  joints_start(chain(DEPTH + 1));
  n = morsim_world_request(w, req, strlen(req), big, sizeof big);
  ck_assert_int_gt(n, 0);
  ck_assert_str_eq(big, "s FAILED \"The scene's objects nest deeper than the 64 levels of JSON "
                        "morsim writes (a chain of more than 29 mounts)\"\n");
  teardown();
  joints_start(chain(3000));
  n = morsim_world_request(w, req, strlen(req), big, sizeof big);
  ck_assert_int_gt(n, 0);
  ck_assert(starts(big, "s FAILED \"The scene's objects nest deeper"));
}
END_TEST

int main(void) {
  Suite *s = suite_create("scene_objects");
  TCase *tc = tcase_create("mounts");
  tcase_add_checked_fixture(tc, setup_scene, teardown);
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_mounted_components_nest_under_their_mount);
  tcase_add_test(tc, test_mounted_poses_follow_the_joints);
  tcase_add_test(tc, test_set_object_position_of_a_mounted_component);
  tcase_add_test(tc, test_set_object_position_of_a_mount_carries_what_it_carries);
  tcase_add_test(tc, test_a_chain_of_mounts);
  suite_add_tcase(s, tc);
  SRunner *sr = srunner_create(s);
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? 1 : 0;
}
