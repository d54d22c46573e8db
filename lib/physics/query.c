#include "physics/query.h"

#include "physics/kinematic.h"

#include <float.h>
#include <math.h>
#include <ode/ode.h>
#include <stdlib.h>
#include <string.h>

#include "morsim/morsim.h"

#ifdef MORSIM_HAVE_EMBREE
#include <embree3/rtcore.h>
#endif

/* Longest ray: corner to corner of the world. */
#define MAX_RANGE (4.0 * MORSIM__WORLD_LIMIT)
/* A surface this close to a line of sight's end point does not block it. */
#define LOS_EPS 1e-9

/* One shape in world coordinates, as both back-ends intersect it. */
typedef struct prim {
  int shape;       /* morsim__shape */
  double c[3];     /* centre (plane: unused) */
  double R[9];     /* row-major; columns are the local axes */
  double half[3];  /* box: half extents; sphere: [0] radius; cylinder: [0] radius, [1] half length */
  double plane[4]; /* n . x = d */
  double tri[9];   /* a mesh's triangle: its vertices in world coordinates */
  /* ... its edges v1 - v0 and v2 - v0 and its unit normal, computed once
   * when the prim is made (a scan tests a wall's triangles hundreds of
   * times). */
  double e1[3], e2[3], tn[3];
  void *owner;
  int is_body;
} prim;

struct morsim__query {
  morsim__physics *phys;
  morsim__query_backend backend;
  dGeomID ray;    /* ODE: one ray geom, moved for every cast */
  dGeomID sphere; /* radius queries' broad phase */
#ifdef MORSIM_HAVE_EMBREE
  RTCDevice device;
  RTCScene scene;
  RTCGeometry geom_static, geom_bodies;
  prim *statics, *bodies, *planes;
  int n_statics, n_bodies, n_planes;
  int cap_statics, cap_bodies, cap_planes;
  unsigned long seen_moves, seen_static;
  int synced;
#endif
};

/* ---------------------------------------------------------------- shapes */

static double dot3(const double a[3], const double b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void rot_inv(const double R[9], const double v[3], double out[3]) {
  for (int i = 0; i < 3; i++) out[i] = R[i] * v[0] + R[3 + i] * v[1] + R[6 + i] * v[2];
}

static void rot(const double R[9], const double v[3], double out[3]) {
  for (int i = 0; i < 3; i++) out[i] = R[i * 3] * v[0] + R[i * 3 + 1] * v[1] + R[i * 3 + 2] * v[2];
}

/* Triangle `i` of a mesh geom, as it is now. */
static void prim_from_triangle(dGeomID g, int i, prim *out) {
  memset(out, 0, sizeof *out);
  out->owner = morsim__physics_geom_owner(g, &out->is_body);
  out->shape = MORSIM__SHAPE_MESH;
  dVector3 v[3];
  dGeomTriMeshGetTriangle(g, i, &v[0], &v[1], &v[2]);
  for (int k = 0; k < 3; k++)
    for (int j = 0; j < 3; j++) out->tri[3 * k + j] = v[k][j];
  for (int j = 0; j < 3; j++) {
    out->e1[j] = out->tri[3 + j] - out->tri[j];
    out->e2[j] = out->tri[6 + j] - out->tri[j];
  }
  out->tn[0] = out->e1[1] * out->e2[2] - out->e1[2] * out->e2[1];
  out->tn[1] = out->e1[2] * out->e2[0] - out->e1[0] * out->e2[2];
  out->tn[2] = out->e1[0] * out->e2[1] - out->e1[1] * out->e2[0];
  double l = sqrt(out->tn[0] * out->tn[0] + out->tn[1] * out->tn[1] + out->tn[2] * out->tn[2]);
  for (int j = 0; j < 3; j++) out->tn[j] = l > 0 ? out->tn[j] / l : 0.0;
}

static void sub3(const double a[3], const double b[3], double out[3]) {
  for (int i = 0; i < 3; i++) out[i] = a[i] - b[i];
}

/* The geom's shape as it is now; 0 for a class queries do not know and
 * for meshes (one prim per triangle: prim_from_triangle). */
static int prim_from_geom(dGeomID g, prim *out) {
  memset(out, 0, sizeof *out);
  out->owner = morsim__physics_geom_owner(g, &out->is_body);
  int cls = dGeomGetClass(g);
  if (cls == dPlaneClass) {
    dVector4 q;
    dGeomPlaneGetParams(g, q);
    out->shape = MORSIM__SHAPE_PLANE;
    for (int i = 0; i < 4; i++) out->plane[i] = q[i];
    return 1;
  }
  const dReal *pos = dGeomGetPosition(g), *R = dGeomGetRotation(g);
  for (int i = 0; i < 3; i++) {
    out->c[i] = pos[i];
    for (int j = 0; j < 3; j++) out->R[i * 3 + j] = R[i * 4 + j];
  }
  if (cls == dBoxClass) {
    dVector3 len;
    dGeomBoxGetLengths(g, len);
    out->shape = MORSIM__SHAPE_BOX;
    for (int i = 0; i < 3; i++) out->half[i] = 0.5 * len[i];
  } else if (cls == dSphereClass) {
    out->shape = MORSIM__SHAPE_SPHERE;
    out->half[0] = dGeomSphereGetRadius(g);
  } else if (cls == dCylinderClass) {
    dReal r, l;
    dGeomCylinderGetParams(g, &r, &l);
    out->shape = MORSIM__SHAPE_CYLINDER;
    out->half[0] = r;
    out->half[1] = 0.5 * l;
  } else {
    return 0;
  }
  return 1;
}

static void cross3(const double a[3], const double b[3], double out[3]) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}

/* One slab of an interval test: the ray's parameters between -h and h
 * along one local axis. Returns 0 when it misses the slab. */
static int slab(double o, double d, double h, double *t0, double *t1) {
  if (d == 0) {
    if (o < -h || o > h) return 0;
    *t0 = -INFINITY;
    *t1 = INFINITY;
    return 1;
  }
  double a = (-h - o) / d, b = (h - o) / d;
  *t0 = a < b ? a : b;
  *t1 = a < b ? b : a;
  return 1;
}

