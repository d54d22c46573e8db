/* Unit tests for scene queries (lib/physics/query.c) and the static
 * geometry they hit (lib/physics/physics.c): ray casts with known answers
 * against boxes, spheres, cylinders and planes, misses and range, the
 * nearest of several hits, ignoring the caster, robot bodies (where they
 * are now), scans, radius queries, line of sight; and, on a random scene,
 * ODE's rays and Embree agree. Every query test runs on each back-end
 * built in. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "morsim/morsim.h"
#include "physics/physics.h"
#include "physics/query.h"

#define EXACT 1e-9

/* Owners are only compared, never dereferenced: distinct addresses. */
static char owner_a, owner_b, owner_c, owner_ground, owner_robot, owner_other;

static morsim__query_backend backends[2];
static int n_backends;

typedef struct scene {
  morsim__physics *p;
  morsim__query *q;
} scene;

static scene scene_new(int backend_index) {
  scene s;
  s.p = morsim__physics_new(9.81, 1, 16);
  ck_assert_ptr_nonnull(s.p);
  morsim__physics_set_ground_owner(s.p, &owner_ground);
  s.q = morsim__query_new(s.p, backends[backend_index]);
  ck_assert_ptr_nonnull(s.q);
  ck_assert_int_eq(morsim__query_backend_of(s.q), backends[backend_index]);
  return s;
}

static void scene_free(scene *s) {
  morsim__query_free(s->q);
  morsim__physics_free(s->p);
}

static morsim__xform pose_at(double x, double y, double z, double roll, double pitch, double yaw) {
  morsim__xform t;
  double p[3] = {x, y, z};
  morsim__xform_from_euler(&t, p, roll, pitch, yaw);
  return t;
}

static morsim__static *add_shape(scene *s, morsim__shape shape, double a, double b, double c,
                                 morsim__xform pose, void *owner) {
  morsim__static_desc d = {.shape = shape, .size = {a, b, c}, .friction = 0.5, .owner = owner};
  morsim__static *st = morsim__physics_add_static(s->p, &d, &pose);
  ck_assert_ptr_nonnull(st);
  return st;
}

static morsim__body *add_robot(scene *s, double x, double y, void *owner) {
  morsim__body_desc d = {.mass = 10, .size = {1, 1, 1}, .friction = 0.5};
  morsim__xform pose = pose_at(x, y, 0.5, 0, 0, 0);
  morsim__body *b = morsim__physics_add_body(s->p, &d, &pose);
  ck_assert_ptr_nonnull(b);
  morsim__body_set_owner(b, owner);
  return b;
}

static morsim__ray_hit cast(scene *s, double ox, double oy, double oz, double dx, double dy,
                            double dz, double range, const morsim__query_filter *f, int expect) {
  double o[3] = {ox, oy, oz}, d[3] = {dx, dy, dz};
  morsim__ray_hit h;
  ck_assert_int_eq(morsim__query_ray(s->q, o, d, range, f, &h), expect);
  ck_assert_int_eq(h.hit, expect);
  return h;
}

