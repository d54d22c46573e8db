/* The catalogue's promises, checked for every registered type (issue 10).
 *
 * The walker reads what the library says about itself (morsim_types_json,
 * morsim_type_describe) and asks a running world, through the in-process
 * request API, whether it behaves so: a type added to components/types.h
 * is covered here with no edit. For each type it builds one ATRV robot (or
 * a robot of the type itself) with one component of the type, services on,
 * and checks that
 *   - get_properties (and get_configurations) answers every described
 *     property, in the described order, with its default, type, doc and
 *     Python attribute name, and nothing else;
 *   - the record (get_local_data, morsim_component_get_data) has every field
 *     of the level in the described order, sensors' starting with
 *     timestamp, for the default level and each level set with
 *     morsim_component_set_level;
 *   - the services `simulation details` lists are the described ones and
 *     the generic ones (reference §3.5), and every one, called with one
 *     parameter too many (or none when it needs some), answers in MORSE's
 *     words (reference §1.3);
 *   - set_property (and morsim_object_set_property) refuses a number just
 *     outside a described range and a string longer than its max_length,
 *     and takes the values at the limits; defaults lie in their ranges;
 *   - the modifiers the type lists are those whose types name it: each is
 *     taken with its defaults (the record keeps its layout), refuses an
 *     unknown parameter and honours its parameters' ranges; the others are
 *     refused;
 *   - a robot's body is as described: GroundRobot and NoGravity agree with
 *     it, it rests at its rest height with its mass, and mass and friction
 *     honour their ranges (the body built with the mass given). */
#include <check.h>
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "unit_support.h"
#include "world/world.h"

/* ---------------------------------------------------------- catalogue */

static cJSON *catalogue;

static void load_catalogue(void) {
  const char *text = morsim_types_json();
  ck_assert_ptr_nonnull(text);
  catalogue = us_json_loads(text, strlen(text));
  ck_assert_msg(catalogue != NULL, "morsim_types_json() is not JSON");
}

static void free_catalogue(void) {
  cJSON_Delete(catalogue);
  catalogue = NULL;
}

static const cJSON *get(const cJSON *o, const char *key) {
  return cJSON_GetObjectItemCaseSensitive(o, key);
}

static const char *str_of(const cJSON *o, const char *key) {
  const cJSON *v = get(o, key);
  ck_assert_msg(cJSON_IsString(v), "'%s' is not a string", key);
  return v->valuestring;
}

/* Type `i`'s description, from the catalogue document. */
static const cJSON *type_desc(int i) {
  const cJSON *t = cJSON_GetArrayItem(get(catalogue, "types"), i);
  ck_assert_msg(t != NULL, "type %d missing from morsim_types_json()", i);
  return t;
}

/* ---------------------------------------------------------- one world */

/* A started world with one object of type `i`, services on, named `obj`:
 * "robot" for a robot type, "robot.c" under an ATRV otherwise (a Pioneer3DX
 * for MotionVWDiff, a Hummer for SteerForce). `level`
 * (NULL: the default) is set before start. */
typedef struct scene {
  morsim_world *w;
  const cJSON *desc;
  const char *type;
  const char *kind;
  const char *obj;
} scene;

static scene scene_new(int i, const char *level) {
  scene s = {.desc = type_desc(i)};
  s.type = str_of(s.desc, "name");
  s.kind = str_of(s.desc, "kind");
  s.w = us_world_new(1);
  if (strcmp(s.kind, "robot") == 0) {
    ck_assert_int_eq(morsim_robot_add(s.w, s.type, "robot"), 0);
    s.obj = "robot";
  } else {
    /* MotionVWDiff drives wheels and SteerForce a Hummer's: they refuse
     * to start on an ATRV */
    const char *host = strcmp(s.type, "MotionVWDiff") == 0 ? "Pioneer3DX"
                       : strcmp(s.type, "SteerForce") == 0 ? "Hummer"
                                                           : "ATRV";
    ck_assert_int_eq(morsim_robot_add(s.w, host, "robot"), 0);
    ck_assert_msg(morsim_component_add(s.w, s.type, "robot.c") == 0, "%s: %s", s.type,
                  morsim_world_errmsg(s.w));
    s.obj = "robot.c";
  }
  ck_assert_msg(morsim_component_add_service(s.w, s.obj) == 0, "%s: %s", s.type,
                morsim_world_errmsg(s.w));
  if (level)
    ck_assert_msg(morsim_component_set_level(s.w, s.obj, level) == 0, "%s level %s: %s", s.type,
                  level, morsim_world_errmsg(s.w));
  return s;
}

