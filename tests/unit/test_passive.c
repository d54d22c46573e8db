/* Unit tests for passive objects and zones (lib/world/passive.c), their
 * scene-file sections (lib/api/scene.c), environments as data
 * (lib/api/environments.c) and the simulation services that cover them. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "physics/query.h"
#include "unit_support.h"
#include "world/passive.h"
#include "world/world.h"

static morsim_world *w;
static us_log log_lines;

static void setup(void) {
  w = us_world_new(1);
  memset(&log_lines, 0, sizeof log_lines);
  ck_assert_int_eq(morsim_world_set_log_callback(w, us_log_fn, &log_lines), 0);
}

static void teardown(void) {
  morsim_world_free(w);
  w = NULL;
}

static int load(const char *json) { return morsim_world_load_scene(w, json, strlen(json)); }

static void load_fails(const char *json, int code, const char *needle1, const char *needle2) {
  int rc = load(json);
  ck_assert_msg(rc == code, "load = %d (%s), expected %s for:\n%s", rc, morsim_err_name(rc),
                morsim_err_name(code), json);
  const char *m = morsim_world_errmsg(w);
  if (needle1) ck_assert_msg(strstr(m, needle1) != NULL, "message '%s' lacks '%s'", m, needle1);
  if (needle2) ck_assert_msg(strstr(m, needle2) != NULL, "message '%s' lacks '%s'", m, needle2);
  ck_assert_int_eq(w->npassives, 0); /* all or nothing */
}

static morsim_pose pose_of(const char *name) {
  morsim_pose p;
  ck_assert_msg(morsim_object_get_pose(w, name, &p) == 0, "%s: %s", name, morsim_world_errmsg(w));
  return p;
}

static const char SCENE[] =
    "{\"morsim_scene\": 1,"
    " \"robots\": [{\"name\": \"robot\", \"type\": \"ATRV\", \"translate\": [0, 0, 0],"
    "   \"components\": [{\"name\": \"robot.pose\", \"type\": \"Pose\", \"translate\": [0.5, 0, 0.2]},"
    "                    {\"name\": \"robot.motion\", \"type\": \"MotionVW\"}]}],"
    " \"objects\": ["
    "   {\"name\": \"crate\", \"shape\": \"box\", \"size\": [1, 1, 1], \"mass\": 2,"
    "    \"translate\": [3, 0, 0.5], \"properties\": {\"Object\": true, \"Label\": \"crate\","
    "    \"Weight\": [1, 2]}},"
    "   {\"name\": \"pillar\", \"shape\": \"cylinder\", \"radius\": 0.2, \"length\": 2,"
    "    \"pose\": [0, 4, 1, 0, 0, 0.5]},"
    "   {\"name\": \"ball\", \"shape\": \"sphere\", \"radius\": 0.25, \"mass\": 0.5,"
    "    \"translate\": [-3, 0, 0.25]},"
    "   {\"name\": \"wall\", \"shape\": \"plane\", \"pose\": [0, -6, 0, 1.5707963267948966, 0, 0]},"
    "   {\"name\": \"marker\", \"shape\": \"none\", \"translate\": [9, 9, 0]}],"
    " \"zones\": [{\"name\": \"dock\", \"type\": \"Charging\", \"size\": [2, 4, 2],"
    "              \"translate\": [10, 0, 1]},"
    "             {\"name\": \"field\", \"type\": \"Danger\", \"translate\": [10, 1, 1]}]}";

