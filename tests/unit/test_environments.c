/* Unit tests for the shipped environments (lib/api/environments/<name>.json,
 * generated from MORSE's .blend files by tools/blend2env.py): each one
 * builds in a world with the objects its data names, and ray casts through
 * lib/physics/query.h hit the walls and furniture where MORSE's files put
 * them. Inline meshes of the scene format (lib/api/scene.c) too. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/environments.h"
#include "physics/query.h"
#include "unit_support.h"
#include "world/passive.h"
#include "world/world.h"

static morsim_world *w;
static morsim__query_backend backend = MORSIM__QUERY_DEFAULT;

static void setup(void) { w = us_world_new(1); }

static void teardown(void) {
  morsim_world_free(w);
  w = NULL;
}

static void start_in(const char *env) {
  ck_assert_int_eq(morsim_world_set_environment(w, env), 0);
  ck_assert_msg(morsim_world_start(w) == 0, "%s: %s", env, morsim_world_errmsg(w));
}

static const char *owner_name(const morsim__ray_hit *h) {
  const morsim__entity *e = h->owner;
  return e && morsim__entity_name(e) ? morsim__entity_name(e) : "";
}

/* Horizontal rays from (x, y, z), one per degree from angle 0 (+x) counter-
 * clockwise; out[k] for the ray at k degrees. Returns the number of hits. */
static int ring_at(double x, double y, double z, double range, morsim__ray_hit out[360]) {
  morsim__query *q = morsim__query_new(w->physics, backend);
  ck_assert_ptr_nonnull(q);
  double origin[3] = {x, y, z};
  double dirs[360 * 3];
  for (int k = 0; k < 360; k++) {
    double a = k * M_PI / 180;
    dirs[3 * k] = cos(a);
    dirs[3 * k + 1] = sin(a);
    dirs[3 * k + 2] = 0;
  }
  int n = morsim__query_rays(q, 360, origin, 1, dirs, range, NULL, out);
  morsim__query_free(q);
  ck_assert_int_ge(n, 0);
  return n;
}

static int ring(double z, double range, morsim__ray_hit out[360]) { return ring_at(0, 0, z, range, out); }

START_TEST(test_every_shipped_environment_builds) {
  /* one world each: every object of the data exists, from the environment,
   * with geometry where the data gives a shape */
  ck_assert_int_ge(morsim__env_fragment_count, 7);
  for (int i = 0; i < morsim__env_fragment_count; i++) {
    const char *name = morsim__env_fragments[i].name;
    ck_assert_int_eq(morsim__environment_status(name), MORSIM__ENV_DATA);
    morsim_world *saved = w;
    w = us_world_new(1);
    start_in(name);
    cJSON *doc = cJSON_Parse(morsim__env_fragments[i].json);
    ck_assert_ptr_nonnull(doc);
    const cJSON *objs = cJSON_GetObjectItemCaseSensitive(doc, "objects");
    const cJSON *zones = cJSON_GetObjectItemCaseSensitive(doc, "zones");
    ck_assert_int_eq(w->npassives, cJSON_GetArraySize(objs) + cJSON_GetArraySize(zones));
    const cJSON *o;
    cJSON_ArrayForEach(o, objs) {
      const char *n = cJSON_GetObjectItemCaseSensitive(o, "name")->valuestring;
      const char *shape = cJSON_GetObjectItemCaseSensitive(o, "shape")->valuestring;
      morsim__passive *p = morsim__world_find_passive(w, n);
      ck_assert_msg(p != NULL, "%s: %s missing", name, n);
      ck_assert(p->from_environment);
      if (strcmp(shape, "none") == 0) continue;
      if (cJSON_GetObjectItemCaseSensitive(o, "mass")) ck_assert_msg(p->body != NULL, "%s: %s", name, n);
      else ck_assert_msg(p->geom != NULL, "%s: %s has no geometry", name, n);
      if (strcmp(shape, "mesh") == 0)
        ck_assert_int_eq(p->mesh.n_triangles,
                         cJSON_GetArraySize(cJSON_GetObjectItemCaseSensitive(o, "triangles")) / 3);
    }
    cJSON_Delete(doc);
    morsim_world_free(w);
    w = saved;
  }
  /* MORSE's names without data keep the empty ground */
  ck_assert_int_eq(morsim__environment_status("laas/grande_salle"), MORSIM__ENV_NO_DATA);
  ck_assert_int_eq(morsim__environment_status("tum_kitchen/tum_kitchen"), MORSIM__ENV_NO_DATA);
}
END_TEST

