/* Services every component with a service interface has (reference §3.5). */
#include <string.h>

#include "services/services.h"

static morsim__call_status get_properties(morsim__call *c, morsim__object *o, const morsim__arg *a) {
  morsim__jw *jw = &c->result;
  morsim__jw_object_begin(jw);
  morsim__jw_key(jw, "properties");
  morsim__jw_object_begin(jw);
  for (int i = 0; i < morsim__type_nprops(o->type); i++) {
    const morsim__field *f = morsim__type_prop(o->type, i);
    if (f->builder_only) continue; /* not one of MORSE's properties */
    morsim__jw_key(jw, f->name);
    morsim__jw_array_begin(jw);
    morsim__field_write(jw, f, o->state);
    morsim__jw_string(jw, f->pytype ? f->pytype : morsim__ftype_name(f->type));
    morsim__jw_string(jw, f->doc ? f->doc : "");
    morsim__jw_string(jw, f->attr ? f->attr : f->name);
    morsim__jw_array_end(jw);
  }
  morsim__jw_object_end(jw);
  morsim__jw_object_end(jw);
  return MORSIM__CALL_DONE;
}

static morsim__call_status set_property(morsim__call *c, morsim__object *o, const morsim__arg *a) {
  /* MORSE did setattr with no type check; we refuse a wrong type. */
  return morsim__object_set_property(o, a[0].str, a[1].json, c->error) < 0 ? MORSIM__CALL_FAILED
                                                                         : MORSIM__CALL_DONE;
}

static morsim__call_status get_configurations(morsim__call *c, morsim__object *o,
                                              const morsim__arg *a) {
  morsim__jw *jw = &c->result;
  morsim__jw_object_begin(jw);
  morsim__jw_key(jw, "configurations");
  morsim__jw_object_begin(jw);
  for (int i = 0; i < morsim__type_nprops(o->type); i++) {
    const morsim__field *f = morsim__type_prop(o->type, i);
    if (f->builder_only) continue;
    morsim__jw_key(jw, f->name);
    morsim__field_write(jw, f, o->state);
  }
  /* MORSE crashed here on robots; a robot's pose in itself is the identity. */
  morsim__xform rel;
  if (o->robot) {
    rel = *morsim__object_local(o);
  } else {
    morsim__xform_identity(&rel);
  }
  morsim__jw_key(jw, "object_to_robot");
  morsim__jw_object_begin(jw);
  morsim__jw_key(jw, "rotation");
  morsim__jw_array_begin(jw);
  for (int r = 0; r < 3; r++) morsim__jw_vec(jw, &rel.R[r * 3], 3);
  morsim__jw_array_end(jw);
  morsim__jw_key(jw, "translation");
  morsim__jw_vec(jw, rel.p, 3);
  morsim__jw_object_end(jw);
  morsim__jw_object_end(jw);
  morsim__jw_object_end(jw);
  return MORSIM__CALL_DONE;
}

static morsim__call_status get_local_data(morsim__call *c, morsim__object *o, const morsim__arg *a) {
  morsim__object_encode(o, &c->result);
  return MORSIM__CALL_DONE;
}

static const morsim__param set_property_params[] = {
    {"prop_name", MORSIM__P_STRING, NULL},
    {"prop_val", MORSIM__P_ANY, NULL},
};

static const morsim__service component_services[] = {
    MORSIM__SERVICE_NOARGS("get_configurations", get_configurations),
    MORSIM__SERVICE_NOARGS("get_local_data", get_local_data),
    MORSIM__SERVICE_NOARGS("get_properties", get_properties),
    MORSIM__SERVICE("set_property", set_property, set_property_params, 0, MORSIM__POLICY_NONE),
};

const morsim__builtin morsim__svc_component = {.name = "component",
                                               MORSIM__SERVICES(component_services)};