START_TEST(test_objects_and_zones_load) {
  ck_assert_msg(load(SCENE) == 0, "%s", morsim_world_errmsg(w));
  ck_assert_int_eq(w->npassives, 7);
  morsim__passive *crate = morsim__world_find_passive(w, "crate");
  ck_assert_ptr_nonnull(crate);
  ck_assert_int_eq(crate->kind, MORSIM__PASSIVE_OBJECT);
  ck_assert_int_eq(crate->shape, MORSIM__SHAPE_BOX);
  ck_assert_double_eq(crate->mass, 2);
  ck_assert_double_eq(crate->size[2], 1);
  /* free properties keep their JSON values */
  const cJSON *label = cJSON_GetObjectItemCaseSensitive(crate->properties, "Label");
  ck_assert_str_eq(label->valuestring, "crate");
  ck_assert(cJSON_IsArray(cJSON_GetObjectItemCaseSensitive(crate->properties, "Weight")));
  morsim__passive *pillar = morsim__world_find_passive(w, "pillar");
  ck_assert_int_eq(pillar->shape, MORSIM__SHAPE_CYLINDER);
  ck_assert_double_eq(pillar->size[0], 0.2);
  ck_assert_double_eq(pillar->size[1], 2);
  ck_assert_double_eq(pillar->mass, 0);
  morsim_pose p = pose_of("pillar");
  ck_assert_double_eq_tol(p.y, 4, 1e-12);
  ck_assert_double_eq_tol(p.yaw, 0.5, 1e-12);
  ck_assert_int_eq(morsim__world_find_passive(w, "marker")->shape, MORSIM__SHAPE_NONE);
  morsim__passive *dock = morsim__world_find_passive(w, "dock");
  ck_assert_int_eq(dock->kind, MORSIM__PASSIVE_ZONE);
  ck_assert_str_eq(dock->zone_type, "Charging");
  /* MORSE's zone game properties */
  ck_assert(cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(dock->properties, "Zone_Tag")));
  ck_assert_str_eq(cJSON_GetObjectItemCaseSensitive(dock->properties, "Type")->valuestring,
                   "Charging");
  /* a zone without a size is MORSE's 2 m cube */
  ck_assert_double_eq(morsim__world_find_passive(w, "field")->size[0], 2);
  /* the C API places them too, before start */
  morsim_pose at = {7, 8, 9, 0, 0, 0.25};
  ck_assert_int_eq(morsim_object_set_pose(w, "crate", &at), 0);
  ck_assert_double_eq_tol(pose_of("crate").y, 8, 1e-12);
  ck_assert_double_eq_tol(pose_of("crate").yaw, 0.25, 1e-12);
  ck_assert_int_eq(morsim_world_start(w), 0);
  ck_assert_double_eq_tol(pose_of("crate").x, 7, 1e-9); /* built where it was put */
  ck_assert_int_eq(morsim_object_set_pose(w, "crate", &at), MORSIM_ESTATE);
}
END_TEST

START_TEST(test_zones_containing_a_point) {
  ck_assert_int_eq(load(SCENE), 0);
  morsim__passive *found[4];
  double in_both[3] = {10, 1.5, 1}, in_dock[3] = {10.9, -1.9, 0.1}, outside[3] = {11.1, 0, 1};
  ck_assert_int_eq(morsim__world_zones_at(w, in_both, NULL, found, 4), 2);
  ck_assert_str_eq(found[0]->name, "dock");
  ck_assert_str_eq(found[1]->name, "field");
  ck_assert_int_eq(morsim__world_zones_at(w, in_both, "Danger", found, 4), 1);
  ck_assert_str_eq(found[0]->name, "field");
  ck_assert_int_eq(morsim__world_zones_at(w, in_dock, NULL, found, 4), 1);
  ck_assert_int_eq(morsim__world_zones_at(w, outside, NULL, found, 4), 0);
  /* a zone is no obstacle: a ray through it hits nothing */
  ck_assert_int_eq(morsim_world_start(w), 0);
  morsim__query *q = morsim__query_new(w->physics, MORSIM__QUERY_DEFAULT);
  ck_assert_ptr_nonnull(q);
  double from[3] = {10, -5, 1}, dir[3] = {0, 1, 0};
  morsim__ray_hit hit;
  ck_assert_int_eq(morsim__query_ray(q, from, dir, 10, NULL, &hit), 0);
  /* while a static box is one, reported with its passive as owner */
  double dir2[3] = {1, 0, 0};
  double from3[3] = {-2, 4, 1};
  ck_assert_int_eq(morsim__query_ray(q, from3, dir2, 5, NULL, &hit), 1);
  ck_assert_ptr_eq(hit.owner, &morsim__world_find_passive(w, "pillar")->entity);
  ck_assert_str_eq(morsim__entity_name(hit.owner), "pillar");
  ck_assert_double_eq_tol(hit.distance, 1.8, 1e-9);
  morsim__query_free(q);
}
END_TEST