/* Where the ray (o, unit d) first meets the prim's surface at t in
 * [0, tmax]: ODE's convention (from inside a solid, where it leaves;
 * normal facing the ray). Returns 1 with *t and the world normal. */
static int ray_prim(const prim *s, const double o[3], const double d[3], double tmax, double *t,
                    double n[3]) {
  if (s->shape == MORSIM__SHAPE_MESH) {
    /* Moller-Trumbore, both sides. */
    const double *v0 = s->tri, *e1 = s->e1, *e2 = s->e2;
    double pv[3], tv[3], qv[3];
    cross3(d, e2, pv);
    double det = dot3(e1, pv);
    if (det == 0) return 0;
    sub3(o, v0, tv);
    double bu = dot3(tv, pv) / det;
    if (bu < 0 || bu > 1) return 0;
    cross3(tv, e1, qv);
    double bv = dot3(d, qv) / det;
    if (bv < 0 || bu + bv > 1) return 0;
    double th = dot3(e2, qv) / det;
    if (!(th >= 0 && th <= tmax)) return 0;
    double sg = dot3(s->tn, d) > 0 ? -1.0 : 1.0;
    *t = th;
    for (int i = 0; i < 3; i++) n[i] = sg * s->tn[i];
    return 1;
  }
  if (s->shape == MORSIM__SHAPE_PLANE) {
    double dn = dot3(s->plane, d);
    if (dn == 0) return 0;
    double th = (s->plane[3] - dot3(s->plane, o)) / dn;
    if (!(th >= 0 && th <= tmax)) return 0;
    *t = th;
    double sg = dn < 0 ? 1.0 : -1.0;
    for (int i = 0; i < 3; i++) n[i] = sg * s->plane[i];
    return 1;
  }
  double rel[3] = {o[0] - s->c[0], o[1] - s->c[1], o[2] - s->c[2]}, lo[3], ld[3], ln[3] = {0, 0, 0};
  rot_inv(s->R, rel, lo);
  rot_inv(s->R, d, ld);
  if (s->shape == MORSIM__SHAPE_SPHERE) {
    double r = s->half[0];
    double b = dot3(lo, ld), c = dot3(lo, lo) - r * r, disc = b * b - c;
    if (disc < 0) return 0;
    double sq = sqrt(disc), t0 = -b - sq, t1 = -b + sq, th, sg;
    if (t0 >= 0) {
      th = t0;
      sg = 1.0;
    } else if (t1 >= 0) {
      th = t1;
      sg = -1.0;
    } else {
      return 0;
    }
    if (th > tmax) return 0;
    *t = th;
    for (int i = 0; i < 3; i++) ln[i] = sg * (lo[i] + th * ld[i]) / r;
    rot(s->R, ln, n);
    return 1;
  }
  /* Box and cylinder: the interval where the ray is inside the solid, and
   * which surface bounds it at each end. */
  double tn = -INFINITY, tf = INFINITY;
  int near_axis = -1, far_axis = -1; /* 0..2 a box face or cylinder cap (2), 3 the side */
  int axes = s->shape == MORSIM__SHAPE_BOX ? 3 : 1;
  for (int k = 0; k < axes; k++) {
    int ax = s->shape == MORSIM__SHAPE_BOX ? k : 2;
    double h = s->shape == MORSIM__SHAPE_BOX ? s->half[k] : s->half[1], a, b;
    if (!slab(lo[ax], ld[ax], h, &a, &b)) return 0;
    if (a > tn) {
      tn = a;
      near_axis = ax;
    }
    if (b < tf) {
      tf = b;
      far_axis = ax;
    }
  }
  if (s->shape == MORSIM__SHAPE_CYLINDER) {
    double r = s->half[0];
    double a = ld[0] * ld[0] + ld[1] * ld[1];
    double b = lo[0] * ld[0] + lo[1] * ld[1], c = lo[0] * lo[0] + lo[1] * lo[1] - r * r;
    if (a == 0) {
      if (c > 0) return 0;
    } else {
      double disc = b * b - a * c;
      if (disc < 0) return 0;
      double sq = sqrt(disc), r0 = (-b - sq) / a, r1 = (-b + sq) / a;
      if (r0 > tn) {
        tn = r0;
        near_axis = 3;
      }
      if (r1 < tf) {
        tf = r1;
        far_axis = 3;
      }
    }
  }
  if (tn > tf || tf < 0) return 0;
  double th;
  int ax, outward;
  if (tn >= 0) {
    th = tn;
    ax = near_axis;
    outward = 1;
  } else {
    th = tf;
    ax = far_axis;
    outward = 0;
  }
  if (th > tmax || ax < 0) return 0;
  *t = th;
  if (ax == 3) {
    double px = lo[0] + th * ld[0], py = lo[1] + th * ld[1], l = sqrt(px * px + py * py);
    double sg = outward ? 1.0 : -1.0;
    ln[0] = l > 0 ? sg * px / l : 0;
    ln[1] = l > 0 ? sg * py / l : 0;
  } else {
    /* Entering through a face the normal opposes the ray; leaving one, it
     * is the face's inward normal: either way -sign(d). */
    ln[ax] = ld[ax] < 0 ? 1.0 : -1.0;
  }
  rot(s->R, ln, n);
  return 1;
}

/* The distance from `p` to a triangle (Ericson, Real-Time Collision
 * Detection 5.1.5: the closest point by Voronoi regions). */