START_TEST(test_indoor_1_walls) {
  /* MORSE's tutorial room: the robot starts at the origin. The .blend has two
   * walls, Plane (x = -17.71, y from -14.53 to 15.29) and Plane.001
   * (y = 14.05, x from -22.52 to 22.43), 4.4 m high, and its furniture in
   * the corner they make; towards +x and -y the room is open (as in MORSE). */
  start_in("indoors-1/indoor-1");
  morsim__ray_hit hits[360];
  ring(1.5, 100, hits);
  /* straight along -x: Plane, at its x */
  ck_assert_int_eq(hits[180].hit, 1);
  ck_assert_str_eq(owner_name(&hits[180]), "Plane");
  ck_assert_double_eq_tol(hits[180].distance, 17.712, 1e-3);
  ck_assert_double_eq_tol(fabs(hits[180].normal[0]), 1, 1e-9);
  /* every ray between 40 and 210 degrees hits a wall or the furniture in
   * front of it, within the corner's reach; the walls bound the distance */
  for (int k = 40; k <= 210; k++) {
    ck_assert_msg(hits[k].hit, "ray at %d degrees missed", k);
    double a = k * M_PI / 180;
    double to_plane = cos(a) < 0 ? 17.712 / -cos(a) : INFINITY;
    double to_plane001 = sin(a) > 0 ? 14.047 / sin(a) : INFINITY;
    ck_assert_msg(hits[k].distance <= fmin(to_plane, to_plane001) + 1e-3,
                  "ray at %d degrees: %g m, beyond the walls", k, hits[k].distance);
  }
  /* Plane.001 straight ahead of a ray that passes the furniture: from
   * (-3, 0) along +y, nothing stands before y = 14.05 */
  morsim__query *q = morsim__query_new(w->physics, MORSIM__QUERY_DEFAULT);
  morsim__ray_hit h;
  double from[3] = {-16, 0, 3.5}, up_y[3] = {0, 1, 0};
  ck_assert_int_eq(morsim__query_ray(q, from, up_y, 100, NULL, &h), 1);
  ck_assert_str_eq(owner_name(&h), "Plane.001");
  ck_assert_double_eq_tol(h.distance, 14.047, 1e-3);
  morsim__query_free(q);
  /* the open side: nothing towards +x and -y */
  for (int k = 280; k <= 350; k++) ck_assert_msg(!hits[k].hit, "ray at %d degrees hit %s", k, owner_name(&hits[k]));
  /* ODE's rays, where Embree is the default, give the same answers */
  if (morsim__query_have_embree()) {
    morsim__ray_hit ode[360];
    backend = MORSIM__QUERY_ODE;
    ring(1.5, 100, ode);
    backend = MORSIM__QUERY_DEFAULT;
    for (int k = 0; k < 360; k++) {
      ck_assert_int_eq(ode[k].hit, hits[k].hit);
      ck_assert_double_eq_tol(ode[k].distance, hits[k].distance, 1e-9);
      ck_assert_str_eq(owner_name(&ode[k]), owner_name(&hits[k]));
    }
  }
}
END_TEST