START_TEST(test_bad_entries_name_the_key) {
  static const struct {
    const char *json;
    int code;
    const char *needle;
  } cases[] = {
      {"{\"morsim_scene\": 1, \"objects\": [{\"name\": \"a\", \"shape\": \"box\", \"size\": [1, 1, 1], "
       "\"colour\": \"red\"}]}", MORSIM_EPARSE, "colour"},
      {"{\"morsim_scene\": 1, \"objects\": [{\"name\": \"a\", \"shape\": \"box\", \"radius\": 1}]}",
       MORSIM_EPARSE, "radius"},
      {"{\"morsim_scene\": 1, \"objects\": [{\"name\": \"a\", \"shape\": \"box\"}]}", MORSIM_EPARSE,
       "size"},
      {"{\"morsim_scene\": 1, \"objects\": [{\"name\": \"a\", \"size\": [1, 1, 1]}]}", MORSIM_EPARSE,
       "shape"},
      {"{\"morsim_scene\": 1, \"objects\": [{\"name\": \"a\", \"shape\": \"cone\"}]}", MORSIM_EPARSE,
       "cone"},
      {"{\"morsim_scene\": 1, \"objects\": [{\"name\": \"a\", \"shape\": \"cylinder\", \"radius\": 1}]}",
       MORSIM_EPARSE, "length"},
      {"{\"morsim_scene\": 1, \"objects\": [{\"name\": \"a\", \"shape\": \"sphere\", \"radius\": -1}]}",
       MORSIM_ERANGE, "radius"},
      {"{\"morsim_scene\": 1, \"objects\": [{\"name\": \"a\", \"shape\": \"box\", \"size\": [1, 0, 1]}]}",
       MORSIM_ERANGE, "size"},
      /* a vanishing size (ODE aborts on the inertia of a 1e-300 m box) */
      {"{\"morsim_scene\": 1, \"objects\": [{\"name\": \"a\", \"shape\": \"box\", \"mass\": 1, "
       "\"size\": [1e-300, 1, 1]}]}", MORSIM_ERANGE, "size"},
      {"{\"morsim_scene\": 1, \"objects\": [{\"name\": \"a\", \"shape\": \"sphere\", \"mass\": 1, "
       "\"radius\": 1e-9}]}", MORSIM_ERANGE, "radius"},
      {"{\"morsim_scene\": 1, \"objects\": [{\"name\": \"a\", \"shape\": \"box\", \"size\": [1, 1, 1], "
       "\"mass\": -2}]}", MORSIM_ERANGE, "mass"},
      {"{\"morsim_scene\": 1, \"objects\": [{\"name\": \"a\", \"shape\": \"plane\", \"mass\": 1}]}",
       MORSIM_EPARSE, "mass"},
      {"{\"morsim_scene\": 1, \"objects\": [{\"name\": \"a\", \"shape\": \"box\", \"size\": [1, 1, 1], "
       "\"friction\": \"x\"}]}", MORSIM_EPARSE, "friction"},
      {"{\"morsim_scene\": 1, \"objects\": [{\"name\": \"a\", \"shape\": \"none\", "
       "\"properties\": [1]}]}", MORSIM_EPARSE, "properties"},
      {"{\"morsim_scene\": 1, \"objects\": [{\"name\": \"a\", \"shape\": \"none\", "
       "\"translate\": [1e9, 0, 0]}]}", MORSIM_ERANGE, "out of range"},
      {"{\"morsim_scene\": 1, \"objects\": [{\"name\": \"a b\", \"shape\": \"none\"}]}", MORSIM_EPARSE,
       "a b"},
      {"{\"morsim_scene\": 1, \"objects\": [{\"shape\": \"none\"}]}", MORSIM_EPARSE, "name"},
      {"{\"morsim_scene\": 1, \"objects\": {}}", MORSIM_EPARSE, "objects"},
      {"{\"morsim_scene\": 1, \"zones\": [{\"name\": \"z\"}]}", MORSIM_EPARSE, "type"},
      {"{\"morsim_scene\": 1, \"zones\": [{\"name\": \"z\", \"type\": \"T\", \"mass\": 1}]}",
       MORSIM_EPARSE, "mass"},
      {"{\"morsim_scene\": 1, \"zones\": [{\"name\": \"z\", \"type\": \"T\", \"size\": [1, 1]}]}",
       MORSIM_EPARSE, "size"},
      /* names are shared with robots, components and each other */
      {"{\"morsim_scene\": 1, \"robots\": [{\"name\": \"r\", \"type\": \"ATRV\"}], "
       "\"objects\": [{\"name\": \"r\", \"shape\": \"none\"}]}", MORSIM_EEXIST, "'r'"},
      {"{\"morsim_scene\": 1, \"objects\": [{\"name\": \"simulation\", \"shape\": \"none\"}]}",
       MORSIM_EEXIST, "simulation"},
      {"{\"morsim_scene\": 1, \"objects\": [{\"name\": \"a\", \"shape\": \"none\"}], "
       "\"zones\": [{\"name\": \"a\", \"type\": \"T\"}]}", MORSIM_EEXIST, "zone a"},
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    load_fails(cases[i].json, cases[i].code, cases[i].needle, NULL);
    ck_assert_int_eq(w->nobjects, 0);
  }
  /* a robot cannot take a passive object's name either */
  ck_assert_int_eq(load("{\"morsim_scene\": 1, \"objects\": [{\"name\": \"a\", \"shape\": \"none\"}]}"), 0);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "a"), MORSIM_EEXIST);
}
END_TEST