static double point_triangle(const double *tri, const double p[3]) {
  const double *a = tri, *b = tri + 3, *c = tri + 6;
  double ab[3], ac[3], ap[3], bp[3], cp[3], q[3];
  sub3(b, a, ab);
  sub3(c, a, ac);
  sub3(p, a, ap);
  double d1 = dot3(ab, ap), d2 = dot3(ac, ap);
  if (d1 <= 0 && d2 <= 0) {
    memcpy(q, a, sizeof q);
  } else {
    sub3(p, b, bp);
    double d3 = dot3(ab, bp), d4 = dot3(ac, bp);
    sub3(p, c, cp);
    double d5 = dot3(ab, cp), d6 = dot3(ac, cp);
    double vc = d1 * d4 - d3 * d2, vb = d5 * d2 - d1 * d6, va = d3 * d6 - d5 * d4;
    if (d3 >= 0 && d4 <= d3) {
      memcpy(q, b, sizeof q);
    } else if (d6 >= 0 && d5 <= d6) {
      memcpy(q, c, sizeof q);
    } else if (vc <= 0 && d1 >= 0 && d3 <= 0) {
      double v = d1 / (d1 - d3);
      for (int i = 0; i < 3; i++) q[i] = a[i] + v * ab[i];
    } else if (vb <= 0 && d2 >= 0 && d6 <= 0) {
      double w = d2 / (d2 - d6);
      for (int i = 0; i < 3; i++) q[i] = a[i] + w * ac[i];
    } else if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
      double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
      for (int i = 0; i < 3; i++) q[i] = b[i] + w * (c[i] - b[i]);
    } else {
      double den = 1.0 / (va + vb + vc), v = vb * den, w = vc * den;
      for (int i = 0; i < 3; i++) q[i] = a[i] + ab[i] * v + ac[i] * w;
    }
  }
  double dq[3];
  sub3(p, q, dq);
  return sqrt(dot3(dq, dq));
}

/* The distance from `p` to the prim (0 inside a solid). */
static double point_prim(const prim *s, const double p[3]) {
  if (s->shape == MORSIM__SHAPE_MESH) return point_triangle(s->tri, p);
  if (s->shape == MORSIM__SHAPE_PLANE) return fabs(dot3(s->plane, p) - s->plane[3]);
  double rel[3] = {p[0] - s->c[0], p[1] - s->c[1], p[2] - s->c[2]}, l[3];
  rot_inv(s->R, rel, l);
  if (s->shape == MORSIM__SHAPE_SPHERE) {
    double d = sqrt(dot3(l, l)) - s->half[0];
    return d > 0 ? d : 0;
  }
  if (s->shape == MORSIM__SHAPE_BOX) {
    double sum = 0;
    for (int i = 0; i < 3; i++) {
      double e = fabs(l[i]) - s->half[i];
      if (e > 0) sum += e * e;
    }
    return sqrt(sum);
  }
  double er = sqrt(l[0] * l[0] + l[1] * l[1]) - s->half[0], ez = fabs(l[2]) - s->half[1];
  if (er < 0) er = 0;
  if (ez < 0) ez = 0;
  return sqrt(er * er + ez * ez);
}

/* Two shapes hit at the same distance (a robot's box standing on the
 * ground): a body is in front of static geometry, anything in front of a
 * plane, so that the answer does not depend on the order shapes are
 * visited in. */
static int rank(int is_body, int is_plane) { return is_body ? 2 : is_plane ? 0 : 1; }

static int nearer(double t, int r, int found, double best, int best_rank) {
  return !found || t < best || (t == best && r > best_rank);
}

static int ignored(const morsim__query_filter *f, const void *owner) {
  if (!f || !owner) return 0;
  for (int i = 0; i < f->n_ignore; i++)
    if (f->ignore[i] == owner) return 1;
  return 0;
}

/* The direction of one ray, made unit (the origin and range are checked
 * by ray_args_ok, once for the rays of a scan that share them). */
static int ray_dir_ok(const double d[3], double u[3]) {
  if (!d) return 0;
  double l = sqrt(dot3(d, d));
  if (!(l > 0) || !isfinite(l)) return 0;
  for (int i = 0; i < 3; i++) u[i] = d[i] / l;
  return 1;
}

static int ray_origin_ok(const double o[3], double max_range) {
  return o && morsim__physics_in_world(o) && max_range > 0 && max_range <= MAX_RANGE;
}

static int ray_args_ok(const double o[3], const double d[3], double max_range, double u[3]) {
  return ray_origin_ok(o, max_range) && ray_dir_ok(d, u);
}

static void miss(const double o[3], const double u[3], double max_range, morsim__ray_hit *h) {
  memset(h, 0, sizeof *h);
  h->distance = max_range;
  for (int i = 0; i < 3; i++) h->point[i] = o[i] + max_range * u[i];
}

static void fill_hit(const double o[3], const double u[3], double t, const double n[3],
                     const prim *s, morsim__ray_hit *h) {
  h->hit = 1;
  h->distance = t;
  for (int i = 0; i < 3; i++) {
    h->point[i] = o[i] + t * u[i];
    h->normal[i] = n[i];
  }
  h->owner = s->owner;
  h->is_body = s->is_body;
}

/* ------------------------------------------------------------ ODE back-end */

typedef struct ode_cast {
  const double *o, *u;
  double best;
  prim hit;
  double n[3];
  int found, rank;
  const morsim__query_filter *filter;
} ode_cast;

static void ode_ray_cb(void *data, dGeomID ray, dGeomID g) {
  ode_cast *c = data;
  if (dGeomGetClass(g) == dRayClass) { /* dSpaceCollide2 may hand them either way */
    dGeomID t = ray;
    ray = g;
    g = t;
  }
  int is_body;
  void *owner = morsim__physics_geom_owner(g, &is_body);
  if (ignored(c->filter, owner)) return;
  if (dGeomGetClass(g) == dTriMeshClass) {
    /* ODE's mesh collider sees front faces only, in single precision:
     * meshes are tested here, exactly and from both sides, as Embree's
     * back-end does. */
    int nt = dGeomTriMeshGetTriangleCount(g);
    for (int k = 0; k < nt; k++) {
      prim tri;
      double t, n[3];
      prim_from_triangle(g, k, &tri);
      if (!ray_prim(&tri, c->o, c->u, c->best, &t, n) || !nearer(t, 1, c->found, c->best, c->rank))
        continue;
      c->found = 1;
      c->rank = 1;
      c->best = t;
      c->hit.owner = owner;
      c->hit.is_body = is_body;
      memcpy(c->n, n, sizeof n);
    }
    return;
  }
  dContactGeom cg;
  if (dCollide(ray, g, 1, &cg, sizeof cg) < 1) return;
  int r = rank(is_body, dGeomGetClass(g) == dPlaneClass);
  if (!nearer(cg.depth, r, c->found, c->best, c->rank)) return;
  c->found = 1;
  c->rank = r;
  c->best = cg.depth;
  c->hit.owner = owner;
  c->hit.is_body = is_body;
  /* ODE's normal points out of the surface towards the ray's side. */
  for (int i = 0; i < 3; i++) c->n[i] = cg.normal[i];
}

