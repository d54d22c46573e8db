/* Drag: the fluid resistance on the robot, -sign(v) * v^2 * DragCoeff on
 * each axis of its own frame, from its velocity in that frame, every tick
 * (MORSE actuators/drag.py, reference §4.2). It takes no input: MORSE's
 * builder marks it unexportable, and an add_stream on it aborts the
 * builder (bindings/python/morsim/catalogue.py, UNEXPORTABLE).
 *
 * MORSE's add_property calls lost a comma between the type and the doc,
 * so its get_properties shows the two run together as the type and the
 * default doc; so does morsim's. */
#include <math.h>

#include "components/component.h"

typedef struct drag_state {
  double coeff[3];
} drag_state;

static const morsim__field drag_props[] = {
    MORSIM__P(drag_state, coeff[0], "DragCoeffX", MORSIM__F_DOUBLE, .def = 0.09, .unit = "kg/m",
              .attr = "_drag_coeff_x",
              .pytype = "floatAn aggregated value to scale the drag force on X robot axis",
              .doc = "(no documentation available yet)"),
    MORSIM__P(drag_state, coeff[1], "DragCoeffY", MORSIM__F_DOUBLE, .def = 0.09, .unit = "kg/m",
              .attr = "_drag_coeff_y",
              .pytype = "floatAn aggregated value to scale the drag force on Y robot axis",
              .doc = "(no documentation available yet)"),
    MORSIM__P(drag_state, coeff[2], "DragCoeffZ", MORSIM__F_DOUBLE, .def = 0.5, .unit = "kg/m",
              .attr = "_drag_coeff_z",
              .pytype = "floatAn aggregated value to scale the drag force on Z robot axis",
              .doc = "(no documentation available yet)"),
};

static void drag_tick(morsim__object *self, morsim__ctx *ctx) {
  drag_state *s = MORSIM__STATE(self, drag_state);
  morsim__object *robot = self->robot;
  if (!robot || !robot->body) return;
  morsim__xform r;
  morsim__object_world_xform(robot, &r);
  double vw[3], aw[3], v[3], drag[3], fw[3];
  morsim__object_velocity(robot, vw, aw);
  morsim__rotate_inv(r.R, vw, v);
  for (int i = 0; i < 3; i++) drag[i] = -copysign(1.0, v[i]) * v[i] * v[i] * s->coeff[i];
  morsim__rotate(r.R, drag, fw);
  morsim__robot_apply_force(self, ctx, fw, NULL);
}

const morsim__type morsim__type_drag = {
    .name = "Drag",
    .kind = MORSIM_KIND_ACTUATOR,
    .state_size = sizeof(drag_state),
    MORSIM__PROPS(drag_props),
    .frequency = 60.0,
    .tick = drag_tick,
};
