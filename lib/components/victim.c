/* Victim: MORSE's pseudo-robot for a human victim of the ROSACE search and
 * rescue scenario (robots/victim.py; builder robots/morserobots.py's
 * Victim, a GroundRobot). Robots carrying a SearchAndRescue sensor detect
 * it and heal it (components/search_and_rescue.c).
 *
 * What it is made of is its game properties, which MORSE's builder sets
 * and the SearchAndRescue sensor reads and changes: `Victim_Tag` (true),
 * `Requirements` ("1,2,3": the abilities needed to heal it; MORSE's init
 * turns the text into a list of integers, [1, 2, 3]), `Injured` (true:
 * the property the sensor's radar looks for) and `Severity` (10). A
 * scene's or builder's values win over these defaults.
 *
 * Its model (data/robots/victim.blend, a person lying on the ground) is
 * not readable here: the body is an approximation, a 70 kg box 0.5 m
 * along x, 1.8 m along y and 0.3 m high, its origin at the bottom's
 * centre (it rests at z = 0). Headless, the colours MORSE gives it (red
 * while injured, greener as it heals) are not kept. */
#include <cjson/cJSON.h>
#include <stdlib.h>
#include <string.h>

#include "components/component.h"

static const morsim__robot_model victim_model = {
    .body =
        {
            .mass = 70.0,
            .size = {0.5, 1.8, 0.3},
            .box_offset = {0.0, 0.0, 0.15},
            .friction = 0.5,
            .lin_damping = 0.04,
            .ang_damping = 0.1,
        },
    .rest_z = 0.0,
    .ground_robot = 1,
};

/* Sets a game property unless the scene or builder gave one. */
static int default_property(morsim__object *self, const char *name, cJSON *value) {
  int rc = 0;
  if (!value) return MORSIM_ENOMEM;
  if (!morsim__object_game_property(self, name)) rc = morsim__object_set_game_property(self, name, value);
  cJSON_Delete(value);
  return rc;
}

/* MORSE's [int(x) for x in obj['Requirements'].split(",")]: "1,2,3" ->
 * [1, 2, 3]. NULL on text that is not such a list (MORSE's init raised
 * ValueError there) or out of memory. */
static cJSON *parse_requirements(const char *text) {
  cJSON *list = cJSON_CreateArray();
  const char *p = text;
  while (list) {
    char *end;
    long v = strtol(p, &end, 10);
    while (*end == ' ' || *end == '\t') end++; /* int() strips blanks */
    if (end == p || (*end != ',' && *end != '\0')) {
      cJSON_Delete(list);
      return NULL;
    }
    cJSON *n = cJSON_CreateNumber((double)v);
    if (!n) {
      cJSON_Delete(list);
      return NULL;
    }
    cJSON_AddItemToArray(list, n);
    if (*end == '\0') break;
    p = end + 1;
  }
  return list;
}

static int victim_init(morsim__object *self, morsim__ctx *ctx) {
  int rc;
  if ((rc = default_property(self, "Victim_Tag", cJSON_CreateTrue())) < 0) return rc;
  if ((rc = default_property(self, "Requirements", cJSON_CreateString("1,2,3"))) < 0) return rc;
  if ((rc = default_property(self, "Injured", cJSON_CreateTrue())) < 0) return rc;
  if ((rc = default_property(self, "Severity", cJSON_CreateNumber(10))) < 0) return rc;
  const cJSON *req = morsim__object_game_property(self, "Requirements");
  if (cJSON_IsString(req)) {
    cJSON *list = parse_requirements(req->valuestring);
    if (!list) return MORSIM_EINVAL; /* MORSE's init raised ValueError */
    rc = morsim__object_set_game_property(self, "Requirements", list);
    cJSON_Delete(list);
    if (rc < 0) return rc;
  }
  return 0;
}

/* MORSE's Victim.heal: one step less severe; at 0, no longer injured. */
static morsim__call_status heal(morsim__call *call, morsim__object *self, const morsim__arg *a) {
  const cJSON *sev = morsim__object_game_property(self, "Severity");
  int is_number = cJSON_IsNumber(sev); /* `sev` goes when it is replaced */
  double s = is_number ? sev->valuedouble : 0;
  if (is_number && s > 0) {
    cJSON *v = cJSON_CreateNumber(s - 1);
    int rc = v ? morsim__object_set_game_property(self, "Severity", v) : MORSIM_ENOMEM;
    cJSON_Delete(v);
    if (rc < 0) goto oom;
    s -= 1;
  }
  if (is_number && s == 0) {
    cJSON *f = cJSON_CreateFalse();
    int rc = f ? morsim__object_set_game_property(self, "Injured", f) : MORSIM_ENOMEM;
    cJSON_Delete(f);
    if (rc < 0) goto oom;
  }
  return MORSIM__CALL_DONE; /* MORSE's heal returns None: a bare SUCCESS */
oom:
  morsim__buf_puts(call->error, "out of memory");
  return MORSIM__CALL_FAILED;
}

static const morsim__service victim_services[] = {
    MORSIM__SERVICE_NOARGS("heal", heal),
};

const morsim__type morsim__type_victim = {
    .name = "Victim",
    .kind = MORSIM_KIND_ROBOT,
    .robot = &victim_model,
    MORSIM__SERVICES(victim_services),
    .init = victim_init,
};