static void scene_start(scene *s) {
  ck_assert_msg(morsim_world_start(s->w) == 0, "%s: %s", s->type, morsim_world_errmsg(s->w));
}

static void scene_free(scene *s) {
  morsim_world_free(s->w);
  s->w = NULL;
}

/* Sends "<id> <obj> <service> <params>" and returns the answer. */
static const char *call(const scene *s, const char *service, const char *params) {
  char line[4096];
  snprintf(line, sizeof line, "1 %s %s%s%s", s->obj, service, params ? " " : "",
           params ? params : "");
  return us_req(s->w, line);
}

static cJSON *call_json(const scene *s, const char *service, const char *params) {
  return us_payload(call(s, service, params), "1");
}

static int listed(const cJSON *list, const char *name);

/* A JSON value is of the Python type name the catalogue gives. */
static int is_of_type(const cJSON *v, const char *type) {
  if (strcmp(type, "float") == 0) return cJSON_IsNumber(v);
  if (strcmp(type, "int") == 0) return cJSON_IsNumber(v) && v->valuedouble == floor(v->valuedouble);
  if (strcmp(type, "bool") == 0) return cJSON_IsBool(v);
  if (strcmp(type, "string") == 0) return cJSON_IsString(v);
  if (strcmp(type, "list") == 0) return cJSON_IsArray(v);
  if (strcmp(type, "dict") == 0) return cJSON_IsObject(v);
  ck_abort_msg("the catalogue names a type the walker does not know: %s", type);
  return 0;
}

/* ---------------------------------------------------- the description */

START_TEST(test_description_matches_registry) {
  int n = morsim_type_count();
  ck_assert_int_eq(cJSON_GetArraySize(get(catalogue, "types")), n);
  static const char *const kinds[] = {"robot", "sensor", "actuator"};
  for (int i = 0; i < n; i++) {
    const cJSON *t = type_desc(i);
    ck_assert_str_eq(str_of(t, "name"), morsim_type_name(i));
    int kind = morsim_type_kind(i);
    ck_assert_int_ge(kind, 0);
    ck_assert_int_le(kind, 2);
    ck_assert_str_eq(str_of(t, "kind"), kinds[kind]);
    /* morsim_type_describe writes the same object, and says its length */
    int len = morsim_type_describe(i, NULL, 0);
    ck_assert_int_gt(len, 0);
    char *buf = malloc((size_t)len + 1);
    ck_assert_ptr_nonnull(buf);
    ck_assert_int_eq(morsim_type_describe(i, buf, (size_t)len), MORSIM_ESHORT);
    ck_assert_int_eq(morsim_type_describe(i, buf, (size_t)len + 1), len);
    cJSON *one = us_json_loads(buf, strlen(buf));
    ck_assert_msg(one != NULL, "morsim_type_describe(%d) is not JSON", i);
    ck_assert_msg(us_json_equal(one, t), "morsim_type_describe(%d) differs from the catalogue",
                  i);
    cJSON_Delete(one);
    free(buf);
  }
  ck_assert_int_eq(morsim_type_describe(n, NULL, 0), MORSIM_EINVAL);
  ck_assert_int_eq(morsim_type_describe(-1, NULL, 0), MORSIM_EINVAL);
}
END_TEST

/* ---------------------------------------------------------- properties */

/* `got` (get_properties' [value, type, doc, attribute] or
 * get_configurations' value) matches described property `p`'s default. */
static void check_default(const char *type, const cJSON *p, const cJSON *value) {
  const char *name = str_of(p, "name");
  const cJSON *def = get(p, "default");
  ck_assert_msg(value != NULL, "%s: property %s has no value", type, name);
  /* the default itself may have a type of its own, as MORSE's Ignore
   * ([] for a string property) */
  ck_assert_msg(is_of_type(value, str_of(p, "type")) || cJSON_Compare(value, def, 1),
                "%s: property %s is not a %s", type, name, str_of(p, "type"));
  if (cJSON_IsNumber(def)) {
    ck_assert_msg(cJSON_IsNumber(value) && value->valuedouble == def->valuedouble,
                  "%s: property %s = %s, default %.17g", type, name, cJSON_PrintUnformatted(value),
                  def->valuedouble);
  } else {
    ck_assert_msg(cJSON_Compare(value, def, 1), "%s: property %s = %s, default %s", type, name,
                  cJSON_PrintUnformatted(value), cJSON_PrintUnformatted(def));
  }
}