static int ode_ray(morsim__query *q, const double o[3], const double u[3], double max_range,
                   const morsim__query_filter *f, morsim__ray_hit *out) {
  dGeomRaySet(q->ray, o[0], o[1], o[2], u[0], u[1], u[2]);
  dGeomRaySetLength(q->ray, max_range);
  ode_cast c = {.o = o, .u = u, .best = max_range, .filter = f};
  dSpaceCollide2(q->ray, (dGeomID)morsim__physics_space(q->phys), &c, ode_ray_cb);
  dSpaceID kin = (dSpaceID)morsim__physics_kin_space(q->phys); /* kinematic bodies */
  if (kin) dSpaceCollide2(q->ray, (dGeomID)kin, &c, ode_ray_cb);
  if (!c.found) {
    miss(o, u, max_range, out);
    return 0;
  }
  double l = sqrt(dot3(c.n, c.n));
  if (l > 0)
    for (int i = 0; i < 3; i++) c.n[i] /= l;
  /* Facing the ray, whichever way ODE's collider had it. */
  if (dot3(c.n, u) > 0)
    for (int i = 0; i < 3; i++) c.n[i] = -c.n[i];
  fill_hit(o, u, c.best, c.n, &c.hit, out);
  return 1;
}

/* --------------------------------------------------------- Embree back-end */

#ifdef MORSIM_HAVE_EMBREE

#define GEOM_STATIC 0u
#define GEOM_BODIES 1u

/* The intersect context: Embree's own first, then the rays in double
 * precision (Embree traverses in float; each candidate shape is then
 * intersected exactly, here, so both back-ends agree to rounding). */
typedef struct emb_ctx {
  struct RTCIntersectContext rtc;
  morsim__query *q;
  const double *org; /* 3 per ray, or 3 in all when shared */
  int shared_org;
  const double *dir; /* unit, 3 per ray */
  double max_range;
  const morsim__query_filter *filter;
  double *best_t;
  const prim **best_prim;
  double (*best_n)[3];
  int occlusion; /* line of sight: any hit before max_range - LOS_EPS */
} emb_ctx;

static float up(double v) { return nextafterf((float)v, INFINITY); }
static float down(double v) { return nextafterf((float)v, -INFINITY); }

static void prim_bounds(const prim *s, double lo[3], double hi[3]) {
  if (s->shape == MORSIM__SHAPE_MESH) {
    for (int i = 0; i < 3; i++) {
      lo[i] = fmin(s->tri[i], fmin(s->tri[3 + i], s->tri[6 + i]));
      hi[i] = fmax(s->tri[i], fmax(s->tri[3 + i], s->tri[6 + i]));
      double pad = 1e-5 * (1.0 + fabs(lo[i]) + (hi[i] - lo[i]));
      lo[i] -= pad;
      hi[i] += pad;
    }
    return;
  }
  for (int i = 0; i < 3; i++) {
    double e;
    if (s->shape == MORSIM__SHAPE_BOX)
      e = fabs(s->R[i * 3]) * s->half[0] + fabs(s->R[i * 3 + 1]) * s->half[1] +
          fabs(s->R[i * 3 + 2]) * s->half[2];
    else if (s->shape == MORSIM__SHAPE_SPHERE)
      e = s->half[0];
    else /* cylinder: the disc's extent plus the axis' */
      e = s->half[0] * sqrt(fmax(0.0, 1.0 - s->R[i * 3 + 2] * s->R[i * 3 + 2])) +
          fabs(s->R[i * 3 + 2]) * s->half[1];
    /* Padded: Embree's float ray may pass a little beside the exact one. */
    double pad = 1e-5 * (1.0 + fabs(s->c[i]) + e);
    lo[i] = s->c[i] - e - pad;
    hi[i] = s->c[i] + e + pad;
  }
}

static void emb_bounds(const struct RTCBoundsFunctionArguments *a) {
  const prim *s = (const prim *)a->geometryUserPtr + a->primID;
  double lo[3], hi[3];
  prim_bounds(s, lo, hi);
  a->bounds_o->lower_x = down(lo[0]);
  a->bounds_o->lower_y = down(lo[1]);
  a->bounds_o->lower_z = down(lo[2]);
  a->bounds_o->upper_x = up(hi[0]);
  a->bounds_o->upper_y = up(hi[1]);
  a->bounds_o->upper_z = up(hi[2]);
}

/* Ray packets of runtime size N, Embree's SOA layout (rtcore_ray.h's
 * accessors are C++ only). */
#define RAYN_F(ray, N, field, i) (((float *)(ray))[(field) * (N) + (i)])
#define RAYN_U(ray, N, field, i) (((unsigned *)(ray))[(field) * (N) + (i)])
#define RAY_TFAR 8
#define RAY_ID 10
#define HIT_PRIM 5
#define HIT_GEOM 6

/* Exact test of ray `i` of a packet against one prim; returns 1 and
 * updates the ray's best hit when it is nearer. */
