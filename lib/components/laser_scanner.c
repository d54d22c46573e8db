/* LaserScanner and the builder's presets Sick, Hokuyo, SickLDMRS,
 * Infrared, VelodyneRayCast and VLP16_180 (MORSE sensors/laserscanner.py,
 * builder/sensors.py; reference §4.1): rays cast from the sensor through
 * the scene queries, in MORSE's ray order.
 *
 * The rays are those of the arc the builder's create_laser_arc() made
 * (LaserSensorWithArc), built here at init from the properties: for each
 * layer, angles a from -scan_window/2 to +scan_window/2 inclusive, stepped
 * by `resolution` (degrees, accumulated as MORSE's while loop adds them),
 * each ray towards (cos a, sin a, sin v) in the sensor frame (a = 0 is the
 * sensor's +X, +a turns towards +Y: index 0 is the rightmost ray). With
 * several layers, v starts at layer_separation * (layers - 1) / 2 and
 * drops by layer_separation per layer, and even-index layers are shifted
 * by layer_offset. As in create_laser_arc, `layers`, `layer_separation`
 * and `layer_offset` shape the arc only when all three were given (by the
 * scene, the builder's properties(), or the preset: SickLDMRS's builder
 * sets them); otherwise the arc is one flat layer with no offset, whatever
 * get_properties reports for them (MORSE's class defaults). The arc is
 * built once: a later set_property of resolution, scan_window or the
 * layers changes what get_properties says, not the rays, as in MORSE;
 * laser_range applies at once.
 *
 * Each ray is cast from the sensor's origin, through everything but the
 * sensor's own robot, up to laser_range metres; a hit gives its point in
 * the sensor frame and its distance from the sensor's origin, a miss
 * [0.0, 0.0, 0.0] and laser_range. The rssi level adds remission_list:
 * morsim has no materials, so every hit reports 0.5 (the specular
 * intensity of a Blender default material, which is what MORSE read for an
 * object that had one) and a miss 0, as MORSE wrote it (an int).
 *
 * The presets are types of their own (their own defaults and frequency,
 * one row each in types.h) that share this type's fields, tick and
 * services; `details` reports the class MORSE instantiated for all of them
 * (LaserScanner, or RSSILaserScanner at the rssi level).
 *
 * VelodyneRayCast (MORSE's LaserScannerRotationZ): the builder's arc of
 * 31.5 degrees at 0.5 (64 rays), 50 m, rotated by the Euler angles
 * (90, 12, 0) degrees to scan vertically: ray k points (cos e, 0, sin e)
 * in the sensor frame, e = a - 12 degrees, from -27.75 up to +3.75
 * degrees. After every scan the sensor turns by 0.01745 rad about its own
 * z (MORSE's applyRotation([0, 0, .01745], True)), so scan n looks
 * n * 0.01745 rad further round; its points are in the sensor's frame as
 * it was turned for that scan. `details` reports LaserScannerRotationZ
 * (RSSILaserScanner at the rssi level, which MORSE's level mechanism
 * instantiated instead, and which did not turn: morsim's turns at both).
 *
 * VLP16_180: MORSE's builder made it of three rendered depth cameras
 * (DepthCameraAggregator: 60 degrees each, together 180 degrees, 16 of
 * their 256 pixel rows kept "as a reasonnably fair approximation of the
 * real angle of VLP16", 20 m far clipping, 10 Hz) whose output was a
 * binary buffer of float32 points. morsim casts the rays of the scanner
 * it approximated instead, as point lists (the rays of a LaserScanner
 * arc, towards (cos a, sin a, sin v)): 16 layers, v from +15 to -15
 * degrees, 2 degrees apart, each of 900 rays from -90 degrees at 0.2 (a
 * VLP-16's horizontal step at 10 Hz; +90 itself is lost to the sum's
 * round-off, as MORSE's arc loop loses it), 20 m (MORSE's clipping),
 * 10 Hz;
 * `details` reports DepthCameraAggregator (doc/compatibility.md).
 */