START_TEST(test_properties_have_their_defaults) {
  scene s = scene_new(_i, NULL);
  scene_start(&s);
  const cJSON *props = get(s.desc, "properties");
  ck_assert_msg(cJSON_IsArray(props), "%s: no properties array", s.type);

  cJSON *answer = call_json(&s, "get_properties", NULL);
  us_keys_exactly(answer, "properties");
  const cJSON *got = get(answer, "properties");
  ck_assert_msg(cJSON_GetArraySize(got) == cJSON_GetArraySize(props),
                "%s: get_properties answers %d properties, the catalogue describes %d", s.type,
                cJSON_GetArraySize(got), cJSON_GetArraySize(props));
  const cJSON *g = got->child, *p;
  cJSON_ArrayForEach(p, props) {
    const char *name = str_of(p, "name");
    ck_assert_msg(g && g->string && strcmp(g->string, name) == 0,
                  "%s: get_properties has %s where the catalogue has %s", s.type,
                  g && g->string ? g->string : "nothing", name);
    ck_assert_msg(cJSON_IsArray(g) && cJSON_GetArraySize(g) == 4,
                  "%s: property %s is not [value, type, doc, attribute]", s.type, name);
    check_default(s.type, p, cJSON_GetArrayItem(g, 0));
    /* MORSE's declared type text where it is not the Python type's */
    const char *shown = get(p, "morse_type") ? str_of(p, "morse_type") : str_of(p, "type");
    ck_assert_str_eq(cJSON_GetArrayItem(g, 1)->valuestring, shown);
    ck_assert_str_eq(cJSON_GetArrayItem(g, 2)->valuestring, str_of(p, "doc"));
    ck_assert_str_eq(cJSON_GetArrayItem(g, 3)->valuestring, str_of(p, "attribute"));
    g = g->next;
  }
  cJSON_Delete(answer);

  /* get_configurations: the same values, then the pose in the robot */
  answer = call_json(&s, "get_configurations", NULL);
  const cJSON *cfg = get(answer, "configurations");
  ck_assert_int_eq(cJSON_GetArraySize(cfg), cJSON_GetArraySize(props) + 1);
  g = cfg->child;
  cJSON_ArrayForEach(p, props) {
    ck_assert_str_eq(g->string, str_of(p, "name"));
    check_default(s.type, p, g);
    g = g->next;
  }
  ck_assert_str_eq(g->string, "object_to_robot");
  cJSON_Delete(answer);
  scene_free(&s);
}
END_TEST

/* ------------------------------------------------------------- records */

/* The record of `s` has exactly the described fields of `level` (NULL: no
 * levels), in order, each of its described type. (Not their defaults: a
 * type's init may set them, as Waypoint's sets its robot's position.) */
static void check_record(const scene *s, const char *record, const char *level) {
  cJSON *r = us_json_loads(record, strlen(record));
  ck_assert_msg(cJSON_IsObject(r), "%s: record '%s' is not an object", s->type, record);
  const cJSON *fields = get(s->desc, "fields"), *f, *g = r->child;
  int first = 1;
  cJSON_ArrayForEach(f, fields) {
    const char *name = str_of(f, "name");
    /* "levels": the levels the field belongs to, [] for all ("level" says
     * the same as one text, null for all) */
    const cJSON *fl = get(f, "levels");
    ck_assert_msg(cJSON_IsArray(fl), "%s: field %s has no levels array", s->type, name);
    int nl = cJSON_GetArraySize(fl);
    ck_assert_msg(cJSON_IsNull(get(f, "level")) == (nl == 0),
                  "%s: field %s's level and levels disagree", s->type, name);
    if (first && strcmp(s->kind, "sensor") == 0)
      ck_assert_msg(strcmp(name, "timestamp") == 0 && nl == 0,
                    "%s: a sensor's first field is %s, not timestamp", s->type, name);
    first = 0;
    if (nl > 0) {
      ck_assert_msg(level != NULL, "%s: field %s has levels but the type has none", s->type,
                    name);
      int in = 0;
      const cJSON *l;
      cJSON_ArrayForEach(l, fl) {
        ck_assert_msg(cJSON_IsString(l), "%s: field %s has a level that is not a name", s->type,
                      name);
        ck_assert_msg(listed(get(s->desc, "levels"), l->valuestring),
                      "%s: field %s's level %s is not one of the type's", s->type, name,
                      l->valuestring);
        in |= strcmp(l->valuestring, level) == 0;
      }
      if (!in) continue;
    }
    ck_assert_msg(g && g->string && strcmp(g->string, name) == 0,
                  "%s (level %s): record has %s where the catalogue has %s: %s", s->type,
                  level ? level : "-", g && g->string ? g->string : "nothing", name, record);
    ck_assert_msg(is_of_type(g, str_of(f, "type")), "%s: field %s = %s is not a %s", s->type,
                  name, cJSON_PrintUnformatted(g), str_of(f, "type"));
    const cJSON *range = get(f, "range");
    if (range) {
      double def = get(f, "default")->valuedouble;
      ck_assert_msg(def >= cJSON_GetArrayItem(range, 0)->valuedouble &&
                        def <= cJSON_GetArrayItem(range, 1)->valuedouble,
                    "%s: field %s's default %g is outside its range", s->type, name, def);
    }
    g = g->next;
  }
  ck_assert_msg(g == NULL, "%s (level %s): record has %s, which the catalogue does not describe",
                s->type, level ? level : "-", g ? g->string : "");
  cJSON_Delete(r);
}

