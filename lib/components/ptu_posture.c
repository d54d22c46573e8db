/* PTUPosture: the pan and tilt of the PTU it is mounted on (MORSE
 * sensors/ptu_posture.py, reference §4.1), relative to the unit's base.
 * One mounted elsewhere reads 0, as MORSE's (which logged it at start). */
#include "components/joints.h"

typedef struct ptu_posture_state {
  double pan, tilt;
} ptu_posture_state;

static const morsim__field ptu_posture_fields[] = {
    MORSIM__F(ptu_posture_state, pan, MORSIM__F_DOUBLE, .unit = "rad",
              .doc = "pan value, in radians"),
    MORSIM__F(ptu_posture_state, tilt, MORSIM__F_DOUBLE, .unit = "rad",
              .doc = "tilt value, in radians"),
};

static void ptu_posture_tick(morsim__object *self, morsim__ctx *ctx) {
  ptu_posture_state *s = MORSIM__STATE(self, ptu_posture_state);
  const morsim__object *ptu = morsim__mount_of_type(self, &morsim__type_ptu);
  if (!ptu) return; /* as MORSE's: the record stays at 0 */
  morsim__ptu_pan_tilt(ptu, &s->pan, &s->tilt);
}

const morsim__type morsim__type_ptu_posture = {
    .name = "PTUPosture",
    .kind = MORSIM_KIND_SENSOR,
    .state_size = sizeof(ptu_posture_state),
    MORSIM__FIELDS(ptu_posture_fields),
    .frequency = 60.0,
    .tick = ptu_posture_tick,
};