#include <math.h>
#include <string.h>

#include "components/component.h"

/* The most rays a scanner holds (layers x rays per layer): a Hokuyo has
 * 1081, a SickLDMRS 4 x 401, a VLP16_180 16 x 900. An arc with more fails
 * the world's start (MORSIM_ERANGE). The lists are allocated with the
 * state, untouched beyond the rays an arc has. */
#define LASER_MAX_RAYS 16384
/* Rays cast per query call (the directions and hits live on the stack). */
#define LASER_CHUNK 128
/* What a hit reports at the rssi level (see above). */
#define LASER_REMISSION_HIT 0.5

extern const morsim__type morsim__type_sick_ldmrs;
extern const morsim__type morsim__type_velodyne_ray_cast;
extern const morsim__type morsim__type_vlp16;

/* LaserScannerRotationZ's turn per scan, rad (MORSE's applyRotationZ). */
#define VELODYNE_TURN 0.01745
/* The builder's rotation of VelodyneRayCast's arc, degrees (Euler XYZ). */
#define VELODYNE_ARC_PITCH 12.0

enum { GIVEN_LAYERS = 1, GIVEN_SEPARATION = 2, GIVEN_OFFSET = 4, GIVEN_ALL = 7 };

typedef struct laser_state {
  MORSIM__LIST(morsim__point, LASER_MAX_RAYS) point_list;
  MORSIM__LIST(double, LASER_MAX_RAYS) range_list;
  MORSIM__LIST(double, LASER_MAX_RAYS) remission_list;
  /* properties */
  double laser_range, resolution, scan_window;
  int visible_arc;
  long long layers;
  double layer_separation, layer_offset;
  /* internal */
  unsigned given;  /* GIVEN_*: which layer properties the scene set */
  int nrays;
  int scanned;     /* a scan has run: a remission of 0 is a miss's int 0 */
  double spin;     /* VelodyneRayCast: how far it has turned about its z, rad */
  double dirs[LASER_MAX_RAYS][3]; /* unit ray directions, sensor frame */
} laser_state;

/* MORSE wrote a miss's remission as the int 0 (`rssi = 0`) and the values
 * made at init as 0.0. */
static void encode_remission(morsim__jw *jw, const morsim__field *f, const void *base) {
  const laser_state *s = base;
  (void)f;
  morsim__jw_array_begin(jw);
  for (int i = 0; i < s->remission_list.n; i++) {
    const double *p = s->point_list.v[i];
    int miss = s->scanned && p[0] == 0.0 && p[1] == 0.0 && p[2] == 0.0 &&
               s->remission_list.v[i] == 0.0;
    if (miss)
      morsim__jw_int(jw, 0);
    else
      morsim__jw_double(jw, s->remission_list.v[i]);
  }
  morsim__jw_array_end(jw);
}

/* The doc strings are MORSE's, byte for byte, the runs of spaces its
 * backslash-continued Python strings left included. */
static const morsim__field laser_fields[] = {
    MORSIM__LIST_F(laser_state, point_list, MORSIM__F_POINTS, MORSIM__LEVELS("raw", "rssi"),
                   .unit = "m",
                   .doc = "Array that stores the positions of             the points found by "
                          "the laser. The points are given with respect             to the "
                          "location of the sensor, and stored as lists of three             "
                          "elements. The number of points depends on the geometry of the arc "
                          "            parented to the sensor (see below). The point (0, 0, 0) "
                          "means that            this ray has not it anything in its range"),
    MORSIM__LIST_F(laser_state, range_list, MORSIM__F_NUMBERS, MORSIM__LEVELS("raw", "rssi"),
                   .unit = "m",
                   .doc = "Array that stores the distance to the             first obstacle "
                          "detected by each ray. The order indexing of this             array "
                          "is the same as for point_list, so that the element in the          "
                          "   same index of both lists will correspond to the measures for "
                          "the             same ray. If the ray does not hit anything in its "
                          "range it returns             laser_range"),
    MORSIM__LIST_F(laser_state, remission_list, MORSIM__F_NUMBERS, MORSIM__LEVELS("rssi"),
                   .encode = encode_remission,
                   .doc = "Array that stores the remission             value for the points "
                          "found by the laser. The specular intensity             is set as "
                          "the remission value. If no object is hit, the remission             "
                          "value is set to 0"),
};