/* The record of the scene, checked both ways it can be read. */
static void check_records(scene *s, const char *level) {
  ck_assert_int_eq(morsim_world_step(s->w, 2), 0);
  static char record[1 << 20]; /* a SickLDMRS's 1604 rays take 85 kB */
  int n = morsim_component_get_data(s->w, s->obj, record, sizeof record);
  if (strcmp(s->kind, "robot") == 0) {
    /* robots have no record of their own */
    ck_assert_int_eq(cJSON_GetArraySize(get(s->desc, "fields")), 0);
    return;
  }
  ck_assert_msg(n > 0, "%s: morsim_component_get_data = %d (%s)", s->type, n,
                morsim_world_errmsg(s->w));
  check_record(s, record, level);
  if (strcmp(s->kind, "sensor") == 0) {
    /* get_local_data answers the same record (sensors only, §3.5) */
    const char *a = call(s, "get_local_data", NULL);
    static char expected[(1 << 20) + 32];
    snprintf(expected, sizeof expected, "1 SUCCESS %s\n", record);
    ck_assert_str_eq(a, expected);
  }
}

START_TEST(test_record_fields_in_order) {
  const cJSON *desc = type_desc(_i), *levels = get(desc, "levels"), *def = get(desc, "default_level");
  ck_assert_msg(cJSON_IsArray(levels), "%s: no levels array", str_of(desc, "name"));
  if (cJSON_GetArraySize(levels) == 0) {
    ck_assert(cJSON_IsNull(def));
    scene s = scene_new(_i, NULL);
    scene_start(&s);
    check_records(&s, NULL);
    scene_free(&s);
    /* a type without levels has none to set */
    s = scene_new(_i, NULL);
    ck_assert_int_eq(morsim_component_set_level(s.w, s.obj, "default"), MORSIM_EINVAL);
    scene_free(&s);
    return;
  }
  /* the default level is the first, and what a component gets unasked */
  ck_assert_str_eq(def->valuestring, cJSON_GetArrayItem(levels, 0)->valuestring);
  scene s = scene_new(_i, NULL);
  scene_start(&s);
  check_records(&s, def->valuestring);
  scene_free(&s);
  const cJSON *l;
  cJSON_ArrayForEach(l, levels) {
    s = scene_new(_i, l->valuestring);
    scene_start(&s);
    check_records(&s, l->valuestring);
    scene_free(&s);
  }
  s = scene_new(_i, NULL);
  ck_assert_int_eq(morsim_component_set_level(s.w, s.obj, "no such level"), MORSIM_EINVAL);
  scene_free(&s);
}
END_TEST

/* ------------------------------------------------------------ services */

/* A service's parameter counts: what Python's TypeError counts (with
 * `self`) is these plus one. */
typedef struct arity {
  int required, total;
  char names[512]; /* the required ones as CPython lists them: 'a', 'b', and 'c' */
} arity;

static void add_name(arity *a, const char *name, int i, int n) {
  size_t l = strlen(a->names);
  const char *sep = i == 0 ? "" : n == 2 ? " and " : i == n - 1 ? ", and " : ", ";
  snprintf(a->names + l, sizeof a->names - l, "%s'%s'", sep, name);
}

static arity arity_of(const cJSON *params) {
  arity a = {0};
  const cJSON *p;
  cJSON_ArrayForEach(p, params) {
    a.total++;
    if (cJSON_IsTrue(get(p, "required"))) a.required++;
  }
  int i = 0;
  cJSON_ArrayForEach(p, params) {
    if (cJSON_IsTrue(get(p, "required"))) add_name(&a, str_of(p, "name"), i++, a.required);
  }
  return a;
}