/* The pseudo-components' names are answered by the simulator's own
 * services (services/dispatch.c) before any object: a robot or passive
 * named so would be unreachable, so the name is refused, saying why. */
START_TEST(test_pseudo_component_names_are_reserved) {
  static const char *const names[] = {"simulation", "time", "communication", "cluster"};
  for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
    ck_assert_int_eq(morsim_robot_add(w, "ATRV", names[i]), MORSIM_EEXIST);
    const char *m = morsim_world_errmsg(w);
    ck_assert_msg(strstr(m, "reserved") && strstr(m, names[i]), "message '%s'", m);
  }
  ck_assert_int_eq(w->nobjects, 0);
  load_fails("{\"morsim_scene\": 1, \"robots\": [{\"name\": \"cluster\", \"type\": \"ATRV\"}]}",
             MORSIM_EEXIST, "'cluster' is reserved", NULL);
  ck_assert_int_eq(w->nobjects, 0);
  load_fails("{\"morsim_scene\": 1, \"objects\": [{\"name\": \"cluster\", \"shape\": \"none\"}]}",
             MORSIM_EEXIST, "'cluster' is reserved", NULL);
  /* Only the whole name: a robot "cluster1" and a component "r.cluster" are fine. */
  ck_assert_int_eq(load("{\"morsim_scene\": 1, \"robots\": [{\"name\": \"cluster1\", \"type\": \"ATRV\", "
                        "\"components\": [{\"name\": \"cluster1.cluster\", \"type\": \"Pose\"}]}]}"),
                   0);
  ck_assert_int_eq(w->nobjects, 2);
}
END_TEST

START_TEST(test_environment_names) {
  ck_assert_int_eq(morsim_world_set_environment(w, "empty"), 0);
  ck_assert_int_eq(log_lines.count, 0);
  ck_assert_int_eq(morsim_world_set_environment(w, "indoors-1/boxes"), 0);
  ck_assert_int_eq(log_lines.count, 0); /* it has its geometry */
  /* MORSE shipped it, morsim has no geometry (its .blend does not read): one warning */
  ck_assert_int_eq(morsim_world_set_environment(w, "laas/grande_salle"), 0);
  ck_assert_int_eq(log_lines.count, 1);
  ck_assert_ptr_nonnull(strstr(log_lines.last, "laas/grande_salle"));
  ck_assert_int_eq(morsim_world_set_environment(w, "tum_kitchen/tum_kitchen"), 0);
  ck_assert_int_eq(morsim_world_set_environment(w, "/home/me/my_world.blend"), 0);
  ck_assert_int_eq(log_lines.count, 3);
  /* never shipped: an error, and the name stays what it was */
  ck_assert_int_eq(morsim_world_set_environment(w, "indoors-2/boxes"), MORSIM_ENOENT);
  ck_assert_ptr_nonnull(strstr(morsim_world_errmsg(w), "Environment 'indoors-2/boxes' not found"));
  ck_assert_str_eq(w->environment, "/home/me/my_world.blend");
  ck_assert_int_eq(morsim_world_set_environment(w, ""), MORSIM_ENOENT);
  load_fails("{\"morsim_scene\": 1, \"environment\": {\"name\": \"moon\"}}", MORSIM_ENOENT, "moon",
             NULL);
  /* the data, public: a scene fragment for the environments that have it */
  const char *boxes = morsim_environment_json("indoors-1/boxes");
  ck_assert_ptr_nonnull(boxes);
  cJSON *doc = cJSON_Parse(boxes);
  ck_assert_int_eq(cJSON_GetArraySize(cJSON_GetObjectItemCaseSensitive(doc, "objects")), 5);
  cJSON_Delete(doc);
  ck_assert_ptr_nonnull(morsim_environment_json("empty"));
  ck_assert_ptr_nonnull(morsim_environment_json("indoors-1/indoor-1"));
  ck_assert_ptr_null(morsim_environment_json("laas/grande_salle"));
  ck_assert_ptr_null(morsim_environment_json("moon"));
  ck_assert_ptr_null(morsim_environment_json(NULL));
}
END_TEST