static void layers_changed(morsim__object *o, const morsim__field *f) {
  laser_state *s = MORSIM__STATE(o, laser_state);
  if (strcmp(f->name, "layers") == 0) s->given |= GIVEN_LAYERS;
  if (strcmp(f->name, "layer_separation") == 0) s->given |= GIVEN_SEPARATION;
  if (strcmp(f->name, "layer_offset") == 0) s->given |= GIVEN_OFFSET;
}

/* One property table per preset: MORSE's class's properties with the
 * defaults the preset's builder class sets. */
#define LASER_PROPS(tbl, range, res, window, visible, nlayers, sep, off)                         \
  static const morsim__field tbl[] = {                                                            \
      MORSIM__P(laser_state, laser_range, "laser_range", MORSIM__F_DOUBLE, .def = (range),        \
                .unit = "m", .attr = "laser_range",                                               \
                .doc = "The distance in meters from the center of the sensor to which          " \
                       "        it is capable of detecting other objects."),                      \
      MORSIM__P(laser_state, resolution, "resolution", MORSIM__F_DOUBLE, .def = (res),            \
                .unit = "deg", .attr = "resolution", .min = 1e-3, .max = 360.0,                   \
                .doc = "The angle between each laser in the sensor. Expressed in               " \
                       "    degrees in decimal format. (i. e.), half a degree is               " \
                       "        expressed as 0.5. Used when creating the arc object."),           \
      MORSIM__P(laser_state, scan_window, "scan_window", MORSIM__F_DOUBLE, .def = (window),       \
                .unit = "deg", .attr = "scan_window",                                             \
                .doc = "The full angle covered by the sensor. Expressed in degrees             " \
                       "      in decimal format. Used when creating the arc object."),            \
      MORSIM__P(laser_state, visible_arc, "Visible_arc", MORSIM__F_BOOL, .def = (visible),        \
                .attr = "visible_arc", .pytype = "boolean",                                       \
                .doc = "if the laser arc should be displayed during the simulation"),             \
      MORSIM__P(laser_state, layers, "layers", MORSIM__F_INT, .def = (nlayers),                   \
                .attr = "layers", .pytype = "integer", .changed = layers_changed,                 \
                .doc = "Number of scanning planes used by the sensor."),                          \
      MORSIM__P(laser_state, layer_separation, "layer_separation", MORSIM__F_DOUBLE, .def = (sep), \
                .unit = "deg", .attr = "layer_separation", .changed = layers_changed,             \
                .doc = "The angular distance between the planes, in degrees."),                   \
      MORSIM__P(laser_state, layer_offset, "layer_offset", MORSIM__F_DOUBLE, .def = (off),        \
                .unit = "deg", .attr = "layer_offset", .changed = layers_changed,                 \
                .doc = "The horizontal distance between the scan points in                   "   \
                       "consecutive scanning layers. Must be given in degrees."),                 \
  }

/* MORSE's class defaults; the builder's Sick, Hokuyo, SickLDMRS and
 * Infrared set the rest (builder/sensors.py). */
LASER_PROPS(laser_scanner_props, 30.0, 1.0, 180.0, 0, 1, 0.8, 0.125);
LASER_PROPS(sick_props, 30.0, 1.0, 180.0, 0, 1, 0.8, 0.125);
LASER_PROPS(hokuyo_props, 30.0, 0.25, 270.0, 0, 1, 0.8, 0.125);
LASER_PROPS(sick_ldmrs_props, 30.0, 0.25, 100.0, 0, 4, 0.8, 0.125);
LASER_PROPS(infrared_props, 2.0, 1.0, 20.0, 1, 1, 0.8, 0.125);
LASER_PROPS(velodyne_ray_cast_props, 50.0, 0.5, 31.5, 1, 1, 0.8, 0.125);
LASER_PROPS(vlp16_props, 20.0, 0.2, 180.0, 0, 16, 2.0, 0.0);