/* The services every object with a service interface has (§3.5), with
 * their parameters as the described ones are written. */
static const char *const generic_services[] = {"get_configurations", "get_local_data",
                                               "get_properties", "set_property"};

static arity generic_arity(const char *service) {
  arity a = {0};
  if (strcmp(service, "set_property") == 0) {
    a.required = a.total = 2;
    snprintf(a.names, sizeof a.names, "'prop_name' and 'prop_val'");
  }
  return a;
}

/* One parameter too many, and none at all, answered in MORSE's words. */
static void check_arity(const scene *s, const char *svc, arity a) {
  char params[512] = "[", expected[2048];
  for (int k = 0; k <= a.total; k++) strcat(params, k ? ", 0" : "0");
  strcat(params, "]");
  if (a.required == a.total)
    snprintf(expected, sizeof expected,
             "1 FAILED \"Socket service manager: wrong # of parameters for service %s. %s() takes "
             "%d positional argument%s but %d were given\"\n",
             svc, svc, a.total + 1, a.total + 1 == 1 ? "" : "s", a.total + 2);
  else
    snprintf(expected, sizeof expected,
             "1 FAILED \"Socket service manager: wrong # of parameters for service %s. %s() takes "
             "from %d to %d positional arguments but %d were given\"\n",
             svc, svc, a.required + 1, a.total + 1, a.total + 2);
  const char *got = call(s, svc, params);
  ck_assert_msg(strcmp(got, expected) == 0, "%s.%s %s\n  got      %s  expected %s", s->type, svc,
                params, got, expected);
  if (a.required == 0) return;
  snprintf(expected, sizeof expected,
           "1 FAILED \"Socket service manager: parameters expected for service %s! %s() missing "
           "%d required positional argument%s: %s\"\n",
           svc, svc, a.required, a.required == 1 ? "" : "s", a.names);
  got = call(s, svc, NULL);
  ck_assert_msg(strcmp(got, expected) == 0, "%s.%s\n  got      %s  expected %s", s->type, svc,
                got, expected);
}

/* The object's services as `simulation details` lists them. */
static cJSON *details_services(const scene *s) {
  cJSON *d = us_req_json(s->w, "d", "d simulation details");
  const cJSON *robot = cJSON_GetArrayItem(get(d, "robots"), 0), *list = NULL;
  if (strcmp(s->obj, "robot") == 0) {
    list = get(robot, "services");
  } else {
    list = get(get(get(robot, "components"), s->obj), "services");
  }
  ck_assert_msg(cJSON_IsArray(list), "%s: details lists no services for %s", s->type, s->obj);
  cJSON *copy = cJSON_Duplicate(list, 1);
  cJSON_Delete(d);
  return copy;
}

static int listed(const cJSON *list, const char *name) {
  const cJSON *e;
  cJSON_ArrayForEach(e, list) if (cJSON_IsString(e) && strcmp(e->valuestring, name) == 0) return 1;
  return 0;
}

START_TEST(test_services_answer_arity_errors) {
  scene s = scene_new(_i, NULL);
  scene_start(&s);
  cJSON *registered = details_services(&s);
  const cJSON *own = get(s.desc, "services"), *svc;
  int is_sensor = strcmp(s.kind, "sensor") == 0;
  int expected = 0;
  cJSON_ArrayForEach(svc, own) {
    const char *name = str_of(svc, "name");
    ck_assert_msg(listed(registered, name), "%s: described service %s is not registered", s.type,
                  name);
    expected++;
    check_arity(&s, name, arity_of(get(svc, "params")));
  }
  for (size_t k = 0; k < sizeof generic_services / sizeof generic_services[0]; k++) {
    const char *name = generic_services[k];
    /* get_local_data is the sensors' only (§3.5) */
    if (strcmp(name, "get_local_data") == 0 && !is_sensor) {
      ck_assert_msg(!listed(registered, name), "%s: a %s has get_local_data", s.type, s.kind);
      continue;
    }
    ck_assert_msg(listed(registered, name), "%s: %s is not registered", s.type, name);
    expected++;
    check_arity(&s, name, generic_arity(name));
  }
  ck_assert_msg(cJSON_GetArraySize(registered) == expected,
                "%s: details lists %d services, the catalogue and §3.5 give %d: %s", s.type,
                cJSON_GetArraySize(registered), expected, cJSON_PrintUnformatted(registered));
  cJSON_Delete(registered);
  scene_free(&s);
}
END_TEST