START_TEST(test_indoors_boxes_has_its_boxes) {
  ck_assert_int_eq(morsim_world_set_environment(w, "indoors-1/boxes"), 0);
  ck_assert_int_eq(w->npassives, 0); /* made at start */
  ck_assert_int_eq(morsim_world_start(w), 0);
  static const struct {
    const char *name;
    double x, y;
  } boxes[] = {{"BlueBox", -3.5, -3.0}, {"GreenBox", -6.5, 6.0}, {"RedBox", -7.5, 0.0}};
  for (int i = 0; i < 3; i++) {
    morsim__passive *b = morsim__world_find_passive(w, boxes[i].name);
    ck_assert_ptr_nonnull(b);
    ck_assert(b->from_environment);
    ck_assert_ptr_nonnull(b->body); /* RIGID, 1 kg */
    ck_assert_double_eq(b->mass, 1.0);
    ck_assert_double_eq(b->size[2], 1.8);
    ck_assert_str_eq(cJSON_GetObjectItemCaseSensitive(b->properties, "Object")->valuestring,
                     boxes[i].name);
    morsim_pose p = pose_of(boxes[i].name);
    ck_assert_double_eq_tol(p.x, boxes[i].x, 1e-9);
    ck_assert_double_eq_tol(p.y, boxes[i].y, 1e-9);
  }
  ck_assert_ptr_nonnull(morsim__world_find_passive(w, "Plane")->geom);
  ck_assert_ptr_nonnull(morsim__world_find_passive(w, "Plane.001")->geom);
  /* the boxes settle on the ground: 0.9 m, half their height */
  ck_assert_int_eq(morsim_world_step(w, 120), 0);
  for (int i = 0; i < 3; i++) ck_assert_double_eq_tol(pose_of(boxes[i].name).z, 0.9, 0.01);
  cJSON *objs = us_req_json(w, "s", "s simulation get_scene_objects");
  us_keys_exactly(objs, "BlueBox,GreenBox,RedBox,Plane,Plane.001");
  cJSON_Delete(objs);
}
END_TEST

START_TEST(test_environment_name_clash) {
  /* a scene file that takes an environment object's name fails to load */
  load_fails("{\"morsim_scene\": 1, \"environment\": {\"name\": \"indoors-1/boxes\"},"
             " \"objects\": [{\"name\": \"RedBox\", \"shape\": \"none\"}]}",
             MORSIM_EEXIST, "RedBox", "indoors-1/boxes");
  ck_assert_str_eq(w->environment, "empty");
  /* through the C API the clash shows at start, which fails cleanly */
  ck_assert_int_eq(morsim_world_set_environment(w, "indoors-1/boxes"), 0);
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", "RedBox"), 0);
  ck_assert_int_eq(morsim_world_start(w), MORSIM_EEXIST);
  ck_assert_ptr_nonnull(strstr(morsim_world_errmsg(w), "RedBox"));
  ck_assert_ptr_nonnull(strstr(morsim_world_errmsg(w), "indoors-1/boxes"));
  ck_assert_int_eq(w->npassives, 0);
  ck_assert_ptr_null(w->physics);
  ck_assert_int_eq(w->started, 0);
}
END_TEST

