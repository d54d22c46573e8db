// Geodesy through GeographicLib (geodesy.h). No exception leaves this file:
// GeographicLib throws GeographicErr on input it refuses, which becomes -1.
#include "cxx/geodesy.h"

#include <GeographicLib/Constants.hpp>
#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/LocalCartesian.hpp>
#include <GeographicLib/UTMUPS.hpp>

#include <cmath>
#include <vector>

using GeographicLib::Geocentric;
using GeographicLib::LocalCartesian;
using GeographicLib::UTMUPS;

namespace {

const double kPi = 3.14159265358979323846;

LocalCartesian local_of(const morsim__geo_frame *f) {
  return LocalCartesian(f->latitude, f->longitude, f->altitude, Geocentric::WGS84());
}

}  // namespace

extern "C" {

void morsim__geo_frame_init(morsim__geo_frame *f, double longitude, double latitude,
                            double altitude, double angle_against_north_deg) {
  f->longitude = longitude;
  f->latitude = latitude;
  f->altitude = altitude;
  // MORSE: angle_against_east = radians(angle_against_north) - pi/2, or 0
  // when the environment has no angle_against_north.
  f->angle_east =
      std::isnan(angle_against_north_deg) ? 0.0 : angle_against_north_deg * kPi / 180.0 - kPi / 2;
  f->c = std::cos(f->angle_east);
  f->s = std::sin(f->angle_east);
  std::vector<double> M(9);
  Geocentric::WGS84().Forward(latitude, longitude, altitude, f->ecef0[0], f->ecef0[1],
                              f->ecef0[2], M);
  for (int i = 0; i < 9; i++) f->R[i] = M[static_cast<size_t>(i)];
}

// MORSE's blender_to_ltp: the row vector times [[c, -s, 0], [s, c, 0], [0, 0, 1]].
void morsim__geo_world_to_ltp(const morsim__geo_frame *f, const double w[3], double ltp[3]) {
  double x = w[0] * f->c + w[1] * f->s;
  double y = -w[0] * f->s + w[1] * f->c;
  ltp[0] = x;
  ltp[1] = y;
  ltp[2] = w[2];
}

void morsim__geo_ltp_to_world(const morsim__geo_frame *f, const double ltp[3], double w[3]) {
  double x = ltp[0] * f->c - ltp[1] * f->s;
  double y = ltp[0] * f->s + ltp[1] * f->c;
  w[0] = x;
  w[1] = y;
  w[2] = ltp[2];
}

void morsim__geo_world_dir_to_ltp(const morsim__geo_frame *f, const double w[3], double ltp[3]) {
  morsim__geo_world_to_ltp(f, w, ltp);
}

void morsim__geo_world_to_geodetic(const morsim__geo_frame *f, const double w[3], double geo[3]) {
  double ltp[3];
  morsim__geo_world_to_ltp(f, w, ltp);
  double lat, lon, h;
  local_of(f).Reverse(ltp[0], ltp[1], ltp[2], lat, lon, h);
  geo[0] = lon;
  geo[1] = lat;
  geo[2] = h;
}

void morsim__geo_geodetic_to_world(const morsim__geo_frame *f, const double geo[3], double w[3]) {
  double ltp[3];
  local_of(f).Forward(geo[1], geo[0], geo[2], ltp[0], ltp[1], ltp[2]);
  morsim__geo_ltp_to_world(f, ltp, w);
}

void morsim__geo_world_to_ecef(const morsim__geo_frame *f, const double w[3], double ecef[3]) {
  double ltp[3];
  morsim__geo_world_to_ltp(f, w, ltp);
  for (int i = 0; i < 3; i++)
    ecef[i] = f->ecef0[i] + f->R[3 * i] * ltp[0] + f->R[3 * i + 1] * ltp[1] +
              f->R[3 * i + 2] * ltp[2];
}

void morsim__geo_ecef_to_world(const morsim__geo_frame *f, const double ecef[3], double w[3]) {
  double d[3] = {ecef[0] - f->ecef0[0], ecef[1] - f->ecef0[1], ecef[2] - f->ecef0[2]};
  double ltp[3];
  for (int i = 0; i < 3; i++) ltp[i] = f->R[i] * d[0] + f->R[3 + i] * d[1] + f->R[6 + i] * d[2];
  morsim__geo_ltp_to_world(f, ltp, w);
}

// MORSE's ecef_to_geocentric: longitude atan2(y, x), latitude atan2(z, |xy|), radius |xyz|.
void morsim__geo_world_to_geocentric(const morsim__geo_frame *f, const double w[3],
                                     double gc[3]) {
  double e[3];
  morsim__geo_world_to_ecef(f, w, e);
  double nxy = std::hypot(e[0], e[1]);
  gc[0] = std::atan2(e[1], e[0]) * 180.0 / kPi;
  gc[1] = std::atan2(e[2], nxy) * 180.0 / kPi;
  gc[2] = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
}

void morsim__geo_geocentric_to_world(const morsim__geo_frame *f, const double gc[3],
                                     double w[3]) {
  double lon = gc[0] * kPi / 180.0, lat = gc[1] * kPi / 180.0, r = gc[2];
  double e[3] = {r * std::cos(lat) * std::cos(lon), r * std::cos(lat) * std::sin(lon),
                 r * std::sin(lat)};
  morsim__geo_ecef_to_world(f, e, w);
}

// MORSE: pi/2 - (yaw - angle_east), brought into [0, 2 pi) (MORSE only
// added 2 pi while negative, so it could answer 2 pi or more).
double morsim__geo_heading(const morsim__geo_frame *f, double yaw) {
  double h = std::fmod(kPi / 2 - (yaw - f->angle_east), 2 * kPi);
  if (h < 0) h += 2 * kPi;
  if (h >= 2 * kPi) h = 0.0;
  return h;
}

int morsim__geo_utm_zone(double longitude, double latitude) {
  if (!(latitude >= -90 && latitude <= 90) || !std::isfinite(longitude)) return -1;
  try {
    return UTMUPS::StandardZone(latitude, longitude);
  } catch (...) {
    return -1;
  }
}

int morsim__geo_utm_forward(double longitude, double latitude, int zone, int *northp,
                            double *easting, double *northing) {
  try {
    int z;
    bool north;
    double x, y, gamma, k;
    UTMUPS::Forward(latitude, longitude, z, north, x, y, gamma, k, zone);
    *northp = north ? 1 : 0;
    *easting = x;
    *northing = y;
    return 0;
  } catch (...) {
    return -1;
  }
}

int morsim__geo_utm_reverse(int zone, int northp, double easting, double northing,
                            double *longitude, double *latitude) {
  try {
    double lat, lon;
    UTMUPS::Reverse(zone, northp != 0, easting, northing, lat, lon);
    *longitude = lon;
    *latitude = lat;
    return 0;
  } catch (...) {
    return -1;
  }
}

const char *morsim__geo_library_version(void) { return GEOGRAPHICLIB_VERSION_STRING; }

}  // extern "C"