static int emb_test(emb_ctx *c, const prim *s, unsigned id) {
  if (ignored(c->filter, s->owner)) return 0;
  const double *o = c->org + (c->shared_org ? 0 : 3 * (size_t)id), *u = c->dir + 3 * (size_t)id;
  double t, n[3];
  double tmax = c->occlusion ? c->max_range - LOS_EPS : c->best_t[id];
  if (!ray_prim(s, o, u, tmax, &t, n)) return 0;
  if (c->occlusion) return t < tmax;
  const prim *b = c->best_prim[id];
  if (b && !nearer(t, rank(s->is_body, s->shape == MORSIM__SHAPE_PLANE), 1, c->best_t[id],
                   rank(b->is_body, b->shape == MORSIM__SHAPE_PLANE)))
    return 0;
  c->best_t[id] = t;
  c->best_prim[id] = s;
  memcpy(c->best_n[id], n, sizeof n);
  return 1;
}

static void emb_intersect(const struct RTCIntersectFunctionNArguments *a) {
  emb_ctx *c = (emb_ctx *)a->context;
  const prim *s = (const prim *)a->geometryUserPtr + a->primID;
  float *ray = (float *)a->rayhit; /* the rays first, then the hits */
  float *hit = (float *)a->rayhit + 12 * a->N;
  for (unsigned i = 0; i < a->N; i++) {
    if (a->valid[i] != -1) continue;
    unsigned id = RAYN_U(ray, a->N, RAY_ID, i);
    if (!emb_test(c, s, id)) continue;
    /* Rounded up: a shape nearer by less than float's resolution is still
     * looked at, and the exact comparison decides. */
    RAYN_F(ray, a->N, RAY_TFAR, i) = up(c->best_t[id]);
    RAYN_U(hit, a->N, HIT_PRIM, i) = a->primID;
    RAYN_U(hit, a->N, HIT_GEOM, i) = a->geomID;
  }
}

static void emb_occluded(const struct RTCOccludedFunctionNArguments *a) {
  emb_ctx *c = (emb_ctx *)a->context;
  const prim *s = (const prim *)a->geometryUserPtr + a->primID;
  for (unsigned i = 0; i < a->N; i++) {
    if (a->valid[i] != -1) continue;
    unsigned id = RAYN_U(a->ray, a->N, RAY_ID, i);
    if (emb_test(c, s, id)) RAYN_F(a->ray, a->N, RAY_TFAR, i) = -INFINITY;
  }
}

static RTCGeometry emb_user_geometry(morsim__query *q, enum RTCBuildQuality quality) {
  RTCGeometry g = rtcNewGeometry(q->device, RTC_GEOMETRY_TYPE_USER);
  if (!g) return NULL;
  rtcSetGeometryBuildQuality(g, quality);
  rtcSetGeometryUserPrimitiveCount(g, 0);
  rtcSetGeometryBoundsFunction(g, emb_bounds, NULL);
  rtcSetGeometryIntersectFunction(g, emb_intersect);
  rtcSetGeometryOccludedFunction(g, emb_occluded);
  return g;
}

static int emb_open(morsim__query *q) {
  /* One thread: builds stay on the world's thread, as ODE's work does
   * (and started at once: a build then costs half as much). */
  q->device = rtcNewDevice("threads=1,start_threads=1,set_affinity=0");
  if (!q->device) return -1;
  q->scene = rtcNewScene(q->device);
  if (!q->scene) return -1;
  rtcSetSceneFlags(q->scene, RTC_SCENE_FLAG_DYNAMIC);
  /* MEDIUM, not LOW: LOW's builder costs twice as much on trees this
   * small (100 moving robots: 150 us a sync against 75) and its trees
   * are slower to cast into. */
  rtcSetSceneBuildQuality(q->scene, RTC_BUILD_QUALITY_MEDIUM);
  q->geom_static = emb_user_geometry(q, RTC_BUILD_QUALITY_HIGH);
  /* Bodies move every tick: their tree is rebuilt at each sync. A refit
   * is no cheaper here (Embree's cost on a tree of 100 is mostly fixed)
   * and its trees made the scans 1.2-2.5 times slower. */
  q->geom_bodies = emb_user_geometry(q, RTC_BUILD_QUALITY_MEDIUM);
  if (!q->geom_static || !q->geom_bodies) return -1;
  rtcAttachGeometryByID(q->scene, q->geom_static, GEOM_STATIC);
  rtcAttachGeometryByID(q->scene, q->geom_bodies, GEOM_BODIES);
  return 0;
}

static void emb_release(morsim__query *q) {
  if (q->geom_static) rtcReleaseGeometry(q->geom_static);
  if (q->geom_bodies) rtcReleaseGeometry(q->geom_bodies);
  if (q->scene) rtcReleaseScene(q->scene);
  if (q->device) rtcReleaseDevice(q->device);
  q->geom_static = q->geom_bodies = NULL;
  q->scene = NULL;
  q->device = NULL;
  q->synced = 0;
}

static void emb_close(morsim__query *q) {
  emb_release(q);
  free(q->statics);
  free(q->bodies);
  free(q->planes);
}

static int push(prim **arr, int *n, int *cap, const prim *s) {
  if (*n == *cap) {
    int nc = *cap ? 2 * *cap : 16;
    prim *na = realloc(*arr, (size_t)nc * sizeof *na);
    if (!na) return -1;
    *arr = na;
    *cap = nc;
  }
  (*arr)[(*n)++] = *s;
  return 0;
}

/* Copies the scene's shapes (bodies always, static geometry when it
 * changed) and rebuilds what changed. */
