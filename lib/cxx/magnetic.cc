// The World Magnetic Model through GeographicLib (magnetic.h). No exception
// leaves this file.
#include "cxx/magnetic.h"

#include <GeographicLib/Constants.hpp>
#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/SphericalHarmonic1.hpp>

#include <cmath>
#include <exception>
#include <vector>

namespace {

#include "cxx/wmm2015.inc"

// GeographicLib's MagneticModel for one model and its secular variation:
// the potential's sums with coefficients C + t C1, S + t S1.
struct Wmm {
  std::vector<double> c, s, c1, s1;
  GeographicLib::SphericalHarmonic1 harm;
  Wmm()
      : c(kWmmC, kWmmC + sizeof kWmmC / sizeof kWmmC[0]),
        s(kWmmS, kWmmS + sizeof kWmmS / sizeof kWmmS[0]),
        c1(kWmmC1, kWmmC1 + sizeof kWmmC1 / sizeof kWmmC1[0]),
        s1(kWmmS1, kWmmS1 + sizeof kWmmS1 / sizeof kWmmS1[0]),
        harm(c, s, kWmmN, c1, s1, kWmmN, 6371200.0,
             GeographicLib::SphericalHarmonic1::SCHMIDT) {}
};

const Wmm &model() {
  static const Wmm m;  // thread-safe initialisation (C++11)
  return m;
}

}  // namespace

extern "C" {

int morsim__wmm_field(double decimal_year, double longitude, double latitude, double height,
                      double ned[3]) {
  ned[0] = ned[1] = ned[2] = 0.0;
  if (!std::isfinite(decimal_year) || !std::isfinite(longitude) || !std::isfinite(latitude) ||
      !std::isfinite(height) || latitude < -90.0 || latitude > 90.0)
    return -1;
  try {
    const GeographicLib::Geocentric &earth = GeographicLib::Geocentric::WGS84();
    double X = 0, Y = 0, Z = 0;
    std::vector<double> M(9);
    earth.Forward(latitude, longitude, height, X, Y, Z, M);
    double gx = 0, gy = 0, gz = 0;
    model().harm(decimal_year - kWmmEpoch, X, Y, Z, gx, gy, gz);
    // B = -grad(a V) in the geocentric frame, as MagneticModel's
    // FieldGeocentric; then into east, north, up (M^T, its Unrotate).
    const double a = -6371200.0;
    gx *= a;
    gy *= a;
    gz *= a;
    double east = M[0] * gx + M[3] * gy + M[6] * gz;
    double north = M[1] * gx + M[4] * gy + M[7] * gz;
    double up = M[2] * gx + M[5] * gy + M[8] * gz;
    if (!std::isfinite(east) || !std::isfinite(north) || !std::isfinite(up)) return -1;
    ned[0] = north;
    ned[1] = east;
    ned[2] = -up;
    return 0;
  } catch (const std::exception &) {
    return -1;
  }
}

double morsim__wmm_decimal_date(int year, int month, int day) {
  int leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
  static const int days_month[13] = {0, 31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  int day_nb = day;
  for (int i = 0; i < month && i < 13; i++) day_nb += days_month[i] + (i == 2 && leap ? 1 : 0);
  return year + (day_nb - 1.0) / (365.0 + leap);
}

const char *morsim__wmm_name(void) { return kWmmName; }

}  // extern "C"