static const char *const laser_levels[] = {"raw", "rssi", NULL};
static const char *const laser_level_classes[] = {NULL, "RSSILaserScanner", NULL};
static const char *const vlp16_level_classes[] = {NULL, NULL, NULL};

/* create_laser_arc's vertices (builder/sensors.py), as unit directions.
 * MORSIM_ERANGE when there are more than LASER_MAX_RAYS. */
static int build_arc(laser_state *s) {
  long long layers = 1;
  double separation = 0.0, offset = 0.0;
  if ((s->given & GIVEN_ALL) == GIVEN_ALL) {
    layers = s->layers;
    separation = s->layer_separation;
    offset = s->layer_offset;
  }
  double window = s->scan_window, res = s->resolution;
  double v_angle = layers > 1 ? separation * (double)(layers - 1) / 2.0 : 0.0;
  const double rad = M_PI / 180.0; /* math.radians */
  int n = 0;
  for (long long layer = 0; layer < layers; layer++) {
    double start = -window / 2.0, end = window / 2.0;
    if (layer % 2 == 0) {
      start += offset;
      end += offset;
    }
    double sv = sin(v_angle * rad);
    for (double a = start; a <= end; a = a + res) {
      if (n >= LASER_MAX_RAYS) return MORSIM_ERANGE;
      double d[3] = {cos(a * rad), sin(a * rad), sv};
      double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      for (int k = 0; k < 3; k++) s->dirs[n][k] = d[k] / len;
      n++;
    }
    v_angle -= separation;
  }
  s->nrays = n;
  return 0;
}

/* VelodyneRayCast's arc, turned by the builder's Euler (90, 12, 0)
 * degrees: R = Ry(12) * Rx(90). */
static void rotate_arc_vertical(laser_state *s) {
  double p = VELODYNE_ARC_PITCH * M_PI / 180.0, c = cos(p), sn = sin(p);
  for (int i = 0; i < s->nrays; i++) {
    double *d = s->dirs[i];
    double x = d[0], y = d[1], z = d[2];
    double rx[3] = {x, -z, y}; /* Rx(90) */
    d[0] = c * rx[0] + sn * rx[2];
    d[1] = rx[1];
    d[2] = -sn * rx[0] + c * rx[2];
  }
}

static int laser_init(morsim__object *self, morsim__ctx *ctx) {
  (void)ctx;
  laser_state *s = MORSIM__STATE(self, laser_state);
  /* SickLDMRS's builder sets the three layer properties itself. */
  if (self->type == &morsim__type_sick_ldmrs || self->type == &morsim__type_vlp16)
    s->given = GIVEN_ALL;
  int rc = build_arc(s);
  if (rc < 0) return rc;
  if (self->type == &morsim__type_velodyne_ray_cast) rotate_arc_vertical(s);
  s->spin = 0.0;
  /* As MORSE's __init__: one [0.0, 0.0, 0.0] and one 0.0 per ray. */
  memset(s->point_list.v, 0, (size_t)s->nrays * sizeof s->point_list.v[0]);
  memset(s->range_list.v, 0, (size_t)s->nrays * sizeof s->range_list.v[0]);
  memset(s->remission_list.v, 0, (size_t)s->nrays * sizeof s->remission_list.v[0]);
  s->point_list.n = s->range_list.n = s->remission_list.n = s->nrays;
  s->scanned = 0;
  return 0;
}

/* The longest ray the scene queries cast (query.c: four times the world's
 * extent); a longer laser_range sees everything there is. */
#define LASER_CAST_MAX (4.0 * MORSIM__WORLD_LIMIT)