/* -------------------------------------------------------------- ranges */

/* The value property `name` holds now, from get_properties. */
static cJSON *property_now(const scene *s, const char *name) {
  cJSON *a = call_json(s, "get_properties", NULL);
  cJSON *v = cJSON_Duplicate(cJSON_GetArrayItem(get(get(a, "properties"), name), 0), 1);
  cJSON_Delete(a);
  ck_assert_ptr_nonnull(v);
  return v;
}

/* set_property [name, json] is taken (and then held) or refused (and the
 * value left as it was); morsim_object_set_property agrees before start. */
static void try_value(int type_index, const char *name, const char *json, int taken) {
  scene before = scene_new(type_index, NULL);
  int rc = morsim_object_set_property(before.w, before.obj, name, json);
  if (taken)
    ck_assert_msg(rc == 0, "%s: morsim_object_set_property(%s, %s) = %s (%s)", before.type, name,
                  json, morsim_err_name(rc), morsim_world_errmsg(before.w));
  else
    ck_assert_msg(rc == MORSIM_ERANGE || rc == MORSIM_EINVAL,
                  "%s: morsim_object_set_property(%s, %s) = %s, expected a refusal", before.type,
                  name, json, morsim_err_name(rc));
  scene_free(&before);

  scene s = scene_new(type_index, NULL);
  scene_start(&s);
  cJSON *old = property_now(&s, name);
  char params[512];
  snprintf(params, sizeof params, "[\"%s\", %s]", name, json);
  /* A copy, as large as an answer can be (the call's buffer is reused). */
  char *a = strdup(call(&s, "set_property", params));
  ck_assert_ptr_nonnull(a);
  cJSON *now = property_now(&s, name), *want = cJSON_Parse(json);
  if (taken) {
    ck_assert_msg(strcmp(a, "1 SUCCESS\n") == 0, "%s: set_property %s answered %s", s.type, params,
                  a);
    ck_assert_msg(cJSON_Compare(now, want, 1), "%s: %s is %s after set_property %s", s.type, name,
                  cJSON_PrintUnformatted(now), json);
  } else {
    ck_assert_msg(strncmp(a, "1 FAILED \"", 10) == 0, "%s: set_property %s answered %s", s.type,
                  params, a);
    ck_assert_msg(cJSON_Compare(now, old, 1), "%s: %s changed to %s on a refused set_property",
                  s.type, name, cJSON_PrintUnformatted(now));
  }
  free(a);
  cJSON_Delete(old);
  cJSON_Delete(now);
  cJSON_Delete(want);
  scene_free(&s);
}

START_TEST(test_set_property_honours_ranges) {
  const cJSON *desc = type_desc(_i), *p;
  cJSON_ArrayForEach(p, get(desc, "properties")) {
    const char *name = str_of(p, "name"), *type = str_of(p, "type");
    const cJSON *range = get(p, "range"), *maxlen = get(p, "max_length");
    char json[1024];
    if (range) {
      ck_assert_msg(cJSON_IsArray(range) && cJSON_GetArraySize(range) == 2, "%s: bad range",
                    name);
      double lo = cJSON_GetArrayItem(range, 0)->valuedouble;
      double hi = cJSON_GetArrayItem(range, 1)->valuedouble;
      ck_assert_msg(lo < hi, "%s: range [%g, %g] is empty", name, lo, hi);
      double def = get(p, "default")->valuedouble;
      ck_assert_msg(def >= lo && def <= hi, "%s: default %g is outside its range [%g, %g]", name,
                    def, lo, hi);
      int is_int = strcmp(type, "int") == 0;
      double below = is_int ? lo - 1 : nextafter(lo, -INFINITY);
      double above = is_int ? hi + 1 : nextafter(hi, INFINITY);
      snprintf(json, sizeof json, "%.17g", lo);
      try_value(_i, name, json, 1);
      snprintf(json, sizeof json, "%.17g", hi);
      try_value(_i, name, json, 1);
      snprintf(json, sizeof json, "%.17g", below);
      try_value(_i, name, json, 0);
      snprintf(json, sizeof json, "%.17g", above);
      try_value(_i, name, json, 0);
    }
    if (maxlen) {
      int n = (int)maxlen->valuedouble;
      ck_assert_int_gt(n, 0);
      ck_assert_int_lt(n, (int)sizeof json - 4);
      /* the default is a value of the property, so its first letter is
       * one the property can take, repeated */
      const cJSON *dv = get(p, "default");
      const char *def = cJSON_IsString(dv) ? dv->valuestring : "";
      char c = def[0] ? def[0] : 'a';
      json[0] = '"';
      memset(json + 1, c, (size_t)n);
      json[n + 1] = '"';
      json[n + 2] = '\0';
      try_value(_i, name, json, 1);
      memmove(json + 2, json + 1, (size_t)n + 2);
      json[1] = c;
      try_value(_i, name, json, 0);
    }
  }
}
END_TEST