START_TEST(test_indoor_1_furniture) {
  start_in("indoors-1/indoor-1");
  /* the shelves are static boxes (their collision bounds), the desks
   * convex hulls, the boxes and the bottle 1-5 kg bodies */
  morsim__passive *shelf = morsim__world_find_passive(w, "Shelf_1.001");
  ck_assert_ptr_nonnull(shelf);
  ck_assert_int_eq(shelf->shape, MORSIM__SHAPE_BOX);
  ck_assert_ptr_nonnull(shelf->geom);
  morsim__passive *desk = morsim__world_find_passive(w, "Desk_1.001");
  ck_assert_int_eq(desk->shape, MORSIM__SHAPE_MESH);
  ck_assert_int_gt(desk->mesh.n_triangles, 20);
  morsim__passive *box = morsim__world_find_passive(w, "YellowBox");
  ck_assert_ptr_nonnull(box->body);
  ck_assert_double_eq(box->mass, 5);
  ck_assert_str_eq(cJSON_GetObjectItemCaseSensitive(box->properties, "Object")->valuestring, "Box");
  /* a ray down onto the shelf's top: its box, 1.51 m high, centred on the
   * object's origin (BGE's bounds), which stands 0.48 m below the middle
   * of its mesh: the top at 1.04 m, the box's bottom under the ground */
  morsim__query *q = morsim__query_new(w->physics, MORSIM__QUERY_DEFAULT);
  morsim__ray_hit h;
  double from[3] = {-12.2, 11.4, 5}, down[3] = {0, 0, -1};
  ck_assert_int_eq(morsim__query_ray(q, from, down, 10, NULL, &h), 1);
  ck_assert_str_eq(owner_name(&h), "Shelf_1.001");
  ck_assert_double_eq_tol(h.point[2], 0.289783 + 1.506968 / 2, 1e-6);
  morsim__query_free(q);
}
END_TEST

START_TEST(test_apartment_walls) {
  /* MORSE's apartment: the walls (C6_plein_ext_P, 2.5 m high, x from -5.74
   * to 1.46, y from -2.19 to 6.08) close the rooms north of y = 1.9; the
   * south part (round the origin) is open but for a wall at x = -5.7. From
   * a room's middle at 2.2 m, above the doors, windows and furniture, every
   * ray meets a wall within the apartment's diagonal */
  start_in("apartment");
  morsim__ray_hit hits[360];
  ck_assert_int_eq(ring_at(-3.5, 4.0, 2.2, 50, hits), 360);
  for (int k = 0; k < 360; k++) {
    ck_assert_msg(hits[k].distance < hypot(7.2, 8.27), "ray at %d degrees: %g m", k, hits[k].distance);
    ck_assert_str_eq(owner_name(&hits[k]), "C6_plein_ext_P");
  }
  /* along -x, the west wall's inner face at x = -5.67 */
  ck_assert_double_eq_tol(hits[180].distance, 5.67 - 3.5, 0.01);
  /* at 1 m the doors and windows let some rays out, and furniture stops others */
  int out = 0, furniture = 0;
  ring_at(-3.5, 4.0, 1.0, 50, hits);
  for (int k = 0; k < 360; k++) {
    out += !hits[k].hit;
    furniture += hits[k].hit && strcmp(owner_name(&hits[k]), "C6_plein_ext_P") != 0;
  }
  ck_assert_int_gt(out, 0);
  ck_assert_int_gt(furniture, 0);
  /* round the origin the apartment is open towards +x and -y */
  ring(2.2, 50, hits);
  ck_assert_int_eq(hits[300].hit, 0);
  ck_assert_int_eq(hits[180].hit, 1);
  ck_assert_double_eq_tol(hits[180].distance, 5.67, 0.01);
}
END_TEST

