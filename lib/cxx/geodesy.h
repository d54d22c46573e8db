/* Geodesy for the C layers: WGS-84 conversions through GeographicLib
 * (LocalCartesian, Geocentric, UTMUPS) behind this C interface.
 *
 * The frames are MORSE's (helpers/coordinates.py, CoordinateConverter):
 *  - world: the scene's frame (MORSE's "Blender" coordinates), metres;
 *  - LTP: the local tangent plane at the scene's origin, east, north, up,
 *    metres; the world is the LTP turned about the vertical by MORSE's
 *    angle against east (angle_against_north - 90 degrees; the world's X
 *    axis points east when the environment gives no angle_against_north);
 *  - geodetic: longitude, latitude in degrees and height above the
 *    ellipsoid in metres;
 *  - ECEF: Earth-centred, Earth-fixed, metres;
 *  - geocentric: longitude, geocentric latitude in degrees and the
 *    distance from the Earth's centre in metres (MORSE's geocentric
 *    modifier);
 *  - UTM/UPS: GeographicLib's zone, hemisphere, easting and northing.
 *
 * A frame is a plain value: the origin and the angle, with the origin's
 * ECEF position and the LTP rotation computed once by morsim__geo_frame_init. */
#ifndef MORSIM_CXX_GEODESY_H
#define MORSIM_CXX_GEODESY_H

#ifdef __cplusplus
extern "C" {
#endif

/* Where a scene without a geodetic origin is put on Earth (GPS raw and
 * extended levels, the geodetic modifiers, IMU and Magnetometer): MORSE
 * crashed or logged an error there. Longitude 0, latitude 0, altitude 0
 * (on the equator at the Greenwich meridian), the world's X axis east. */
#define MORSIM__GEO_DEFAULT_LONGITUDE 0.0
#define MORSIM__GEO_DEFAULT_LATITUDE 0.0
#define MORSIM__GEO_DEFAULT_ALTITUDE 0.0

typedef struct morsim__geo_frame {
  double longitude, latitude, altitude; /* the world origin: degrees, degrees, m */
  double angle_east;                    /* rad: the world's X axis against east, counterclockwise */
  double c, s;                          /* cos/sin of angle_east */
  double ecef0[3];                      /* the origin in ECEF, m */
  double R[9]; /* row-major, ENU -> ECEF: the columns are east, north and up in ECEF */
} morsim__geo_frame;

/* MORSE's CoordinateConverter for an origin (degrees, m) and its
 * angle_against_north in degrees, NaN when the environment has none (the
 * world's X axis is then east, as MORSE's angle_against_east = 0). */
void morsim__geo_frame_init(morsim__geo_frame *f, double longitude, double latitude,
                            double altitude, double angle_against_north_deg);

/* World <-> LTP (east, north, up): MORSE's blender_to_ltp / ltp_to_blender. */
void morsim__geo_world_to_ltp(const morsim__geo_frame *f, const double w[3], double ltp[3]);
void morsim__geo_ltp_to_world(const morsim__geo_frame *f, const double ltp[3], double w[3]);

/* World <-> geodetic: out = {longitude deg, latitude deg, height m}. */
void morsim__geo_world_to_geodetic(const morsim__geo_frame *f, const double w[3], double geo[3]);
void morsim__geo_geodetic_to_world(const morsim__geo_frame *f, const double geo[3], double w[3]);

/* World <-> ECEF (m). */
void morsim__geo_world_to_ecef(const morsim__geo_frame *f, const double w[3], double ecef[3]);
void morsim__geo_ecef_to_world(const morsim__geo_frame *f, const double ecef[3], double w[3]);

/* World <-> geocentric: {longitude deg, geocentric latitude deg, radius m}. */
void morsim__geo_world_to_geocentric(const morsim__geo_frame *f, const double w[3],
                                     double gc[3]);
void morsim__geo_geocentric_to_world(const morsim__geo_frame *f, const double gc[3],
                                     double w[3]);

/* The heading of a world yaw (rad) against geographic north, clockwise, in
 * [0, 2 pi): MORSE's angle_against_geographic_north. */
double morsim__geo_heading(const morsim__geo_frame *f, double yaw);

/* A direction given in the world frame (a velocity) in LTP (east, north,
 * up): the rotation only. */
void morsim__geo_world_dir_to_ltp(const morsim__geo_frame *f, const double w[3], double ltp[3]);

/* UTM/UPS (GeographicLib's UTMUPS): the standard zone of a point (1..60
 * UTM, 0 UPS), or -1 for a latitude outside [-90, 90]. */
int morsim__geo_utm_zone(double longitude, double latitude);
/* Geodetic (degrees) -> easting, northing (m) in `zone` (a zone from
 * morsim__geo_utm_zone; a neighbouring UTM zone is allowed) and the
 * hemisphere of the point (*northp = 1 north). 0, or -1 when the point
 * cannot be given in that zone (GeographicLib refuses it). */
int morsim__geo_utm_forward(double longitude, double latitude, int zone, int *northp,
                            double *easting, double *northing);
/* Easting, northing (m) in `zone` and hemisphere `northp` -> geodetic
 * (degrees). 0, or -1 out of GeographicLib's range. */
int morsim__geo_utm_reverse(int zone, int northp, double easting, double northing,
                            double *longitude, double *latitude);

/* GeographicLib's version text ("2.1.2"), for `morsim --version`-style reports. */
const char *morsim__geo_library_version(void);

#ifdef __cplusplus
}
#endif

#endif