/* ----------------------------------------------------------- modifiers */

/* The catalogue's modifiers that name type `type`. */
static int applies(const cJSON *m, const char *type) {
  const cJSON *t;
  cJSON_ArrayForEach(t, get(m, "types")) if (strcmp(t->valuestring, type) == 0) return 1;
  return 0;
}

/* morsim_component_add_modifier on a fresh scene of type `i`. */
static int try_modifier(int i, const char *name, const char *params) {
  scene s = scene_new(i, NULL);
  int rc = morsim_component_add_modifier(s.w, s.obj, name, params);
  scene_free(&s);
  return rc;
}

START_TEST(test_modifiers_apply_where_described) {
  const cJSON *desc = type_desc(_i), *mods = get(catalogue, "modifiers"), *m, *n;
  const char *type = str_of(desc, "name");
  const cJSON *names = get(desc, "modifiers");
  ck_assert_msg(cJSON_IsArray(names), "%s: no modifiers array", type);
  /* the type's list is the modifiers whose types name it */
  cJSON_ArrayForEach(n, names) {
    int found = 0;
    cJSON_ArrayForEach(m, mods) found |= strcmp(str_of(m, "name"), n->valuestring) == 0 && applies(m, type);
    ck_assert_msg(found, "%s lists modifier %s, which no modifier of that name applies to", type,
                  n->valuestring);
  }
  cJSON_ArrayForEach(m, mods) {
    const char *name = str_of(m, "name");
    if (!applies(m, type)) {
      if (!listed(names, name))
        ck_assert_msg(try_modifier(_i, name, NULL) == MORSIM_EINVAL,
                      "%s takes modifier %s, which the catalogue does not give it", type, name);
      continue;
    }
    ck_assert_msg(listed(names, name), "%s: modifier %s applies to it but is not listed", type,
                  name);
    /* taken with its defaults; the record keeps the described layout */
    scene s = scene_new(_i, NULL);
    ck_assert_msg(morsim_component_add_modifier(s.w, s.obj, name, NULL) == 0, "%s alter(%s): %s",
                  type, name, morsim_world_errmsg(s.w));
    scene_start(&s);
    const cJSON *dl = get(desc, "default_level");
    check_records(&s, cJSON_IsString(dl) ? dl->valuestring : NULL);
    scene_free(&s);
    /* an unknown parameter is refused by name */
    ck_assert_int_eq(try_modifier(_i, name, "{\"no_such_parameter\": 1}"), MORSIM_ENOPROP);
    /* ranges, as for properties: the limits taken, just outside refused */
    const cJSON *p;
    cJSON_ArrayForEach(p, get(m, "params")) {
      const cJSON *range = get(p, "range");
      if (!range) continue;
      const char *pname = str_of(p, "name");
      double lo = cJSON_GetArrayItem(range, 0)->valuedouble;
      double hi = cJSON_GetArrayItem(range, 1)->valuedouble;
      double def = get(p, "default")->valuedouble;
      ck_assert_msg(def >= lo && def <= hi, "%s.%s: default %g outside [%g, %g]", name, pname, def,
                    lo, hi);
      int is_int = strcmp(str_of(p, "type"), "int") == 0;
      const double values[] = {lo, hi, is_int ? lo - 1 : nextafter(lo, -INFINITY),
                               is_int ? hi + 1 : nextafter(hi, INFINITY)};
      for (int k = 0; k < 4; k++) {
        char json[128];
        snprintf(json, sizeof json, "{\"%s\": %.17g}", pname, values[k]);
        int rc = try_modifier(_i, name, json);
        ck_assert_msg(rc == (k < 2 ? 0 : MORSIM_ERANGE), "%s alter(%s, %s) = %s", type, name, json,
                      morsim_err_name(rc));
      }
    }
  }
}
END_TEST

/* --------------------------------------------------------------- robots */

static const cJSON *property_desc(const cJSON *desc, const char *name) {
  const cJSON *p;
  cJSON_ArrayForEach(p, get(desc, "properties")) if (strcmp(str_of(p, "name"), name) == 0) return p;
  return NULL;
}

