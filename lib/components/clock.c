/* Clock: the robot's time, and nothing else (reference §4.1: MORSE's
 * sensors/clock.py publishes only `timestamp`, which every sensor's record
 * carries first). */
#include "components/component.h"

const morsim__type morsim__type_clock = {
    .name = "Clock",
    .kind = MORSIM_KIND_SENSOR,
    .frequency = 60.0,
};
