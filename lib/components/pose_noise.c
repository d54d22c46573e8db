/* Noise on a pose: MORSE's src/morse/modifiers/pose_noise.py, what
 * alter('Noise') (or 'PoseNoise') gives a Pose or an Odometry
 * (PoseNoiseModifier), a GPS (PositionNoiseModifier: x, y, z only) and a
 * Gyroscope (OrientationNoiseModifier: roll, pitch, yaw only). Gaussian
 * noise of standard deviation pos_std on x, y and z and of rot_std on
 * roll, pitch and yaw, each added to the value (random.gauss(value, std));
 * with _2D only x, y and yaw. A field the record does not have at the
 * component's level gets none (MORSE's `if variable in self.data`: an
 * Odometry's integrated level, a GPS's simple level). Angles are not
 * wrapped, as in MORSE. None of these records has MORSE's `orientation`
 * quaternion, so MORSE's rotation-vector branch (and its _2D bug, the yaw
 * deviation on the vector's x) does not arise. The draws come from the
 * component's generator, seeded by the world's seed and its name. */
#include <cjson/cJSON.h>
#include <math.h>
#include <string.h>

#include "components/modifier.h"
#include "components/noise.h"

typedef struct noise_state {
  double pos_std, rot_std; /* parameters: one deviation for every axis */
  int two_d;
  /* Per axis (x, y, z; roll, pitch, yaw), from the numbers above or from
   * MORSE's dictionary form, where a missing axis gets no noise. */
  double pos_axis[3], rot_axis[3];
  int pos_per_axis, rot_per_axis;
  /* The record's fields, resolved when attached (NULL: no such field). */
  const morsim__field *pos_field[3], *rot_field[3];
} noise_state;

static const char *const pos_keys[3] = {"x", "y", "z"};
static const char *const rot_keys[3] = {"roll", "pitch", "yaw"};

#define DEG5 0.08726646259971647 /* radians(5), MORSE's default */

static const morsim__field noise_params[] = {
    {.name = "pos_std", .type = MORSIM__F_DOUBLE, .offset = offsetof(noise_state, pos_std),
     .def = 0.05, .attr = "_pos_std_dev", .min = 0.0, .max = 1e3, .unit = "m",
     .doc = "Standard deviation of the position noise (m) on x, y and z; or a dictionary "
            "{x, y, z} per axis (an axis left out gets none)"},
    {.name = "rot_std", .type = MORSIM__F_DOUBLE, .offset = offsetof(noise_state, rot_std),
     .def = DEG5, .attr = "_rot_std_dev", .min = 0.0, .max = 2 * M_PI, .unit = "rad",
     .doc = "Standard deviation of the rotation noise (rad) on roll, pitch and yaw; or a "
            "dictionary {roll, pitch, yaw} per axis (an axis left out gets none)"},
    {.name = "_2D", .type = MORSIM__F_BOOL, .offset = offsetof(noise_state, two_d), .def = 0,
     .attr = "_2D", .doc = "If True, noise is only applied to 2D pose attributes (x, y and yaw)"},
};

static int take_axes(const morsim__field *f, const cJSON *v, const char *const keys[3],
                     double out[3], morsim__buf *err) {
  return morsim__noise_take_axes("Noise", f, v, keys, out, err);
}

static int noise_take(void *state, const morsim__field *f, const cJSON *v, morsim__buf *err) {
  noise_state *s = state;
  int rc = 0;
  if (cJSON_IsObject(v) && strcmp(f->name, "pos_std") == 0) {
    if ((rc = take_axes(f, v, pos_keys, s->pos_axis, err)) > 0) s->pos_per_axis = 1;
  } else if (cJSON_IsObject(v) && strcmp(f->name, "rot_std") == 0) {
    if ((rc = take_axes(f, v, rot_keys, s->rot_axis, err)) > 0) s->rot_per_axis = 1;
  } else if (cJSON_IsString(v) && strcmp(f->name, "_2D") == 0) {
    /* MORSE takes bool(value): its own tutorial passes _2D='True'. */
    s->two_d = v->valuestring[0] != '\0';
    rc = 1;
  } else if (cJSON_IsNumber(v) && strcmp(f->name, "pos_std") == 0) {
    s->pos_per_axis = 0; /* a later number replaces an earlier dictionary */
  } else if (cJSON_IsNumber(v) && strcmp(f->name, "rot_std") == 0) {
    s->rot_per_axis = 0;
  }
  return rc;
}

