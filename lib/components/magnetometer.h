/*
 * The Earth's magnetic field at a sensor, shared by the Magnetometer and
 * the IMU (reference 4.1, MORSE's sensors/magnetometer.py MagnetoDriver):
 * the sensor's world position -> LTP -> geodetic (cxx/geodesy.h) -> the
 * World Magnetic Model 2015 (cxx/magnetic.h) north, east, down in nT, then
 * multiplied as a row vector by the sensor's world rotation (R^T v), as
 * MORSE did.
 *
 * Without a geodetic origin (no environment longitude and latitude)
 * MORSE's CoordinateConverter was None and the first tick crashed; morsim
 * puts the scene at geodesy.h's default origin instead (longitude 0,
 * latitude 0, altitude 0) and logs a warning once per sensor
 * (doc/compatibility.md). The frame is GPS's: components/geo.h's
 * morsim__ctx_geo_frame, with MORSE's single-precision origin.
 */
#ifndef MORSIM_COMPONENTS_MAGNETOMETER_H
#define MORSIM_COMPONENTS_MAGNETOMETER_H

#include "components/component.h"
#include "components/geo.h"

/* Today's date (UTC) as MORSE's _decimal_date made it: what a Magnetometer
 * without `date`, and every IMU, use (MORSE's MagnetoDriver default). Read
 * once, at the sensor's init. */
double morsim__magneto_today(void);

/* MORSE's MagnetoDriver.compute: the field at `pose` on `decimal_year`,
 * in nT, (north, east, down) times the pose's rotation. */
void morsim__magneto_compute(const morsim__geo_frame *f, double decimal_year,
                             const morsim__xform *pose, double out[3]);

#endif