static void laser_tick(morsim__object *self, morsim__ctx *ctx) {
  laser_state *s = MORSIM__STATE(self, laser_state);
  morsim__xform t;
  morsim__object_world_xform(self, &t);
  int turning = self->type == &morsim__type_velodyne_ray_cast;
  if (turning && s->spin != 0.0) { /* the sensor turned about its own z */
    morsim__xform local, spun;
    static const double zero[3] = {0, 0, 0};
    morsim__xform_from_euler(&local, zero, 0.0, 0.0, s->spin);
    morsim__xform_compose(&t, &local, &spun);
    t = spun;
  }
  double range = s->laser_range;
  int can_cast = ctx->scene != NULL && range > 0;
  double cast = range < LASER_CAST_MAX ? range : LASER_CAST_MAX;
  void *ignore[1] = {self->robot ? (void *)morsim__object_entity(self->robot) : NULL};
  morsim__query_filter filter = {ignore, ignore[0] ? 1 : 0};
  for (int first = 0; first < s->nrays; first += LASER_CHUNK) {
    int m = s->nrays - first < LASER_CHUNK ? s->nrays - first : LASER_CHUNK;
    double dirs[LASER_CHUNK][3];
    morsim__ray_hit hits[LASER_CHUNK];
    int rc = -1;
    if (can_cast) {
      for (int i = 0; i < m; i++) morsim__rotate(t.R, s->dirs[first + i], dirs[i]);
      rc = morsim__query_rays(ctx->scene, m, t.p, 1, &dirs[0][0], cast, &filter, hits);
    }
    for (int i = 0; i < m; i++) {
      int k = first + i;
      if (rc > 0 && hits[i].hit) {
        double d[3] = {hits[i].point[0] - t.p[0], hits[i].point[1] - t.p[1],
                       hits[i].point[2] - t.p[2]};
        morsim__rotate_inv(t.R, d, s->point_list.v[k]);
        s->range_list.v[k] = hits[i].distance;
        s->remission_list.v[k] = LASER_REMISSION_HIT;
      } else {
        s->point_list.v[k][0] = s->point_list.v[k][1] = s->point_list.v[k][2] = 0.0;
        s->range_list.v[k] = range;
        s->remission_list.v[k] = 0.0;
      }
    }
  }
  s->point_list.n = s->range_list.n = s->remission_list.n = s->nrays;
  s->scanned = 1;
  if (turning) s->spin = fmod(s->spin + VELODYNE_TURN, 2.0 * M_PI);
}

#define LASER_TYPE(id, type_name, tbl, hz, cls, lvl_classes)                                    \
  const morsim__type morsim__type_##id = {                                                      \
      .name = (type_name),                                                                      \
      .kind = MORSIM_KIND_SENSOR,                                                               \
      .state_size = sizeof(laser_state),                                                        \
      MORSIM__FIELDS(laser_fields),                                                             \
      MORSIM__PROPS(tbl),                                                                       \
      .frequency = (hz),                                                                        \
      .levels = laser_levels,                                                                   \
      .morse_class = (cls),                                                                     \
      .level_classes = (lvl_classes),                                                           \
      .init = laser_init,                                                                       \
      .tick = laser_tick,                                                                       \
  }

LASER_TYPE(laser_scanner, "LaserScanner", laser_scanner_props, 60.0,
           "LaserScanner", laser_level_classes);
LASER_TYPE(sick, "Sick", sick_props, 10.0,
           "LaserScanner", laser_level_classes);
LASER_TYPE(hokuyo, "Hokuyo", hokuyo_props, 10.0,
           "LaserScanner", laser_level_classes);
LASER_TYPE(sick_ldmrs, "SickLDMRS", sick_ldmrs_props, 4.0,
           "LaserScanner", laser_level_classes);
LASER_TYPE(infrared, "Infrared", infrared_props, 10.0,
           "LaserScanner", laser_level_classes);
LASER_TYPE(velodyne_ray_cast, "VelodyneRayCast", velodyne_ray_cast_props, 60.0,
           "LaserScannerRotationZ", laser_level_classes);
LASER_TYPE(vlp16, "VLP16_180", vlp16_props, 10.0, "DepthCameraAggregator", vlp16_level_classes);