START_TEST(test_robot_body_as_described) {
  const cJSON *desc = type_desc(_i);
  if (strcmp(str_of(desc, "kind"), "robot") != 0) return;
  const char *type = str_of(desc, "name");
  const cJSON *body = get(desc, "robot");
  ck_assert_msg(cJSON_IsObject(body), "%s: no robot description", type);
  /* MORSE's Robot properties say what the body does */
  const cJSON *ground = property_desc(desc, "GroundRobot"), *nograv = property_desc(desc, "NoGravity");
  ck_assert_msg(ground && nograv, "%s: GroundRobot and NoGravity are not among its properties",
                type);
  ck_assert_int_eq(cJSON_IsTrue(get(ground, "default")), cJSON_IsTrue(get(body, "ground_robot")));
  ck_assert_int_eq(cJSON_IsTrue(get(nograv, "default")), cJSON_IsTrue(get(body, "no_gravity")));

  /* it rests at its rest height with its described mass */
  scene s = scene_new(_i, NULL);
  scene_start(&s);
  ck_assert_int_eq(morsim_world_step(s.w, 60), 0);
  morsim_pose p;
  ck_assert_int_eq(morsim_object_get_pose(s.w, "robot", &p), 0);
  double rest = get(body, "rest_height")->valuedouble;
  if (!cJSON_IsTrue(get(body, "no_gravity")))
    ck_assert_msg(fabs(p.z - rest) < 0.005, "%s rests at z = %.4f, described %.4f", type, p.z,
                  rest);
  morsim__object *o = morsim__world_find(s.w, "robot");
  ck_assert_ptr_nonnull(o);
  if (cJSON_IsFalse(get(body, "body"))) { /* FakeRobot: no body, no physics */
    ck_assert_ptr_null(o->body);
  } else {
    ck_assert_ptr_nonnull(o->body);
    ck_assert_double_eq(morsim__body_mass(o->body), get(body, "mass")->valuedouble);
  }
  scene_free(&s);

  /* mass and friction (builder properties) honour their ranges */
  static const char *const keys[] = {"mass", "friction"};
  for (int k = 0; k < 2; k++) {
    char rkey[32];
    snprintf(rkey, sizeof rkey, "%s_range", keys[k]);
    const cJSON *range = get(body, rkey);
    ck_assert_msg(cJSON_IsArray(range), "%s: no %s", type, rkey);
    double lo = cJSON_GetArrayItem(range, 0)->valuedouble;
    double hi = cJSON_GetArrayItem(range, 1)->valuedouble;
    double def = get(body, keys[k])->valuedouble;
    ck_assert_msg(lo <= def && def <= hi, "%s: %s %g outside [%g, %g]", type, keys[k], def, lo, hi);
    const double values[] = {lo, hi, nextafter(lo, -INFINITY), nextafter(hi, INFINITY)};
    for (int v = 0; v < 4; v++) {
      char json[64];
      snprintf(json, sizeof json, "%.17g", values[v]);
      s = scene_new(_i, NULL);
      int rc = morsim_object_set_property(s.w, "robot", keys[k], json);
      ck_assert_msg(rc == (v < 2 ? 0 : MORSIM_ERANGE), "%s: %s = %s gives %s", type, keys[k],
                    json, morsim_err_name(rc));
      if (v < 2 && k == 0 && values[v] > 0 && !cJSON_IsFalse(get(body, "body"))) {
        /* and the body is built with it */
        scene_start(&s);
        o = morsim__world_find(s.w, "robot");
        ck_assert_double_eq(morsim__body_mass(o->body), values[v]);
      }
      scene_free(&s);
    }
  }
}
END_TEST

static Suite *catalogue_suite(void) {
  Suite *s = suite_create("catalogue");
  int n = morsim_type_count();
  TCase *tc = tcase_create("walk");
  tcase_add_unchecked_fixture(tc, load_catalogue, free_catalogue);
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_description_matches_registry);
  tcase_add_loop_test(tc, test_properties_have_their_defaults, 0, n);
  tcase_add_loop_test(tc, test_record_fields_in_order, 0, n);
  tcase_add_loop_test(tc, test_services_answer_arity_errors, 0, n);
  tcase_add_loop_test(tc, test_set_property_honours_ranges, 0, n);
  tcase_add_loop_test(tc, test_modifiers_apply_where_described, 0, n);
  tcase_add_loop_test(tc, test_robot_body_as_described, 0, n);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(catalogue_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