START_TEST(test_services_cover_passive_objects) {
  ck_assert_int_eq(load(SCENE), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  cJSON *objs = us_req_json(w, "s", "s simulation get_scene_objects");
  us_keys_exactly(objs, "robot,crate,pillar,ball,wall,marker,dock,field");
  const cJSON *crate = cJSON_GetObjectItemCaseSensitive(objs, "crate");
  ck_assert_int_eq(cJSON_GetArraySize(crate), 3);
  us_keys_exactly(cJSON_GetArrayItem(crate, 0), "");
  ck_assert_double_eq_tol(cJSON_GetArrayItem(cJSON_GetArrayItem(crate, 1), 0)->valuedouble, 3, 1e-9);
  ck_assert_int_eq(cJSON_GetArraySize(cJSON_GetArrayItem(crate, 2)), 4);
  cJSON_Delete(objs);

  /* a dynamic object moves, a static one too, a marker and a zone too */
  US_REQ_EQ(w, "1 simulation set_object_position [\"crate\", [5, 5, 0.5], [0, 0, 1]]", "1 SUCCESS\n");
  morsim_pose p = pose_of("crate");
  ck_assert_double_eq_tol(p.x, 5, 1e-9);
  ck_assert_double_eq_tol(p.yaw, 1, 1e-9);
  US_REQ_EQ(w, "2 simulation set_object_position [\"pillar\", [1, 4, 1]]", "2 SUCCESS\n");
  p = pose_of("pillar");
  ck_assert_double_eq_tol(p.x, 1, 1e-9);
  ck_assert_double_eq_tol(p.yaw, 0.5, 1e-9); /* orientation kept */
  US_REQ_EQ(w, "3 simulation set_object_position [\"dock\", [20, 0, 1]]", "3 SUCCESS\n");
  double at[3] = {20, 0, 1};
  morsim__passive *found;
  ck_assert_int_eq(morsim__world_zones_at(w, at, NULL, &found, 1), 1);
  US_REQ_EQ(w, "4 simulation set_object_position [\"marker\", [1e9, 0, 0]]",
            "4 FAILED \"Position of 'marker' out of range: every coordinate must be within 100000 m\"\n");

  /* a false echo is falsy: a bare SUCCESS (MORSE) */
  US_REQ_EQ(w, "5 simulation set_object_visibility [\"crate\", false, true]", "5 SUCCESS\n");
  ck_assert_int_eq(morsim__world_find_passive(w, "crate")->visible, 0);
  US_REQ_EQ(w, "6 simulation set_object_dynamics [\"crate\", false]", "6 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 30), 0);
  ck_assert_double_eq_tol(pose_of("crate").z, 0.5, 1e-9); /* held, not falling */
  US_REQ_EQ(w, "7 simulation set_object_dynamics [\"crate\", true]", "7 SUCCESS true\n");
  US_REQ_EQ(w, "8 simulation set_object_dynamics [\"pillar\", false]", "8 SUCCESS\n");

  /* everything goes back to where the scene put it */
  US_REQ_EQ(w, "9 simulation reset_objects", "9 SUCCESS \"Objects restored to initial position\"\n");
  p = pose_of("crate");
  ck_assert_double_eq_tol(p.x, 3, 1e-9);
  ck_assert_double_eq_tol(p.yaw, 0, 1e-9);
  ck_assert_double_eq_tol(pose_of("pillar").x, 0, 1e-9);
  ck_assert_double_eq_tol(pose_of("dock").x, 10, 1e-9);
  /* and, as in MORSE, with its dynamics restored: a held box falls again,
   * a held robot too */
  US_REQ_EQ(w, "10 simulation set_object_dynamics [\"crate\", false]", "10 SUCCESS\n");
  US_REQ_EQ(w, "11 simulation set_object_dynamics [\"robot\", false]", "11 SUCCESS\n");
  US_REQ_EQ(w, "12 simulation reset_objects", "12 SUCCESS \"Objects restored to initial position\"\n");
  US_REQ_EQ(w, "13 simulation set_object_position [\"crate\", [3, 0, 2]]", "13 SUCCESS\n");
  US_REQ_EQ(w, "14 simulation set_object_position [\"robot\", [0, 0, 1]]", "14 SUCCESS\n");
  ck_assert_int_eq(morsim_world_step(w, 120), 0);
  ck_assert_double_eq_tol(pose_of("crate").z, 0.5, 0.01);
  ck_assert_double_eq_tol(pose_of("robot").z, 0.1, 0.02);
}
END_TEST

START_TEST(test_moving_a_component_moves_only_the_component) {
  ck_assert_int_eq(load(SCENE), 0);
  ck_assert_int_eq(morsim_world_start(w), 0);
  morsim_pose robot0 = pose_of("robot"), motion0 = pose_of("robot.motion");
  US_REQ_EQ(w, "1 simulation set_object_position [\"robot.pose\", [1, 2, 3]]", "1 SUCCESS\n");
  morsim_pose robot1 = pose_of("robot"), pose1 = pose_of("robot.pose");
  ck_assert_double_eq_tol(robot1.x, robot0.x, 1e-12);
  ck_assert_double_eq_tol(robot1.y, robot0.y, 1e-12);
  ck_assert_double_eq_tol(pose1.x, 1, 1e-9);
  ck_assert_double_eq_tol(pose1.y, 2, 1e-9);
  ck_assert_double_eq_tol(pose1.z, 3, 1e-9);
  ck_assert_double_eq_tol(pose_of("robot.motion").x, motion0.x, 1e-12);
  /* it stays attached: moving the robot carries the new offset along */
  US_REQ_EQ(w, "2 simulation set_object_position [\"robot\", [10, 0, 0.1]]", "2 SUCCESS\n");
  morsim_pose pose2 = pose_of("robot.pose");
  ck_assert_double_eq_tol(pose2.x, 10 + 1 - robot0.x, 1e-9);
  ck_assert_double_eq_tol(pose2.y, 2 - robot0.y, 1e-9);
  /* with an orientation, the component's world orientation */
  US_REQ_EQ(w, "3 simulation set_object_position [\"robot.pose\", [10, 0, 1], [0, 0, 0.7]]",
            "3 SUCCESS\n");
  ck_assert_double_eq_tol(pose_of("robot.pose").yaw, 0.7, 1e-9);
  ck_assert_double_eq_tol(pose_of("robot").yaw, 0, 1e-6);
}
END_TEST

START_TEST(test_dynamic_box_falls_and_static_stays) {
  ck_assert_int_eq(load("{\"morsim_scene\": 1, \"objects\": ["
                        " {\"name\": \"dyn\", \"shape\": \"box\", \"size\": [1, 1, 1], \"mass\": 1,"
                        "  \"translate\": [0, 0, 2]},"
                        " {\"name\": \"ball\", \"shape\": \"sphere\", \"radius\": 0.5, \"mass\": 1,"
                        "  \"translate\": [3, 0, 2]},"
                        " {\"name\": \"fixed\", \"shape\": \"box\", \"size\": [1, 1, 1],"
                        "  \"translate\": [6, 0, 2]}]}"),
                   0);
  ck_assert_int_eq(morsim_world_step(w, 180), 0);
  ck_assert_double_eq_tol(pose_of("dyn").z, 0.5, 0.01);
  ck_assert_double_eq_tol(pose_of("ball").z, 0.5, 0.01);
  ck_assert_double_eq_tol(pose_of("fixed").z, 2, 1e-12);
}
END_TEST

/* A 2 m cube of six quads (the loader makes them 12 triangles), centred
 * on the origin, written to a temporary file whose path goes to `path`. */
static void write_obj(char *path, size_t len, const char *text) {
  snprintf(path, len, "/tmp/morsim-test-XXXXXX");
  int fd = mkstemp(path);
  ck_assert_int_ge(fd, 0);
  FILE *f = fdopen(fd, "w");
  ck_assert_ptr_nonnull(f);
  fputs(text, f);
  fclose(f);
}

static const char CUBE_OBJ[] =
    "# a cube\n"
    "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\n"
    "v -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n"
    "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";

START_TEST(test_mesh_from_an_obj_file) {
  if (!morsim__obj_supported()) return; /* built with MORSIM_OBJ=OFF */
  char path[64], scene[1024];
  write_obj(path, sizeof path, CUBE_OBJ);
  /* scaled to 2 x 2 x 1 m, centred at (5, 0, 1): its top is at z = 1.5 */
  snprintf(scene, sizeof scene,
           "{\"morsim_scene\": 1, \"objects\": ["
           " {\"name\": \"rock\", \"shape\": \"mesh\", \"file\": \"%s\", \"scale\": [1, 1, 0.5],"
           "  \"translate\": [5, 0, 1], \"properties\": {\"Obstacle\": true}},"
           " {\"name\": \"crate\", \"shape\": \"box\", \"size\": [0.5, 0.5, 0.5], \"mass\": 1,"
           "  \"translate\": [5, 0, 3]}]}",
           path);
  ck_assert_msg(load(scene) == 0, "%s", morsim_world_errmsg(w));
  morsim__passive *rock = morsim__world_find_passive(w, "rock");
  ck_assert_int_eq(rock->shape, MORSIM__SHAPE_MESH);
  ck_assert_int_eq(rock->mesh.n_triangles, 12);
  ck_assert_int_eq(rock->mesh.n_vertices, 8);
  ck_assert_double_eq(rock->mesh.vertices[2], -0.5); /* scaled */
  ck_assert_int_eq(morsim_world_start(w), 0);
  ck_assert_ptr_nonnull(rock->geom);
  /* rays hit it, named by its passive */
  morsim__query *q = morsim__query_new(w->physics, MORSIM__QUERY_DEFAULT);
  double from[3] = {0, 0, 1}, dir[3] = {1, 0, 0};
  morsim__ray_hit hit;
  ck_assert_int_eq(morsim__query_ray(q, from, dir, 10, NULL, &hit), 1);
  ck_assert_ptr_eq(hit.owner, &rock->entity);
  ck_assert_ptr_null(morsim__entity_object(hit.owner)); /* a passive object, not a robot */
  ck_assert_double_eq_tol(hit.distance, 4, 1e-6);
  morsim__query_free(q);
  /* and a box falls onto it and stays there */
  ck_assert_int_eq(morsim_world_step(w, 180), 0);
  ck_assert_double_eq_tol(pose_of("crate").z, 1.75, 0.02);
  unlink(path);
}
END_TEST

START_TEST(test_mesh_errors) {
  char path[64], scene[512];
  write_obj(path, sizeof path, "v 0 0 0\nv 1 0 0\nf 1 2 7\n");
  static const char *const fmt = "{\"morsim_scene\": 1, \"objects\": [{\"name\": \"m\", %s}]}";
  snprintf(scene, sizeof scene, fmt, "\"shape\": \"mesh\", \"file\": \"/nonexistent/rock.obj\"");
  load_fails(scene, MORSIM_ENOENT, "/nonexistent/rock.obj", NULL);
  snprintf(scene, sizeof scene, fmt, "\"shape\": \"mesh\"");
  load_fails(scene, MORSIM_EPARSE, "'file'", NULL);
  snprintf(scene, sizeof scene, fmt, "\"shape\": \"box\", \"size\": [1, 1, 1], \"file\": \"x.obj\"");
  load_fails(scene, MORSIM_EPARSE, "'file'", NULL);
  if (!morsim__obj_supported()) return;
  char inner[160];
  snprintf(inner, sizeof inner, "\"shape\": \"mesh\", \"file\": \"%s\"", path);
  snprintf(scene, sizeof scene, fmt, inner);
  load_fails(scene, MORSIM_ENOENT, path, NULL); /* a face names vertex 7 of 2 */
  unlink(path);
  write_obj(path, sizeof path, CUBE_OBJ);
  snprintf(inner, sizeof inner, "\"shape\": \"mesh\", \"file\": \"%s\", \"mass\": 1", path);
  snprintf(scene, sizeof scene, fmt, inner);
  load_fails(scene, MORSIM_EPARSE, "mass", NULL); /* static only */
  snprintf(inner, sizeof inner, "\"shape\": \"mesh\", \"file\": \"%s\", \"scale\": [1, 0, 1]", path);
  snprintf(scene, sizeof scene, fmt, inner);
  load_fails(scene, MORSIM_ERANGE, "scale", NULL);
  unlink(path);
}
END_TEST

static Suite *passive_suite(void) {
  Suite *s = suite_create("passive");
  TCase *tc = tcase_create("core");
  tcase_add_checked_fixture(tc, setup, teardown);
  tcase_add_test(tc, test_objects_and_zones_load);
  tcase_add_test(tc, test_zones_containing_a_point);
  tcase_add_test(tc, test_bad_entries_name_the_key);
  tcase_add_test(tc, test_pseudo_component_names_are_reserved);
  tcase_add_test(tc, test_environment_names);
  tcase_add_test(tc, test_indoors_boxes_has_its_boxes);
  tcase_add_test(tc, test_environment_name_clash);
  tcase_add_test(tc, test_services_cover_passive_objects);
  tcase_add_test(tc, test_moving_a_component_moves_only_the_component);
  tcase_add_test(tc, test_dynamic_box_falls_and_static_stays);
  tcase_add_test(tc, test_mesh_from_an_obj_file);
  tcase_add_test(tc, test_mesh_errors);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(passive_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