static int emb_sync(morsim__query *q) {
  /* The device is made by the first query (0.1-2 ms): a world whose
   * components never cast a ray never pays for it. */
  if (!q->device && emb_open(q) != 0) {
    emb_release(q);
    return MORSIM_ENOMEM;
  }
  unsigned long moves = morsim__physics_moves(q->phys);
  unsigned long statics = morsim__physics_static_changes(q->phys);
  if (q->synced && moves == q->seen_moves) return 0;
  int static_changed = !q->synced || statics != q->seen_static;
  dSpaceID space = (dSpaceID)morsim__physics_space(q->phys);
  int n = dSpaceGetNumGeoms(space);
  q->n_bodies = 0;
  if (static_changed) q->n_statics = q->n_planes = 0;
  for (int i = 0; i < n; i++) {
    dGeomID g = dSpaceGetGeom(space, i);
    int body = dGeomGetBody(g) != NULL;
    if (!body && !static_changed) continue;
    if (!dGeomIsEnabled(g)) continue; /* as ODE's collide2 skips it */
    prim s;
    if (dGeomGetClass(g) == dTriMeshClass) { /* static only */
      int nt = dGeomTriMeshGetTriangleCount(g);
      for (int k = 0; k < nt; k++) {
        prim_from_triangle(g, k, &s);
        if (push(&q->statics, &q->n_statics, &q->cap_statics, &s)) {
          q->synced = 0;
          return MORSIM_ENOMEM;
        }
      }
      continue;
    }
    if (!prim_from_geom(g, &s)) continue;
    int rc;
    if (s.shape == MORSIM__SHAPE_PLANE) /* unbounded: tested beside the BVH */
      rc = push(&q->planes, &q->n_planes, &q->cap_planes, &s);
    else if (body)
      rc = push(&q->bodies, &q->n_bodies, &q->cap_bodies, &s);
    else
      rc = push(&q->statics, &q->n_statics, &q->cap_statics, &s);
    if (rc) {
      q->synced = 0;
      return MORSIM_ENOMEM;
    }
  }
  /* Kinematic bodies (physics/kinematic.h): their geoms, posed now. */
  dSpaceID kin = (dSpaceID)morsim__physics_kin_space(q->phys);
  int nk = kin ? dSpaceGetNumGeoms(kin) : 0;
  for (int i = 0; i < nk; i++) {
    prim s;
    if (!prim_from_geom(dSpaceGetGeom(kin, i), &s)) continue;
    if (push(&q->bodies, &q->n_bodies, &q->cap_bodies, &s)) {
      q->synced = 0;
      return MORSIM_ENOMEM;
    }
  }
  if (static_changed) {
    rtcSetGeometryUserPrimitiveCount(q->geom_static, (unsigned)q->n_statics);
    rtcSetGeometryUserData(q->geom_static, q->statics);
    rtcCommitGeometry(q->geom_static);
  }
  rtcSetGeometryUserPrimitiveCount(q->geom_bodies, (unsigned)q->n_bodies);
  rtcSetGeometryUserData(q->geom_bodies, q->bodies);
  rtcCommitGeometry(q->geom_bodies);
  rtcCommitScene(q->scene);
  if (rtcGetDeviceError(q->device) != RTC_ERROR_NONE) {
    q->synced = 0;
    return MORSIM_ENOMEM;
  }
  q->seen_moves = moves;
  q->seen_static = statics;
  q->synced = 1;
  return 0;
}

static void emb_ray_init(struct RTCRayHit16 *rh, int lane, const double *o, const double *u,
                         double max_range, unsigned id) {
  rh->ray.org_x[lane] = (float)o[0];
  rh->ray.org_y[lane] = (float)o[1];
  rh->ray.org_z[lane] = (float)o[2];
  rh->ray.dir_x[lane] = (float)u[0];
  rh->ray.dir_y[lane] = (float)u[1];
  rh->ray.dir_z[lane] = (float)u[2];
  rh->ray.tnear[lane] = 0.0f;
  rh->ray.tfar[lane] = up(max_range);
  rh->ray.time[lane] = 0.0f;
  rh->ray.mask[lane] = ~0u;
  rh->ray.id[lane] = id;
  rh->ray.flags[lane] = 0;
  rh->hit.geomID[lane] = RTC_INVALID_GEOMETRY_ID;
}

/* The planes, tested exactly for each ray before the BVH. */
static void emb_planes(emb_ctx *c, unsigned id) {
  for (int k = 0; k < c->q->n_planes; k++) emb_test(c, &c->q->planes[k], id);
}

/* Casts rays [0, n) of the context (unit dirs), filling best_*. */
static void emb_cast(morsim__query *q, emb_ctx *c, int n) {
  if (n == 1) {
    struct RTCRayHit rh;
    const double *o = c->org, *u = c->dir;
    emb_planes(c, 0);
    rh.ray.org_x = (float)o[0];
    rh.ray.org_y = (float)o[1];
    rh.ray.org_z = (float)o[2];
    rh.ray.dir_x = (float)u[0];
    rh.ray.dir_y = (float)u[1];
    rh.ray.dir_z = (float)u[2];
    rh.ray.tnear = 0.0f;
    rh.ray.tfar = up(c->best_t[0]);
    rh.ray.time = 0.0f;
    rh.ray.mask = ~0u;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(q->scene, &c->rtc, &rh);
    return;
  }
  /* Scans: packets of 16, coherent rays from one origin. */
  c->rtc.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  for (int base = 0; base < n; base += 16) {
    struct RTCRayHit16 rh;
    _Alignas(64) int valid[16]; /* Embree reads the mask with aligned loads */
    for (int lane = 0; lane < 16; lane++) {
      int i = base + lane;
      if (i >= n) {
        valid[lane] = 0;
        emb_ray_init(&rh, lane, c->org, c->dir, c->max_range, 0);
        continue;
      }
      valid[lane] = -1;
      emb_planes(c, (unsigned)i);
      emb_ray_init(&rh, lane, c->org + (c->shared_org ? 0 : 3 * (size_t)i), c->dir + 3 * (size_t)i,
                   c->best_t[i], (unsigned)i);
    }
    rtcIntersect16(valid, q->scene, &c->rtc, &rh);
  }
}

#endif /* MORSIM_HAVE_EMBREE */

/* ------------------------------------------------------------- interface */

int morsim__query_have_embree(void) {
#ifdef MORSIM_HAVE_EMBREE
  return 1;
#else
  return 0;
#endif
}

const char *morsim__query_backend_name(morsim__query_backend b) {
  switch (b) {
  case MORSIM__QUERY_ODE:
    return "ode";
  case MORSIM__QUERY_EMBREE:
    return "embree";
  default:
    return "default";
  }
}

