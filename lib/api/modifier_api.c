/* morsim_component_add_modifier: MORSE's alter(name, **kwargs) as a call
 * (the scene loader's `modifiers` key uses it too). */
#include <cjson/cJSON.h>
#include <string.h>

#include "api/api_internal.h"
#include "components/modifier.h"
#include "morsim/morsim.h"
#include "proto/jsonin.h"
#include "world/world.h"

int morsim_component_add_modifier(morsim_world *w, const char *name, const char *modifier,
                                  const char *json_params) {
  CHECK_CONFIG(w);
  morsim__object *o = name ? morsim__world_find(w, name) : NULL;
  if (!o)
    return morsim__world_fail(w, MORSIM_ENOENT, "no robot or component named '%s'",
                              name ? name : "(null)");
  if (!modifier) return morsim__world_fail(w, MORSIM_EINVAL, "modifier name for %s is NULL", name);
  cJSON *params = NULL;
  if (json_params) {
    morsim__json_error jerr;
    params = morsim__json_parse(json_params, strlen(json_params), &jerr);
    if (!params)
      return morsim__world_fail(w, MORSIM_EPARSE, "modifier %s of %s: parameters '%s' are not JSON (%s)",
                                modifier, name, json_params, jerr.what);
  }
  morsim__buf err = MORSIM__BUF_INIT;
  int rc = morsim__object_add_modifier(o, modifier, params, &err);
  if (rc < 0) morsim__world_fail(w, rc, "%s: %s", name, err.data ? err.data : "");
  morsim__buf_free(&err);
  cJSON_Delete(params);
  return rc;
}