START_TEST(test_tutorial_scene_and_sandbox_are_closed) {
  start_in("human_tut/tutorial_scene");
  morsim__ray_hit hits[360];
  /* the human tutorial's room: walls at x = +-4, y = +-6, 2.5 m high, with a
   * doorway the walls' full height in the +x wall, y from -1.03 to 1.04 */
  ring(2.3, 50, hits);
  for (int k = 0; k < 360; k++) {
    int doorway = k <= 14 || k >= 346;
    int beside = k == 15 || k == 345; /* the door's edges: either way */
    if (beside) continue;
    ck_assert_msg(hits[k].hit == !doorway, "ray at %d degrees: hit %d", k, hits[k].hit);
    if (!doorway) ck_assert_double_le(hits[k].distance, hypot(4.01, 6.01) + 1e-3);
  }
  morsim_world_free(w);
  w = us_world_new(1);
  /* the sandbox's arena: its low walls (boxes 0.65 m high, 1.4 m thick,
   * 18 m long) centred at +-9.7 m, which leave the corners open: a ray
   * along a diagonal can pass between two of them */
  start_in("sandbox");
  int hit = ring(0.3, 50, hits);
  ck_assert_int_ge(hit, 356);
  for (int k = 0; k < 360; k++) {
    int diagonal = abs(k % 90 - 45) <= 1;
    ck_assert_msg(hits[k].hit || diagonal, "ray at %d degrees missed", k);
    if (hits[k].hit) ck_assert_double_le(hits[k].distance, 9.0 * sqrt(2));
  }
}
END_TEST

/* An ATRV at the origin of the tutorial scene, facing -x, driven at 1 m/s for
 * `seconds`: where it ends (x). */
static double drive_west(const char *env, double seconds) {
  morsim_world *d = us_world_new(1);
  ck_assert_int_eq(morsim_world_set_environment(d, env), 0);
  ck_assert_int_eq(morsim_robot_add(d, "ATRV", "robot"), 0);
  ck_assert_int_eq(morsim_component_add(d, "MotionVW", "robot.motion"), 0);
  ck_assert_int_eq(morsim_component_add_service(d, "robot.motion"), 0);
  morsim_pose start = {0, 0, 0.1, 0, 0, M_PI};
  ck_assert_int_eq(morsim_object_set_pose(d, "robot", &start), 0);
  ck_assert_int_eq(morsim_world_start(d), 0);
  us_req(d, "m robot.motion set_speed [1.0, 0.0]");
  ck_assert_int_eq(morsim_world_step(d, (int)(seconds * 60)), 0);
  morsim_pose p;
  ck_assert_int_eq(morsim_object_get_pose(d, "robot", &p), 0);
  morsim_world_free(d);
  return p.x;
}

START_TEST(test_robots_collide_with_the_walls) {
  /* on the empty ground the robot drives 8 m; in the tutorial's room its
   * west wall (a triangle mesh, inner face at x = -4.0) stops it, the
   * ATRV's front (0.57 m ahead of its origin) against the wall */
  double free_x = drive_west("empty", 8);
  ck_assert_double_lt(free_x, -7);
  double x = drive_west("human_tut/tutorial_scene", 8);
  ck_assert_msg(x > -4.0 + 0.55 && x < -4.0 + 0.6, "the robot stopped at x = %g", x);
}
END_TEST

START_TEST(test_inline_mesh) {
  /* a tetrahedron given inline, as the shipped data gives meshes */
  static const char scene[] =
      "{\"morsim_scene\": 1, \"objects\": [{\"name\": \"t\", \"shape\": \"mesh\","
      " \"translate\": [0, 0, 1], \"vertices\": [0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1],"
      " \"triangles\": [0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3]}]}";
  ck_assert_msg(morsim_world_load_scene(w, scene, strlen(scene)) == 0, "%s", morsim_world_errmsg(w));
  morsim__passive *t = morsim__world_find_passive(w, "t");
  ck_assert_int_eq(t->shape, MORSIM__SHAPE_MESH);
  ck_assert_int_eq(t->mesh.n_vertices, 4);
  ck_assert_int_eq(t->mesh.n_triangles, 4);
  ck_assert_int_eq(morsim_world_start(w), 0);
  morsim__query *q = morsim__query_new(w->physics, MORSIM__QUERY_DEFAULT);
  morsim__ray_hit h;
  double from[3] = {0.2, 0.2, 5}, down[3] = {0, 0, -1};
  ck_assert_int_eq(morsim__query_ray(q, from, down, 10, NULL, &h), 1);
  ck_assert_str_eq(owner_name(&h), "t");
  ck_assert_double_eq_tol(h.point[2], 1.6, 1e-9); /* the face x + y + z = 1, 1 m up */
  morsim__query_free(q);
}
END_TEST