morsim__query *morsim__query_new(morsim__physics *p, morsim__query_backend backend) {
  if (!p) return NULL;
  if (backend == MORSIM__QUERY_DEFAULT)
    backend = morsim__query_have_embree() ? MORSIM__QUERY_EMBREE : MORSIM__QUERY_ODE;
  if (backend == MORSIM__QUERY_EMBREE && !morsim__query_have_embree()) return NULL;
  if (backend != MORSIM__QUERY_ODE && backend != MORSIM__QUERY_EMBREE) return NULL;
  morsim__query *q = calloc(1, sizeof *q);
  if (!q) return NULL;
  q->phys = p;
  q->backend = backend;
  /* Outside every space: they collide with the scene, never in it. */
  q->ray = dCreateRay(0, 1.0);
  q->sphere = dCreateSphere(0, 1.0);
  dGeomRaySetClosestHit(q->ray, 1);
  return q;
}

void morsim__query_free(morsim__query *q) {
  if (!q) return;
#ifdef MORSIM_HAVE_EMBREE
  emb_close(q);
#endif
  if (q->ray) dGeomDestroy(q->ray);
  if (q->sphere) dGeomDestroy(q->sphere);
  free(q);
}

morsim__query_backend morsim__query_backend_of(const morsim__query *q) { return q->backend; }

int morsim__query_sync(morsim__query *q) {
#ifdef MORSIM_HAVE_EMBREE
  if (q->backend == MORSIM__QUERY_EMBREE) return emb_sync(q);
#endif
  return 0;
}

#ifdef MORSIM_HAVE_EMBREE
static void emb_ctx_init(emb_ctx *c, morsim__query *q, const double *org, int shared,
                         const double *dir, double max_range, const morsim__query_filter *f,
                         double *best_t, const prim **best_prim, double (*best_n)[3], int n) {
  memset(c, 0, sizeof *c);
  rtcInitIntersectContext(&c->rtc);
  c->q = q;
  c->org = org;
  c->shared_org = shared;
  c->dir = dir;
  c->max_range = max_range;
  c->filter = f;
  c->best_t = best_t;
  c->best_prim = best_prim;
  c->best_n = best_n;
  for (int i = 0; i < n; i++) {
    best_t[i] = max_range;
    best_prim[i] = NULL;
  }
}
#endif

int morsim__query_ray(morsim__query *q, const double origin[3], const double dir[3],
                      double max_range, const morsim__query_filter *filter,
                      morsim__ray_hit *out) {
  double u[3];
  if (!q || !out || !ray_args_ok(origin, dir, max_range, u)) return MORSIM_EINVAL;
#ifdef MORSIM_HAVE_EMBREE
  if (q->backend == MORSIM__QUERY_EMBREE) {
    int rc = emb_sync(q);
    if (rc) return rc;
    double best_t, best_n[1][3];
    const prim *best_prim;
    emb_ctx c;
    emb_ctx_init(&c, q, origin, 1, u, max_range, filter, &best_t, &best_prim, best_n, 1);
    emb_cast(q, &c, 1);
    if (!best_prim) {
      miss(origin, u, max_range, out);
      return 0;
    }
    fill_hit(origin, u, best_t, best_n[0], best_prim, out);
    return 1;
  }
#endif
  return ode_ray(q, origin, u, max_range, filter, out);
}

int morsim__query_rays(morsim__query *q, int n, const double *origins, int shared_origin,
                       const double *dirs, double max_range,
                       const morsim__query_filter *filter, morsim__ray_hit *out) {
  if (!q || n < 0 || (n > 0 && (!origins || !dirs || !out))) return MORSIM_EINVAL;
  if (n == 0) return 0;
  int hits = 0;
#ifdef MORSIM_HAVE_EMBREE
  if (q->backend == MORSIM__QUERY_EMBREE && n > 1) {
    int rc = emb_sync(q);
    if (rc) return rc;
    /* One allocation for the unit directions and each ray's best. */
    size_t per = 3 * sizeof(double) + sizeof(double) + sizeof(prim *) + 3 * sizeof(double);
    char *mem = malloc((size_t)n * per);
    if (!mem) return MORSIM_ENOMEM;
    double *u = (double *)mem, *best_t = u + 3 * (size_t)n;
    double(*best_n)[3] = (double(*)[3])(best_t + n);
    const prim **best_prim = (const prim **)(best_n + n);
    int ok = !shared_origin || ray_origin_ok(origins, max_range);
    for (int i = 0; i < n && ok; i++)
      ok = (shared_origin || ray_origin_ok(origins + 3 * (size_t)i, max_range)) &&
           ray_dir_ok(dirs + 3 * (size_t)i, u + 3 * (size_t)i);
    if (!ok) {
      free(mem);
      return MORSIM_EINVAL;
    }
    emb_ctx c;
    emb_ctx_init(&c, q, origins, shared_origin, u, max_range, filter, best_t, best_prim, best_n, n);
    emb_cast(q, &c, n);
    for (int i = 0; i < n; i++) {
      const double *o = origins + (shared_origin ? 0 : 3 * (size_t)i), *ui = u + 3 * (size_t)i;
      if (best_prim[i]) {
        fill_hit(o, ui, best_t[i], best_n[i], best_prim[i], &out[i]);
        hits++;
      } else {
        miss(o, ui, max_range, &out[i]);
      }
    }
    free(mem);
    return hits;
  }
#endif
  for (int i = 0; i < n; i++) {
    int rc = morsim__query_ray(q, origins + (shared_origin ? 0 : 3 * (size_t)i), dirs + 3 * (size_t)i,
                               max_range, filter, &out[i]);
    if (rc < 0) return rc;
    hits += rc;
  }
  return hits;
}