#define ASSERT_NEAR(a, b, tol) \
  ck_assert_msg(fabs((a) - (b)) <= (tol), "%s = %.15g, expected %.15g", #a, (double)(a), (double)(b))
#define ASSERT_VEC(v, x, y, z, tol) \
  do {                              \
    ASSERT_NEAR((v)[0], x, tol);    \
    ASSERT_NEAR((v)[1], y, tol);    \
    ASSERT_NEAR((v)[2], z, tol);    \
  } while (0)

START_TEST(test_box) {
  scene s = scene_new(_i);
  add_shape(&s, MORSIM__SHAPE_BOX, 2, 2, 2, pose_at(5, 0, 1, 0, 0, 0), &owner_a);
  morsim__ray_hit h = cast(&s, 0, 0, 1, 1, 0, 0, 100, NULL, 1);
  ASSERT_NEAR(h.distance, 4.0, EXACT);
  ASSERT_VEC(h.point, 4, 0, 1, EXACT);
  ASSERT_VEC(h.normal, -1, 0, 0, EXACT);
  ck_assert_ptr_eq(h.owner, &owner_a);
  ck_assert_int_eq(h.is_body, 0);
  /* a direction that is not unit length gives the same distance */
  h = cast(&s, 0, 0, 1, 3, 0, 0, 100, NULL, 1);
  ASSERT_NEAR(h.distance, 4.0, EXACT);
  /* from above, onto the top face */
  h = cast(&s, 5.5, 0.5, 10, 0, 0, -1, 100, NULL, 1);
  ASSERT_NEAR(h.distance, 8.0, EXACT);
  ASSERT_VEC(h.normal, 0, 0, 1, EXACT);
  scene_free(&s);
}
END_TEST

START_TEST(test_rotated_box) {
  scene s = scene_new(_i);
  /* Turned 45 degrees: at y = 0.5 the ray meets the face x - y = 5 - sqrt(2),
   * at y = -0.5 the face x + y = 5 - sqrt(2). */
  add_shape(&s, MORSIM__SHAPE_BOX, 2, 2, 2, pose_at(5, 0, 1, 0, 0, M_PI / 4), &owner_a);
  morsim__ray_hit h = cast(&s, 0, 0.5, 1, 1, 0, 0, 100, NULL, 1);
  ASSERT_NEAR(h.distance, 5.5 - sqrt(2.0), EXACT);
  ASSERT_VEC(h.normal, -M_SQRT1_2, M_SQRT1_2, 0, EXACT);
  h = cast(&s, 0, -0.5, 1, 1, 0, 0, 100, NULL, 1);
  ASSERT_NEAR(h.distance, 5.5 - sqrt(2.0), EXACT);
  ASSERT_VEC(h.normal, -M_SQRT1_2, -M_SQRT1_2, 0, EXACT);
  /* along the diagonal: the near edge */
  h = cast(&s, 0, 0, 1, 1, 0, 0, 100, NULL, 1);
  ASSERT_NEAR(h.distance, 5.0 - sqrt(2.0), EXACT);
  scene_free(&s);
}
END_TEST

START_TEST(test_sphere) {
  scene s = scene_new(_i);
  add_shape(&s, MORSIM__SHAPE_SPHERE, 1, 0, 0, pose_at(0, 5, 1, 0, 0, 0), &owner_b);
  morsim__ray_hit h = cast(&s, 0, 0, 1, 0, 1, 0, 100, NULL, 1);
  ASSERT_NEAR(h.distance, 4.0, EXACT);
  ASSERT_VEC(h.normal, 0, -1, 0, EXACT);
  ck_assert_ptr_eq(h.owner, &owner_b);
  /* off-centre: x = 0.6 meets it at y = 5 - 0.8 */
  h = cast(&s, 0.6, 0, 1, 0, 1, 0, 100, NULL, 1);
  ASSERT_NEAR(h.distance, 4.2, EXACT);
  ASSERT_VEC(h.normal, 0.6, -0.8, 0, EXACT);
  /* from the centre: where it leaves, the normal facing the ray */
  h = cast(&s, 0, 5, 1, 0, 1, 0, 100, NULL, 1);
  ASSERT_NEAR(h.distance, 1.0, EXACT);
  ASSERT_VEC(h.normal, 0, -1, 0, EXACT);
  /* beside it */
  cast(&s, 1.01, 0, 1, 0, 1, 0, 100, NULL, 0);
  scene_free(&s);
}
END_TEST

START_TEST(test_cylinder) {
  scene s = scene_new(_i);
  /* upright, radius 0.5, 2 m tall, standing on the ground at x = 3 */
  add_shape(&s, MORSIM__SHAPE_CYLINDER, 0.5, 2, 0, pose_at(3, 0, 1, 0, 0, 0), &owner_c);
  morsim__ray_hit h = cast(&s, 0, 0, 1, 1, 0, 0, 100, NULL, 1);
  ASSERT_NEAR(h.distance, 2.5, EXACT);
  ASSERT_VEC(h.normal, -1, 0, 0, EXACT);
  ck_assert_ptr_eq(h.owner, &owner_c);
  /* off-axis: y = 0.3 meets the side at x = 3 - 0.4 */
  h = cast(&s, 0, 0.3, 1, 1, 0, 0, 100, NULL, 1);
  ASSERT_NEAR(h.distance, 2.6, EXACT);
  ASSERT_VEC(h.normal, -0.8, 0.6, 0, EXACT);
  /* onto the top cap */
  h = cast(&s, 3.2, 0.1, 10, 0, 0, -1, 100, NULL, 1);
  ASSERT_NEAR(h.distance, 8.0, EXACT);
  ASSERT_VEC(h.normal, 0, 0, 1, EXACT);
  /* passing over it */
  h = cast(&s, 0, 0, 2.01, 1, 0, 0, 100, NULL, 0);
  /* lying along y at x = 10: its cap faces the ray from y = 0 */
  add_shape(&s, MORSIM__SHAPE_CYLINDER, 0.5, 2, 0, pose_at(10, 4, 1, M_PI / 2, 0, 0), &owner_a);
  h = cast(&s, 10, 0, 1, 0, 1, 0, 100, NULL, 1);
  ASSERT_NEAR(h.distance, 3.0, EXACT);
  ASSERT_VEC(h.normal, 0, -1, 0, EXACT);
  ck_assert_ptr_eq(h.owner, &owner_a);
  scene_free(&s);
}
END_TEST

START_TEST(test_planes) {
  scene s = scene_new(_i);
  /* the ground, z = 0 */
  morsim__ray_hit h = cast(&s, 0, 0, 2, 1, 0, -1, 100, NULL, 1);
  ASSERT_NEAR(h.distance, 2 * sqrt(2.0), EXACT);
  ASSERT_VEC(h.point, 2, 0, 0, EXACT);
  ASSERT_VEC(h.normal, 0, 0, 1, EXACT);
  ck_assert_ptr_eq(h.owner, &owner_ground);
  /* a wall: the plane x = 7 (the pose's z turned onto -x) */
  add_shape(&s, MORSIM__SHAPE_PLANE, 0, 0, 0, pose_at(7, 3, 1, 0, -M_PI / 2, 0), &owner_b);
  h = cast(&s, 0, 0, 1, 1, 0, 0, 100, NULL, 1);
  ASSERT_NEAR(h.distance, 7.0, EXACT);
  ASSERT_VEC(h.normal, -1, 0, 0, EXACT);
  ck_assert_ptr_eq(h.owner, &owner_b);
  /* two-sided: from behind it too */
  h = cast(&s, 9, 0, 1, -1, 0, 0, 100, NULL, 1);
  ASSERT_NEAR(h.distance, 2.0, EXACT);
  ASSERT_VEC(h.normal, 1, 0, 0, EXACT);
  /* a box standing on the ground, seen from below: the box, not the
   * ground at the same distance */
  add_shape(&s, MORSIM__SHAPE_BOX, 2, 2, 2, pose_at(-5, 0, 1, 0, 0, 0), &owner_a);
  h = cast(&s, -5, 0, -1, 0, 0, 1, 100, NULL, 1);
  ASSERT_NEAR(h.distance, 1.0, EXACT);
  ck_assert_ptr_eq(h.owner, &owner_a);
  scene_free(&s);
}
END_TEST

/* A wall of two triangles, 2 m wide and 2 m tall, in its pose's yz plane. */
static const double wall_vertices[] = {0, -1, 0, 0, 1, 0, 0, 1, 2, 0, -1, 2};
static const unsigned wall_triangles[] = {0, 1, 2, 0, 2, 3};

static morsim__static *add_mesh(scene *s, const double *v, int nv, const unsigned *t, int nt,
                                morsim__xform pose, void *owner) {
  morsim__static_desc d = {.shape = MORSIM__SHAPE_MESH, .friction = 0.5, .owner = owner,
                           .vertices = v, .n_vertices = nv, .triangles = t, .n_triangles = nt};
  morsim__static *st = morsim__physics_add_static(s->p, &d, &pose);
  ck_assert_ptr_nonnull(st);
  return st;
}

START_TEST(test_mesh) {
  scene s = scene_new(_i);
  add_mesh(&s, wall_vertices, 4, wall_triangles, 2, pose_at(5, 0, 0, 0, 0, 0), &owner_a);
  morsim__ray_hit h = cast(&s, 0, 0, 1, 1, 0, 0, 100, NULL, 1);
  ASSERT_NEAR(h.distance, 5.0, EXACT);
  ASSERT_VEC(h.normal, -1, 0, 0, EXACT);
  ck_assert_ptr_eq(h.owner, &owner_a);
  /* a surface: from behind too, on the other triangle */
  h = cast(&s, 10, 0.5, 0.2, -1, 0, 0, 100, NULL, 1);
  ASSERT_NEAR(h.distance, 5.0, EXACT);
  ASSERT_VEC(h.normal, 1, 0, 0, EXACT);
  /* beside it, and over it */
  cast(&s, 0, 1.5, 1, 1, 0, 0, 100, NULL, 0);
  cast(&s, 0, 0, 2.5, 1, 0, 0, 100, NULL, 0);
  /* slanted: 45 degrees down onto the wall's face */
  h = cast(&s, 4, 0, 2, 1, 0, -1, 100, NULL, 1);
  ASSERT_NEAR(h.distance, sqrt(2.0), EXACT);
  ASSERT_VEC(h.point, 5, 0, 1, EXACT);
  /* turned 90 degrees about z at (0, 5): the wall is now y = 5 */
  add_mesh(&s, wall_vertices, 4, wall_triangles, 2, pose_at(0, 5, 0, 0, 0, M_PI / 2), &owner_b);
  h = cast(&s, 0, 0, 1, 0, 1, 0, 100, NULL, 1);
  ASSERT_NEAR(h.distance, 5.0, EXACT);
  ASSERT_VEC(h.normal, 0, -1, 0, EXACT);
  ck_assert_ptr_eq(h.owner, &owner_b);
  /* radius: to the face, and to an edge */
  double p1[3] = {3, 0, 1}, p2[3] = {3, -3, 1};
  void *ign[] = {&owner_ground, &owner_b};
  morsim__query_filter f = {ign, 2};
  morsim__near near[4];
  ck_assert_int_eq(morsim__query_radius(s.q, p1, 2.5, &f, near, 4), 1);
  ck_assert_ptr_eq(near[0].owner, &owner_a);
  ASSERT_NEAR(near[0].distance, 2.0, EXACT);
  ck_assert_int_eq(morsim__query_radius(s.q, p2, 3.0, &f, near, 4), 1);
  ASSERT_NEAR(near[0].distance, sqrt(8.0), EXACT);
  ck_assert_int_eq(morsim__query_radius(s.q, p2, 2.8, &f, near, 4), 0);
  /* line of sight through the wall */
  double a[3] = {0, 0, 1}, b[3] = {8, 0, 1};
  ck_assert_int_eq(morsim__query_line_of_sight(s.q, a, b, NULL), 0);
  /* bad meshes */
  unsigned bad_index[] = {0, 1, 4};
  morsim__static_desc d = {.shape = MORSIM__SHAPE_MESH, .vertices = wall_vertices, .n_vertices = 4,
                           .triangles = bad_index, .n_triangles = 1};
  morsim__xform p0 = pose_at(0, 0, 0, 0, 0, 0);
  ck_assert_ptr_null(morsim__physics_add_static(s.p, &d, &p0));
  d.triangles = wall_triangles;
  d.n_vertices = 2;
  ck_assert_ptr_null(morsim__physics_add_static(s.p, &d, &p0));
  d.n_vertices = 4;
  d.vertices = NULL;
  ck_assert_ptr_null(morsim__physics_add_static(s.p, &d, &p0));
  scene_free(&s);
}
END_TEST

START_TEST(test_miss_and_range) {
  scene s = scene_new(_i);
  add_shape(&s, MORSIM__SHAPE_BOX, 2, 2, 2, pose_at(5, 0, 1, 0, 0, 0), &owner_a);
  /* into the sky: a miss reads the maximum range */
  morsim__ray_hit h = cast(&s, 0, 0, 1, 0, 0, 1, 30, NULL, 0);
  ASSERT_NEAR(h.distance, 30, 0);
  ASSERT_VEC(h.point, 0, 0, 31, EXACT);
  ck_assert_ptr_null(h.owner);
  /* short of the box, then exactly on it */
  cast(&s, 0, 0, 1, 1, 0, 0, 3.999, NULL, 0);
  h = cast(&s, 0, 0, 1, 1, 0, 0, 4.0, NULL, 1);
  ASSERT_NEAR(h.distance, 4.0, EXACT);
  /* pointing away */
  cast(&s, 0, 0, 1, -1, 0, 0, 100, NULL, 0);
  /* bad input */
  double o[3] = {0, 0, 1}, zero[3] = {0, 0, 0}, nan3[3] = {NAN, 0, 0}, x[3] = {1, 0, 0};
  double far[3] = {2e5, 0, 0};
  ck_assert_int_eq(morsim__query_ray(s.q, o, zero, 10, NULL, &h), MORSIM_EINVAL);
  ck_assert_int_eq(morsim__query_ray(s.q, o, nan3, 10, NULL, &h), MORSIM_EINVAL);
  ck_assert_int_eq(morsim__query_ray(s.q, far, x, 10, NULL, &h), MORSIM_EINVAL);
  ck_assert_int_eq(morsim__query_ray(s.q, o, x, 0, NULL, &h), MORSIM_EINVAL);
  ck_assert_int_eq(morsim__query_ray(s.q, o, x, INFINITY, NULL, &h), MORSIM_EINVAL);
  scene_free(&s);
}
END_TEST

START_TEST(test_nearest_of_several) {
  scene s = scene_new(_i);
  /* added far first, so that the order they are found in is not the answer */
  add_shape(&s, MORSIM__SHAPE_BOX, 1, 1, 1, pose_at(12, 0, 1, 0, 0, 0), &owner_c);
  add_shape(&s, MORSIM__SHAPE_SPHERE, 0.5, 0, 0, pose_at(8, 0, 1, 0, 0, 0), &owner_b);
  add_shape(&s, MORSIM__SHAPE_BOX, 1, 1, 1, pose_at(4, 0, 1, 0, 0, 0), &owner_a);
  morsim__ray_hit h = cast(&s, 0, 0, 1, 1, 0, 0, 100, NULL, 1);
  ASSERT_NEAR(h.distance, 3.5, EXACT);
  ck_assert_ptr_eq(h.owner, &owner_a);
  /* looking back from beyond them all */
  h = cast(&s, 20, 0, 1, -1, 0, 0, 100, NULL, 1);
  ASSERT_NEAR(h.distance, 7.5, EXACT);
  ck_assert_ptr_eq(h.owner, &owner_c);
  /* ignoring the nearest gives the next */
  void *ign[] = {&owner_a};
  morsim__query_filter f = {ign, 1};
  h = cast(&s, 0, 0, 1, 1, 0, 0, 100, &f, 1);
  ASSERT_NEAR(h.distance, 7.5, EXACT);
  ck_assert_ptr_eq(h.owner, &owner_b);
  scene_free(&s);
}
END_TEST

START_TEST(test_robot_bodies) {
  scene s = scene_new(_i);
  morsim__body *me = add_robot(&s, 0, 0, &owner_robot);
  morsim__body *other = add_robot(&s, 6, 0, &owner_other);
  (void)me;
  /* from inside its own box a ray hits where it leaves it */
  morsim__ray_hit h = cast(&s, 0, 0, 0.5, 1, 0, 0, 100, NULL, 1);
  ASSERT_NEAR(h.distance, 0.5, EXACT);
  ck_assert_ptr_eq(h.owner, &owner_robot);
  ck_assert_int_eq(h.is_body, 1);
  /* from under the ground: its bottom face, not the ground at the same
   * distance */
  h = cast(&s, 0.1, 0.1, -1, 0, 0, 1, 100, NULL, 1);
  ASSERT_NEAR(h.distance, 1.0, EXACT);
  ck_assert_ptr_eq(h.owner, &owner_robot);
  /* looking through itself it sees the other robot */
  void *ign[] = {&owner_robot};
  morsim__query_filter self = {ign, 1};
  h = cast(&s, 0, 0, 0.5, 1, 0, 0, 100, &self, 1);
  ASSERT_NEAR(h.distance, 5.5, EXACT);
  ck_assert_ptr_eq(h.owner, &owner_other);
  ck_assert_int_eq(h.is_body, 1);
  /* where the body is now: teleported */
  morsim__xform far = pose_at(10, 0, 0.5, 0, 0, 0);
  ck_assert_int_eq(morsim__body_set_xform(other, &far), 0);
  h = cast(&s, 0, 0, 0.5, 1, 0, 0, 100, &self, 1);
  ASSERT_NEAR(h.distance, 9.5, EXACT);
  /* and moved by the physics: driven along x for a second */
  double v[3] = {1, 0, 0}, w[3] = {0, 0, 0};
  for (int i = 0; i < 60; i++) {
    morsim__body_drive(other, v, w, 1);
    morsim__physics_step(s.p, 1.0 / 60);
  }
  morsim__xform now;
  morsim__body_get_xform(other, &now);
  ck_assert_msg(now.p[0] > 10.5, "the robot did not move (x = %g)", now.p[0]);
  double o[3] = {0, 0, now.p[2]}, d[3] = {1, 0, 0};
  ck_assert_int_eq(morsim__query_ray(s.q, o, d, 100, &self, &h), 1);
  /* it has turned a little, if at all: its back face is about 0.5 behind */
  ASSERT_NEAR(h.distance, now.p[0] - 0.5, 0.01);
  ck_assert_ptr_eq(h.owner, &owner_other);
  scene_free(&s);
}
END_TEST

START_TEST(test_static_changes) {
  scene s = scene_new(_i);
  morsim__static *box = add_shape(&s, MORSIM__SHAPE_BOX, 2, 2, 2, pose_at(5, 0, 1, 0, 0, 0), &owner_a);
  cast(&s, 0, 0, 1, 1, 0, 0, 100, NULL, 1);
  morsim__xform moved = pose_at(9, 0, 1, 0, 0, 0), got;
  ck_assert_int_eq(morsim__static_set_xform(box, &moved), 0);
  morsim__static_get_xform(box, &got);
  ASSERT_VEC(got.p, 9, 0, 1, 0);
  morsim__ray_hit h = cast(&s, 0, 0, 1, 1, 0, 0, 100, NULL, 1);
  ASSERT_NEAR(h.distance, 8.0, EXACT);
  morsim__xform outside = pose_at(1e6, 0, 0, 0, 0, 0);
  ck_assert_int_eq(morsim__static_set_xform(box, &outside), -1);
  morsim__static_remove(box);
  cast(&s, 0, 0, 1, 1, 0, 0, 100, NULL, 0);
  /* bad descriptions */
  morsim__static_desc bad = {.shape = MORSIM__SHAPE_BOX, .size = {1, 0, 1}};
  morsim__xform p0 = pose_at(0, 0, 0, 0, 0, 0);
  ck_assert_ptr_null(morsim__physics_add_static(s.p, &bad, &p0));
  bad = (morsim__static_desc){.shape = MORSIM__SHAPE_SPHERE, .size = {NAN}};
  ck_assert_ptr_null(morsim__physics_add_static(s.p, &bad, &p0));
  bad = (morsim__static_desc){.shape = (morsim__shape)42, .size = {1, 1, 1}};
  ck_assert_ptr_null(morsim__physics_add_static(s.p, &bad, &p0));
  scene_free(&s);
}
END_TEST

START_TEST(test_scan) {
  scene s = scene_new(_i);
  /* a ring of 12 boxes 5 m away, and a robot in the middle that scans */
  for (int k = 0; k < 12; k++) {
    double a = k * M_PI / 6;
    add_shape(&s, MORSIM__SHAPE_BOX, 1, 1, 2, pose_at(5 * cos(a), 5 * sin(a), 1, 0, 0, a),
              k % 2 ? &owner_a : &owner_b);
  }
  add_robot(&s, 0, 0, &owner_robot);
  void *ign[] = {&owner_robot};
  morsim__query_filter self = {ign, 1};
  morsim__xform frame = pose_at(0, 0, 0.8, 0, 0, 0.3);
  morsim__ray_hit scan[181 * 3];
  double pitches[3] = {-0.1, 0.0, 0.1};
  int hits = morsim__query_scan(s.q, &frame, -M_PI / 2, M_PI / 180, 181, pitches, 3, 30, &self, scan);
  ck_assert_int_ge(hits, 3);
  /* each ray is what a single cast along it gives */
  int counted = 0;
  for (int l = 0; l < 3; l++)
    for (int k = 0; k < 181; k++) {
      double yaw = -M_PI / 2 + k * M_PI / 180, cp = cos(pitches[l]);
      double local[3] = {cp * cos(yaw), cp * sin(yaw), sin(pitches[l])}, d[3];
      morsim__rotate(frame.R, local, d);
      morsim__ray_hit one;
      int rc = morsim__query_ray(s.q, frame.p, d, 30, &self, &one);
      const morsim__ray_hit *h = &scan[l * 181 + k];
      ck_assert_int_eq(rc, h->hit);
      counted += rc;
      ASSERT_NEAR(h->distance, one.distance, EXACT);
      ck_assert_ptr_eq(h->owner, one.owner);
      /* straight towards box k, its face is at 4.5 m */
      if (l == 1 && fabs(morsim__angle_normalize(yaw + 0.3)) < 1e-12) ASSERT_NEAR(h->distance, 4.5, EXACT);
    }
  ck_assert_int_eq(counted, hits);
  /* the downward layer also hits the ground somewhere between boxes */
  int ground = 0;
  for (int k = 0; k < 181; k++) ground += scan[k].owner == &owner_ground;
  ck_assert_int_gt(ground, 0);
  /* rays with their own origins */
  double origins[6] = {0, 0, 1, 0, 0, 1.5}, dirs[6] = {1, 0, 0, 1, 0, 0};
  morsim__ray_hit two[2];
  ck_assert_int_eq(morsim__query_rays(s.q, 2, origins, 0, dirs, 30, &self, two), 2);
  ASSERT_NEAR(two[0].point[2], 1.0, EXACT);
  ASSERT_NEAR(two[1].point[2], 1.5, EXACT);
  ASSERT_NEAR(two[1].distance, 4.5, EXACT);
  dirs[3] = 0;
  ck_assert_int_eq(morsim__query_rays(s.q, 2, origins, 0, dirs, 30, &self, two), MORSIM_EINVAL);
  scene_free(&s);
}
END_TEST

/* Which way a scan's rays go: yaw about the frame's z from its x, pitch
 * up positive, layers one after another. */
START_TEST(test_scan_geometry) {
  scene s = scene_new(_i);
  morsim__xform frame = pose_at(2, 3, 1, 0, 0, 0.3);
  double pitches[2] = {-0.5, 0.5};
  morsim__ray_hit out[2 * 8];
  ck_assert_int_eq(morsim__query_scan(s.q, &frame, 0, M_PI / 4, 8, pitches, 2, 10, NULL, out), 8);
  double d = 1 / sin(0.5), flat = d * cos(0.5);
  for (int k = 0; k < 8; k++) {
    const morsim__ray_hit *down = &out[k], *up = &out[8 + k];
    ck_assert_int_eq(down->hit, 1);
    ck_assert_ptr_eq(down->owner, &owner_ground);
    ASSERT_NEAR(down->distance, d, EXACT);
    double yaw = 0.3 + k * M_PI / 4;
    ASSERT_VEC(down->point, 2 + flat * cos(yaw), 3 + flat * sin(yaw), 0, EXACT);
    ck_assert_int_eq(up->hit, 0);
    ASSERT_NEAR(up->point[2], 1 + 10 * sin(0.5), EXACT);
  }
  /* 2-D: in the frame's plane */
  morsim__ray_hit flat_scan[3];
  ck_assert_int_eq(morsim__query_scan(s.q, &frame, -0.1, 0.1, 3, NULL, 1, 10, NULL, flat_scan), 0);
  ASSERT_VEC(flat_scan[1].point, 2 + 10 * cos(0.3), 3 + 10 * sin(0.3), 1, EXACT);
  ck_assert_int_eq(morsim__query_scan(s.q, &frame, 0, 0.1, 3, NULL, 2, 10, NULL, flat_scan), MORSIM_EINVAL);
  ck_assert_int_eq(morsim__query_scan(s.q, &frame, NAN, 0.1, 3, NULL, 1, 10, NULL, flat_scan), MORSIM_EINVAL);
  scene_free(&s);
}
END_TEST

START_TEST(test_radius) {
  scene s = scene_new(_i);
  add_shape(&s, MORSIM__SHAPE_BOX, 2, 2, 2, pose_at(3, 0, 1, 0, 0, 0), &owner_a);       /* 2 away */
  add_shape(&s, MORSIM__SHAPE_SPHERE, 1, 0, 0, pose_at(0, 4, 1, 0, 0, 0), &owner_b);    /* 3 */
  add_shape(&s, MORSIM__SHAPE_CYLINDER, 0.5, 1, 0, pose_at(0, -6, 1, 0, 0, 0), &owner_c); /* 5.5 */
  add_shape(&s, MORSIM__SHAPE_BOX, 1, 1, 1, pose_at(0, 0, 5, 0, 0, 0), NULL);           /* no owner */
  add_robot(&s, -3.5, 0, &owner_robot);                                                 /* 3 */
  double p[3] = {0, 0, 1};
  morsim__near near[8];
  int n = morsim__query_radius(s.q, p, 3.5, NULL, near, 8);
  ck_assert_int_eq(n, 4);
  ck_assert_ptr_eq(near[0].owner, &owner_ground);
  ASSERT_NEAR(near[0].distance, 1.0, EXACT);
  ck_assert_ptr_eq(near[1].owner, &owner_a);
  ASSERT_NEAR(near[1].distance, 2.0, EXACT);
  /* the sphere and the robot both 3 m away */
  ck_assert(near[2].owner == &owner_b || near[2].owner == &owner_robot);
  ck_assert(near[3].owner == &owner_b || near[3].owner == &owner_robot);
  ck_assert_ptr_ne(near[2].owner, near[3].owner);
  ASSERT_NEAR(near[2].distance, 3.0, EXACT);
  ASSERT_NEAR(near[3].distance, 3.0, EXACT);
  ck_assert_int_eq(near[2].owner == &owner_robot ? near[2].is_body : near[3].is_body, 1);
  /* a short array: the count, and the nearest that fit */
  ck_assert_int_eq(morsim__query_radius(s.q, p, 3.5, NULL, near, 1), 4);
  ck_assert_ptr_eq(near[0].owner, &owner_ground);
  /* ignoring, a larger radius, inside a shape */
  void *ign[] = {&owner_ground, &owner_robot};
  morsim__query_filter f = {ign, 2};
  n = morsim__query_radius(s.q, p, 5.5, &f, near, 8);
  ck_assert_int_eq(n, 3);
  ck_assert_ptr_eq(near[2].owner, &owner_c);
  ASSERT_NEAR(near[2].distance, 5.5, EXACT);
  double inside[3] = {3.2, 0.1, 1};
  n = morsim__query_radius(s.q, inside, 0, &f, near, 8);
  ck_assert_int_eq(n, 1);
  ck_assert_ptr_eq(near[0].owner, &owner_a);
  ASSERT_NEAR(near[0].distance, 0, 0);
  /* one owner with two shapes is reported once, by the nearer */
  add_shape(&s, MORSIM__SHAPE_SPHERE, 0.5, 0, 0, pose_at(1.5, 0, 1, 0, 0, 0), &owner_a);
  n = morsim__query_radius(s.q, p, 2.5, &f, near, 8);
  ck_assert_int_eq(n, 1);
  ASSERT_NEAR(near[0].distance, 1.0, EXACT);
  ck_assert_int_eq(morsim__query_radius(s.q, p, -1, NULL, near, 8), MORSIM_EINVAL);
  scene_free(&s);
}
END_TEST

START_TEST(test_line_of_sight) {
  scene s = scene_new(_i);
  add_shape(&s, MORSIM__SHAPE_BOX, 2, 2, 2, pose_at(3, 0, 1, 0, 0, 0), &owner_a);
  add_robot(&s, 0, 5, &owner_robot);
  double a[3] = {0, 0, 1}, behind[3] = {6, 0, 1}, face[3] = {2, 0, 1}, side[3] = {0, -6, 1};
  double robot_far[3] = {0, 8, 0.5}, low[3] = {6, 0, -1};
  ck_assert_int_eq(morsim__query_line_of_sight(s.q, a, behind, NULL), 0);
  ck_assert_int_eq(morsim__query_line_of_sight(s.q, behind, a, NULL), 0);
  ck_assert_int_eq(morsim__query_line_of_sight(s.q, a, side, NULL), 1);
  /* a surface exactly at the end point does not block */
  ck_assert_int_eq(morsim__query_line_of_sight(s.q, a, face, NULL), 1);
  /* a robot's body blocks */
  ck_assert_int_eq(morsim__query_line_of_sight(s.q, a, robot_far, NULL), 0);
  /* unless it is ignored, as is the box */
  void *ign[] = {&owner_a, &owner_robot};
  morsim__query_filter f = {ign, 2};
  ck_assert_int_eq(morsim__query_line_of_sight(s.q, a, behind, &f), 1);
  ck_assert_int_eq(morsim__query_line_of_sight(s.q, a, robot_far, &f), 1);
  /* the ground */
  ck_assert_int_eq(morsim__query_line_of_sight(s.q, a, low, &f), 0);
  double out[3] = {0, 0, 1e9};
  ck_assert_int_eq(morsim__query_line_of_sight(s.q, a, out, NULL), MORSIM_EINVAL);
  scene_free(&s);
}
END_TEST

/* Static geometry is solid for bodies: a robot dropped on a box rests on
 * it, one driven into a wall stops at it. */
START_TEST(test_static_is_solid) {
  morsim__physics *p = morsim__physics_new(9.81, 1, 16);
  morsim__static_desc box = {.shape = MORSIM__SHAPE_BOX, .size = {2, 2, 1}, .friction = 0.5};
  morsim__xform at = pose_at(0, 0, 0.5, 0, 0, 0);
  ck_assert_ptr_nonnull(morsim__physics_add_static(p, &box, &at));
  morsim__static_desc wall = {.shape = MORSIM__SHAPE_BOX, .size = {0.2, 4, 2}, .friction = 0.5};
  morsim__xform wall_at = pose_at(5, 10, 1, 0, 0, 0);
  ck_assert_ptr_nonnull(morsim__physics_add_static(p, &wall, &wall_at));
  morsim__body_desc d = {.mass = 10, .size = {1, 1, 1}, .friction = 0.5};
  morsim__xform drop = pose_at(0, 0, 3, 0, 0, 0), start = pose_at(2, 10, 0.5, 0, 0, 0);
  morsim__body *b = morsim__physics_add_body(p, &d, &drop);
  morsim__body *r = morsim__physics_add_body(p, &d, &start);
  double v[3] = {2, 0, 0}, w[3] = {0, 0, 0};
  for (int i = 0; i < 180; i++) {
    morsim__body_drive(r, v, w, 1);
    ck_assert_int_eq(morsim__physics_step(p, 1.0 / 60), 0);
  }
  morsim__xform now;
  morsim__body_get_xform(b, &now);
  ck_assert_msg(fabs(now.p[2] - 1.5) < 0.01, "resting at z = %g, the box top is 1", now.p[2]);
  morsim__body_get_xform(r, &now);
  ck_assert_msg(now.p[0] < 4.5 + 0.01 && now.p[0] > 4.3, "driven into the wall: x = %g", now.p[0]);
  /* and a mesh: a floor of two triangles 1 m above the ground */
  static const double floor_v[] = {-2, -2, 0, 2, -2, 0, 2, 2, 0, -2, 2, 0};
  static const unsigned floor_t[] = {0, 1, 2, 0, 2, 3};
  morsim__static_desc mesh = {.shape = MORSIM__SHAPE_MESH, .friction = 0.5, .vertices = floor_v,
                              .n_vertices = 4, .triangles = floor_t, .n_triangles = 2};
  morsim__xform floor_at = pose_at(0, -10, 1, 0, 0, 0), above = pose_at(0, -10, 3, 0, 0, 0);
  ck_assert_ptr_nonnull(morsim__physics_add_static(p, &mesh, &floor_at));
  morsim__body *m = morsim__physics_add_body(p, &d, &above);
  for (int i = 0; i < 180; i++) ck_assert_int_eq(morsim__physics_step(p, 1.0 / 60), 0);
  morsim__body_get_xform(m, &now);
  ck_assert_msg(fabs(now.p[2] - 1.5) < 0.02, "resting on the mesh at z = %g", now.p[2]);
  morsim__physics_free(p);
}
END_TEST

/* The default is Embree where it is built in; asking for a back-end that
 * is not gives NULL. */
START_TEST(test_backend_choice) {
  morsim__physics *p = morsim__physics_new(9.81, 1, 16);
  morsim__query *q = morsim__query_new(p, MORSIM__QUERY_DEFAULT);
  ck_assert_ptr_nonnull(q);
  ck_assert_int_eq(morsim__query_backend_of(q),
                   morsim__query_have_embree() ? MORSIM__QUERY_EMBREE : MORSIM__QUERY_ODE);
  morsim__query_free(q);
  q = morsim__query_new(p, MORSIM__QUERY_EMBREE);
  ck_assert_int_eq(q != NULL, morsim__query_have_embree());
  morsim__query_free(q);
  ck_assert_ptr_null(morsim__query_new(p, (morsim__query_backend)7));
  ck_assert_ptr_null(morsim__query_new(NULL, MORSIM__QUERY_ODE));
  morsim__query_free(NULL);
  morsim__physics_free(p);
}
END_TEST

/* Queries copy the scene again only when something may have moved: not
 * while every body sleeps. */
START_TEST(test_moves_counter) {
  morsim__physics *p = morsim__physics_new(9.81, 1, 16);
  morsim__body_desc d = {.mass = 10, .size = {1, 1, 1}, .friction = 0.5};
  morsim__xform at = pose_at(0, 0, 0.5, 0, 0, 0);
  morsim__body *b = morsim__physics_add_body(p, &d, &at);
  unsigned long m0 = morsim__physics_moves(p);
  morsim__physics_step(p, 1.0 / 60);
  ck_assert_uint_gt(morsim__physics_moves(p), m0);
  for (int i = 0; i < 600 && morsim__body_awake(b); i++) morsim__physics_step(p, 1.0 / 60);
  ck_assert_int_eq(morsim__body_awake(b), 0);
  unsigned long m1 = morsim__physics_moves(p), s1 = morsim__physics_static_changes(p);
  morsim__physics_step(p, 1.0 / 60);
  ck_assert_uint_eq(morsim__physics_moves(p), m1);
  morsim__xform there = pose_at(3, 0, 0.5, 0, 0, 0);
  ck_assert_int_eq(morsim__body_set_xform(b, &there), 0);
  ck_assert_uint_gt(morsim__physics_moves(p), m1);
  ck_assert_uint_eq(morsim__physics_static_changes(p), s1);
  morsim__static_desc box = {.shape = MORSIM__SHAPE_BOX, .size = {1, 1, 1}};
  ck_assert_ptr_nonnull(morsim__physics_add_static(p, &box, &at));
  ck_assert_uint_gt(morsim__physics_static_changes(p), s1);
  morsim__physics_free(p);
}
END_TEST

/* A random scene of boxes (fixed seed) and rays in every direction: the
 * two back-ends find the same nearest hit. */
static double urand(unsigned long *s) {
  *s = *s * 6364136223846793005UL + 1442695040888963407UL;
  return (double)(*s >> 11) / 9007199254740992.0;
}

START_TEST(test_backends_agree) {
  morsim__physics *p = morsim__physics_new(9.81, 1, 200);
  static char owners[150];
  unsigned long seed = 12345;
  for (int i = 0; i < 100; i++) {
    morsim__static_desc d = {.shape = MORSIM__SHAPE_BOX,
                             .size = {0.2 + 2 * urand(&seed), 0.2 + 2 * urand(&seed), 0.2 + 2 * urand(&seed)},
                             .owner = &owners[i]};
    morsim__xform at = pose_at(40 * urand(&seed) - 20, 40 * urand(&seed) - 20, 3 * urand(&seed),
                               urand(&seed) * 6, urand(&seed) * 6, urand(&seed) * 6);
    ck_assert_ptr_nonnull(morsim__physics_add_static(p, &d, &at));
  }
  /* and 20 small meshes of 6 random triangles each */
  for (int i = 0; i < 20; i++) {
    double v[18 * 3];
    unsigned t[18];
    for (int k = 0; k < 18 * 3; k++) v[k] = 3 * urand(&seed) - 1.5;
    for (int k = 0; k < 18; k++) t[k] = (unsigned)k;
    morsim__static_desc d = {.shape = MORSIM__SHAPE_MESH, .vertices = v, .n_vertices = 18,
                             .triangles = t, .n_triangles = 6, .owner = &owners[110 + i]};
    morsim__xform at = pose_at(40 * urand(&seed) - 20, 40 * urand(&seed) - 20, 1.5, 0, 0, urand(&seed) * 6);
    ck_assert_ptr_nonnull(morsim__physics_add_static(p, &d, &at));
  }
  for (int i = 0; i < 10; i++) {
    morsim__body_desc d = {.mass = 10, .size = {1, 0.6, 0.5}, .friction = 0.5};
    morsim__xform at = pose_at(40 * urand(&seed) - 20, 40 * urand(&seed) - 20, 0.25, 0, 0, urand(&seed) * 6);
    morsim__body *b = morsim__physics_add_body(p, &d, &at);
    morsim__body_set_owner(b, &owners[100 + i]);
  }
  morsim__query *ode = morsim__query_new(p, MORSIM__QUERY_ODE);
  morsim__query *emb = morsim__query_new(p, MORSIM__QUERY_EMBREE);
  ck_assert_ptr_nonnull(ode);
  ck_assert_ptr_nonnull(emb);
  enum { N = 2000 };
  static double org[3 * N], dir[3 * N];
  static morsim__ray_hit a[N], b[N];
  for (int i = 0; i < N; i++) {
    for (int k = 0; k < 3; k++) {
      org[3 * i + k] = k == 2 ? 0.1 + 3 * urand(&seed) : 40 * urand(&seed) - 20;
      dir[3 * i + k] = 2 * urand(&seed) - 1;
    }
  }
  int hits_ode = morsim__query_rays(ode, N, org, 0, dir, 50, NULL, a);
  int hits_emb = morsim__query_rays(emb, N, org, 0, dir, 50, NULL, b);
  ck_assert_int_eq(hits_ode, hits_emb);
  ck_assert_int_gt(hits_ode, N / 2);
  int bodies = 0, meshes = 0;
  for (int i = 0; i < N; i++) {
    ck_assert_int_eq(a[i].hit, b[i].hit);
    ck_assert_msg(fabs(a[i].distance - b[i].distance) < EXACT, "ray %d: ode %.15g embree %.15g", i,
                  a[i].distance, b[i].distance);
    ck_assert_msg(a[i].owner == b[i].owner, "ray %d: different owners at %.15g (%.17g): %d %d", i, a[i].distance, b[i].distance, (int)((char *)a[i].owner - owners), (int)((char *)b[i].owner - owners));
    ASSERT_VEC(a[i].normal, b[i].normal[0], b[i].normal[1], b[i].normal[2], 1e-6);
    bodies += a[i].is_body;
    meshes += a[i].owner >= (void *)&owners[110];
  }
  /* single rays, through rtcIntersect1 */
  for (int i = 0; i < 200; i++) {
    morsim__ray_hit h;
    morsim__query_ray(emb, org + 3 * i, dir + 3 * i, 50, NULL, &h);
    ck_assert_int_eq(h.hit, a[i].hit);
    ASSERT_NEAR(h.distance, a[i].distance, EXACT);
    ck_assert_ptr_eq(h.owner, a[i].owner);
    ck_assert_int_eq(morsim__query_line_of_sight(emb, org + 3 * i, a[i].point, NULL),
                     morsim__query_line_of_sight(ode, org + 3 * i, a[i].point, NULL));
  }
  ck_assert_int_gt(bodies, 0);
  ck_assert_int_gt(meshes, 0);
  morsim__query_free(ode);
  morsim__query_free(emb);
  morsim__physics_free(p);
}
END_TEST

static Suite *query_suite(void) {
  Suite *s = suite_create("query");
  n_backends = 0;
  backends[n_backends++] = MORSIM__QUERY_ODE;
  if (morsim__query_have_embree()) backends[n_backends++] = MORSIM__QUERY_EMBREE;
  TCase *tc = tcase_create("rays");
  tcase_add_loop_test(tc, test_box, 0, n_backends);
  tcase_add_loop_test(tc, test_rotated_box, 0, n_backends);
  tcase_add_loop_test(tc, test_sphere, 0, n_backends);
  tcase_add_loop_test(tc, test_cylinder, 0, n_backends);
  tcase_add_loop_test(tc, test_planes, 0, n_backends);
  tcase_add_loop_test(tc, test_mesh, 0, n_backends);
  tcase_add_loop_test(tc, test_miss_and_range, 0, n_backends);
  tcase_add_loop_test(tc, test_nearest_of_several, 0, n_backends);
  tcase_add_loop_test(tc, test_robot_bodies, 0, n_backends);
  tcase_add_loop_test(tc, test_static_changes, 0, n_backends);
  tcase_add_loop_test(tc, test_scan, 0, n_backends);
  tcase_add_loop_test(tc, test_scan_geometry, 0, n_backends);
  tcase_add_loop_test(tc, test_radius, 0, n_backends);
  tcase_add_loop_test(tc, test_line_of_sight, 0, n_backends);
  tcase_add_test(tc, test_static_is_solid);
  tcase_add_test(tc, test_moves_counter);
  tcase_add_test(tc, test_backend_choice);
  /* Only where there are two back-ends to compare. */
  if (n_backends == 2) tcase_add_test(tc, test_backends_agree);
  tcase_set_timeout(tc, 60);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(query_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