static void inline_fails(const char *object, const char *needle) {
  char scene[1024];
  snprintf(scene, sizeof scene, "{\"morsim_scene\": 1, \"objects\": [%s]}", object);
  int rc = morsim_world_load_scene(w, scene, strlen(scene));
  ck_assert_msg(rc < 0, "loaded: %s", object);
  ck_assert_msg(strstr(morsim_world_errmsg(w), needle) != NULL, "'%s' lacks '%s'",
                morsim_world_errmsg(w), needle);
  ck_assert_int_eq(w->npassives, 0);
}

START_TEST(test_inline_mesh_errors) {
#define M "{\"name\": \"m\", \"shape\": \"mesh\", "
  inline_fails(M "\"vertices\": [0, 0, 0, 1, 0, 0, 0, 1, 0]}", "'vertices' and 'triangles'");
  inline_fails(M "\"vertices\": [0, 0, 0, 1, 0, 0, 0, 1], \"triangles\": [0, 1, 2]}", "'vertices'");
  inline_fails(M "\"vertices\": [0, 0, 0, 1, 0, 0, 0, 1, 0], \"triangles\": [0, 1]}", "'triangles'");
  inline_fails(M "\"vertices\": [0, 0, 0, 1, 0, 0, 0, 1, 0], \"triangles\": [0, 1, 3]}", "indices");
  inline_fails(M "\"vertices\": [0, 0, 0, 1, 0, 0, 0, 1, 0], \"triangles\": [0, 1, 1.5]}", "indices");
  inline_fails(M "\"vertices\": [0, 0, 0, 1, 0, 0, 0, 1, 2e5], \"triangles\": [0, 1, 2]}", "1e5");
  inline_fails(M "\"vertices\": [0, 0, 0, 1, 0, 0, 0, 1, \"a\"], \"triangles\": [0, 1, 2]}", "finite");
  inline_fails(M "\"file\": \"x.obj\", \"vertices\": [0, 0, 0, 1, 0, 0, 0, 1, 0], \"triangles\": [0, 1, 2]}",
               "not both");
  inline_fails("{\"name\": \"b\", \"shape\": \"box\", \"size\": [1, 1, 1], \"vertices\": [0]}",
               "'vertices' is for a mesh");
  inline_fails(M "\"vertices\": [0, 0, 0, 1, 0, 0, 0, 1, 0], \"triangles\": [0, 1, 2], \"mass\": 1}",
               "dynamic");
#undef M
}
END_TEST

static Suite *environments_suite(void) {
  Suite *s = suite_create("environments");
  TCase *tc = tcase_create("core");
  tcase_set_timeout(tc, 60);
  tcase_add_checked_fixture(tc, setup, teardown);
  tcase_add_test(tc, test_every_shipped_environment_builds);
  tcase_add_test(tc, test_indoor_1_walls);
  tcase_add_test(tc, test_indoor_1_furniture);
  tcase_add_test(tc, test_apartment_walls);
  tcase_add_test(tc, test_tutorial_scene_and_sandbox_are_closed);
  tcase_add_test(tc, test_robots_collide_with_the_walls);
  tcase_add_test(tc, test_inline_mesh);
  tcase_add_test(tc, test_inline_mesh_errors);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(environments_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