int morsim__query_scan(morsim__query *q, const morsim__xform *frame, double yaw_min,
                       double yaw_step, int n_yaw, const double *pitches, int n_pitch,
                       double max_range, const morsim__query_filter *filter,
                       morsim__ray_hit *out) {
  static const double flat = 0.0;
  if (!q || !frame || n_yaw < 0 || n_pitch < 1 || (n_pitch > 1 && !pitches)) return MORSIM_EINVAL;
  if (!isfinite(yaw_min) || !isfinite(yaw_step)) return MORSIM_EINVAL;
  if (!pitches) pitches = &flat;
  size_t n = (size_t)n_yaw * (size_t)n_pitch;
  if (n == 0) return 0;
  if (n > (size_t)1 << 24) return MORSIM_EINVAL;
  double *dirs = malloc(3 * n * sizeof *dirs);
  if (!dirs) return MORSIM_ENOMEM;
  for (int l = 0; l < n_pitch; l++) {
    double cp = cos(pitches[l]), sp = sin(pitches[l]);
    for (int k = 0; k < n_yaw; k++) {
      double yaw = yaw_min + k * yaw_step;
      double local[3] = {cp * cos(yaw), cp * sin(yaw), sp};
      rot(frame->R, local, dirs + 3 * ((size_t)l * n_yaw + k));
    }
  }
  int rc = morsim__query_rays(q, (int)n, frame->p, 1, dirs, max_range, filter, out);
  free(dirs);
  return rc;
}

typedef struct radius_ctx {
  const double *p;
  double r;
  const morsim__query_filter *filter;
  morsim__near *found;
  int n, cap, oom;
} radius_ctx;

static void radius_cb(void *data, dGeomID sphere, dGeomID g) {
  radius_ctx *c = data;
  if (g == sphere) return;
  prim s;
  double d;
  if (dGeomGetClass(g) == dTriMeshClass) {
    int nt = dGeomTriMeshGetTriangleCount(g);
    d = INFINITY;
    for (int k = 0; k < nt; k++) {
      prim_from_triangle(g, k, &s);
      if (k == 0 && (!s.owner || ignored(c->filter, s.owner))) return;
      double dk = point_prim(&s, c->p);
      if (dk < d) d = dk;
    }
    if (nt == 0) return;
  } else {
    if (!prim_from_geom(g, &s) || !s.owner || ignored(c->filter, s.owner)) return;
    d = point_prim(&s, c->p);
  }
  if (d > c->r) return;
  for (int i = 0; i < c->n; i++)
    if (c->found[i].owner == s.owner) {
      if (d < c->found[i].distance) {
        c->found[i].distance = d;
        c->found[i].is_body = s.is_body;
      }
      return;
    }
  if (c->n == c->cap) {
    int nc = c->cap ? 2 * c->cap : 16;
    morsim__near *nf = realloc(c->found, (size_t)nc * sizeof *nf);
    if (!nf) {
      c->oom = 1;
      return;
    }
    c->found = nf;
    c->cap = nc;
  }
  c->found[c->n++] = (morsim__near){s.owner, d, s.is_body};
}

int morsim__query_radius(morsim__query *q, const double point[3], double radius,
                         const morsim__query_filter *filter, morsim__near *out, int max) {
  if (!q || !point || !morsim__physics_in_world(point) || !(radius >= 0) ||
      !(radius <= MAX_RANGE) || max < 0 || (max > 0 && !out))
    return MORSIM_EINVAL;
  /* ODE's broad phase (shape bounds against the sphere's), then the exact
   * distance to each candidate. */
  dGeomSphereSetRadius(q->sphere, radius > 0 ? radius : 1e-9);
  dGeomSetPosition(q->sphere, point[0], point[1], point[2]);
  radius_ctx c = {.p = point, .r = radius, .filter = filter};
  dSpaceCollide2(q->sphere, (dGeomID)morsim__physics_space(q->phys), &c, radius_cb);
  dSpaceID kin = (dSpaceID)morsim__physics_kin_space(q->phys); /* kinematic bodies */
  if (kin && morsim__kin_query_near(morsim__physics_kin(q->phys), point, radius, &c, radius_cb,
                                    q->sphere) < 0)
    dSpaceCollide2(q->sphere, (dGeomID)kin, &c, radius_cb); /* without their grid: all */
  if (c.oom) {
    free(c.found);
    return MORSIM_ENOMEM;
  }
  /* Nearest first; ties keep the space's order (insertion sort: stable,
   * and the lists are short). */
  for (int i = 1; i < c.n; i++) {
    morsim__near v = c.found[i];
    int j = i - 1;
    while (j >= 0 && c.found[j].distance > v.distance) {
      c.found[j + 1] = c.found[j];
      j--;
    }
    c.found[j + 1] = v;
  }
  for (int i = 0; i < c.n && i < max; i++) out[i] = c.found[i];
  free(c.found);
  return c.n;
}

int morsim__query_line_of_sight(morsim__query *q, const double a[3], const double b[3],
                                const morsim__query_filter *filter) {
  if (!q || !a || !b || !morsim__physics_in_world(a) || !morsim__physics_in_world(b))
    return MORSIM_EINVAL;
  double d[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, len = sqrt(dot3(d, d));
  if (len <= LOS_EPS) return 1;
#ifdef MORSIM_HAVE_EMBREE
  if (q->backend == MORSIM__QUERY_EMBREE) {
    int rc = emb_sync(q);
    if (rc) return rc;
    double u[3] = {d[0] / len, d[1] / len, d[2] / len}, best_t, best_n[1][3];
    const prim *best_prim;
    emb_ctx c;
    emb_ctx_init(&c, q, a, 1, u, len, filter, &best_t, &best_prim, best_n, 1);
    c.occlusion = 1;
    for (int k = 0; k < q->n_planes; k++)
      if (emb_test(&c, &q->planes[k], 0)) return 0;
    struct RTCRay r = {.org_x = (float)a[0], .org_y = (float)a[1], .org_z = (float)a[2],
                       .dir_x = (float)u[0], .dir_y = (float)u[1], .dir_z = (float)u[2],
                       .tnear = 0.0f, .tfar = up(len), .mask = ~0u, .id = 0};
    rtcOccluded1(q->scene, &c.rtc, &r);
    return r.tfar == -INFINITY ? 0 : 1;
  }
#endif
  morsim__ray_hit h;
  int rc = morsim__query_ray(q, a, d, len, filter, &h);
  if (rc < 0) return rc;
  return !(rc == 1 && h.distance < len - LOS_EPS);
}
