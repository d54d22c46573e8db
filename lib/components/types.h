/*
 * Every component type morsim implements, one row each: MORSIM__TYPE(id)
 * names the `const morsim__type morsim__type_<id>` that the type's own file
 * (lib/components/<id>.c) defines. The registry (registry.c) and everything
 * that describes it (describe.c, morsim_types_json) are built from these
 * rows; adding a type is its file plus one row here.
 *
 * No include guard: the includer defines MORSIM__TYPE, includes this file,
 * then undefines it. The order is the registry's index order.
 */
MORSIM__TYPE(atrv)
MORSIM__TYPE(victim)
MORSIM__TYPE(pioneer3dx)
MORSIM__TYPE(b21)
MORSIM__TYPE(segwayrmp400)
MORSIM__TYPE(morsy)
MORSIM__TYPE(jido)
MORSIM__TYPE(patrolbot)
MORSIM__TYPE(fakerobot)
MORSIM__TYPE(pose)
MORSIM__TYPE(collision)
MORSIM__TYPE(search_and_rescue)
MORSIM__TYPE(ptu_posture)
MORSIM__TYPE(armature_pose)
MORSIM__TYPE(laser_scanner)
MORSIM__TYPE(sick)
MORSIM__TYPE(hokuyo)
MORSIM__TYPE(sick_ldmrs)
MORSIM__TYPE(infrared)
MORSIM__TYPE(proximity)
MORSIM__TYPE(radar_altimeter)
MORSIM__TYPE(motion_vw)
MORSIM__TYPE(motion_vw_diff)
MORSIM__TYPE(waypoint)
MORSIM__TYPE(clock)
MORSIM__TYPE(motion_xyw)
MORSIM__TYPE(destination)
MORSIM__TYPE(teleport)
MORSIM__TYPE(orientation)
MORSIM__TYPE(force_torque)
MORSIM__TYPE(external_force)
MORSIM__TYPE(drag)
MORSIM__TYPE(ptu)
MORSIM__TYPE(armature)
MORSIM__TYPE(gripper)