static int noise_init(void *state, const morsim__object *o, morsim__buf *err) {
  (void)err;
  noise_state *s = state;
  for (int i = 0; i < 3; i++) {
    if (!s->pos_per_axis) s->pos_axis[i] = s->pos_std;
    if (!s->rot_per_axis) s->rot_axis[i] = s->rot_std;
    s->pos_field[i] = morsim__record_double_field(o, pos_keys[i]);
    s->rot_field[i] = morsim__record_double_field(o, rot_keys[i]);
  }
  return 0;
}

static void add_gauss(morsim__object *o, const morsim__field *f, double sigma) {
  if (!morsim__noise_has(o, f)) return;
  morsim__noise_add(o, morsim__record_double(o, f), sigma);
}

/* PositionNoiseModifier.modify: x, y (and z unless _2D). */
static void position_apply(morsim__object *o, void *state, const morsim__ctx *ctx) {
  (void)ctx;
  const noise_state *s = state;
  for (int i = 0; i < 3; i++)
    if (!(s->two_d && i == 2)) add_gauss(o, s->pos_field[i], s->pos_axis[i]);
}

/* OrientationNoiseModifier.modify on Euler angles: roll, pitch (unless
 * _2D), yaw. */
static void orientation_apply(morsim__object *o, void *state, const morsim__ctx *ctx) {
  (void)ctx;
  const noise_state *s = state;
  for (int i = 0; i < 3; i++)
    if (!(s->two_d && i < 2)) add_gauss(o, s->rot_field[i], s->rot_axis[i]);
}

/* PoseNoiseModifier.modify: MORSE's order, x, y, z, then roll, pitch, yaw. */
static void noise_apply(morsim__object *o, void *state, const morsim__ctx *ctx) {
  position_apply(o, state, ctx);
  orientation_apply(o, state, ctx);
}

static const char *const noise_types[] = {"Pose", "Odometry", NULL};
static const char *const position_types[] = {"GPS", NULL};
static const char *const orientation_types[] = {"Gyroscope", NULL};

/* MORSE's builder knows these modifiers as 'Noise' and as 'PoseNoise'. */
#define NOISE_TABLE(builder_name, cls, what, on, fn)                                           \
  {                                                                                            \
      .name = builder_name,                                                                    \
      .morse_class = "morse.modifiers.pose_noise." cls,                                       \
      .doc = "Gaussian noise on " what,                                                        \
      .types = on,                                                                             \
      .state_size = sizeof(noise_state),                                                       \
      MORSIM__PARAMS(noise_params),                                                            \
      .take_param = noise_take,                                                                \
      .init = noise_init,                                                                      \
      .apply = fn,                                                                             \
  }

#define POSE_WHAT "a pose: pos_std on x, y, z and rot_std on roll, pitch, yaw"
#define POSITION_WHAT "a position: pos_std on x, y, z"
#define ORIENTATION_WHAT "an orientation: rot_std on roll, pitch, yaw"

const morsim__modifier morsim__modifier_pose_noise =
    NOISE_TABLE("Noise", "PoseNoiseModifier", POSE_WHAT, noise_types, noise_apply);
const morsim__modifier morsim__modifier_pose_noise_alias =
    NOISE_TABLE("PoseNoise", "PoseNoiseModifier", POSE_WHAT, noise_types, noise_apply);
const morsim__modifier morsim__modifier_position_noise =
    NOISE_TABLE("Noise", "PositionNoiseModifier", POSITION_WHAT, position_types, position_apply);
const morsim__modifier morsim__modifier_position_noise_alias = NOISE_TABLE(
    "PoseNoise", "PositionNoiseModifier", POSITION_WHAT, position_types, position_apply);
const morsim__modifier morsim__modifier_orientation_noise = NOISE_TABLE(
    "Noise", "OrientationNoiseModifier", ORIENTATION_WHAT, orientation_types, orientation_apply);
const morsim__modifier morsim__modifier_orientation_noise_alias =
    NOISE_TABLE("PoseNoise", "OrientationNoiseModifier", ORIENTATION_WHAT, orientation_types,
                orientation_apply);
