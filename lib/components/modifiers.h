/*
 * Every modifier morsim implements, one row each: MORSIM__MODIFIER(id)
 * names the `const morsim__modifier morsim__modifier_<id>` that the
 * modifier's own file (lib/components/<id>.c) defines. The registry
 * (modifier.c) and the catalogue's "modifiers" (describe.c) are built from
 * these rows; adding a modifier is its file plus one row here.
 *
 * No include guard: the includer defines MORSIM__MODIFIER, includes this
 * file, then undefines it. The order is the registry's index order.
 */
MORSIM__MODIFIER(pose_noise)
MORSIM__MODIFIER(pose_noise_alias)
MORSIM__MODIFIER(orientation_noise)
MORSIM__MODIFIER(orientation_noise_alias)
MORSIM__MODIFIER(position_noise)
MORSIM__MODIFIER(position_noise_alias)
MORSIM__MODIFIER(imu_noise)
MORSIM__MODIFIER(imu_noise_alias)
MORSIM__MODIFIER(velocity_noise)
MORSIM__MODIFIER(odometry_noise)
MORSIM__MODIFIER(meter_to_feet)
MORSIM__MODIFIER(feet_to_meter)
MORSIM__MODIFIER(ned_to)
MORSIM__MODIFIER(ned_from)
MORSIM__MODIFIER(ned_angles_to)
MORSIM__MODIFIER(ned_angles_from)
MORSIM__MODIFIER(ecef_to)
MORSIM__MODIFIER(ecef_from)
MORSIM__MODIFIER(geodetic_to)
MORSIM__MODIFIER(geodetic_from)
MORSIM__MODIFIER(geocentric_to)
MORSIM__MODIFIER(geocentric_from)
MORSIM__MODIFIER(utm_to)
MORSIM__MODIFIER(utm_from)
