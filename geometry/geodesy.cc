#include "geometry/geodesy.h"

#include <stdexcept>
#include <string>

#include <GeographicLib/Geocentric.hpp>

namespace skytrack::geometry {
namespace {

const Geodetic& Checked(const Geodetic& g) {
  if (!(g.latitude_deg >= -90 && g.latitude_deg <= 90))
    throw std::invalid_argument("LocalFrame: latitude_deg " + std::to_string(g.latitude_deg) +
                                " must be in [-90, 90]");
  if (!(g.longitude_deg >= -180 && g.longitude_deg <= 180))
    throw std::invalid_argument("LocalFrame: longitude_deg " + std::to_string(g.longitude_deg) +
                                " must be in [-180, 180]");
  return g;
}

}  // namespace

LocalFrame::LocalFrame(double latitude_deg, double longitude_deg, double altitude_m)
    : LocalFrame(Geodetic{latitude_deg, longitude_deg, altitude_m}) {}

LocalFrame::LocalFrame(const Geodetic& origin)
    : origin_(Checked(origin)),
      lc_(origin.latitude_deg, origin.longitude_deg, origin.altitude_m,
          GeographicLib::Geocentric::WGS84()) {}

Eigen::Vector3d LocalFrame::ToEnu(double latitude_deg, double longitude_deg,
                                  double altitude_m) const {
  Eigen::Vector3d p;
  lc_.Forward(latitude_deg, longitude_deg, altitude_m, p.x(), p.y(), p.z());
  return p;
}

Eigen::Vector3d LocalFrame::ToEnu(const Geodetic& g) const {
  return ToEnu(g.latitude_deg, g.longitude_deg, g.altitude_m);
}

Geodetic LocalFrame::ToGeodetic(const Eigen::Vector3d& p_W) const {
  Geodetic g;
  lc_.Reverse(p_W.x(), p_W.y(), p_W.z(), g.latitude_deg, g.longitude_deg, g.altitude_m);
  return g;
}

}  // namespace skytrack::geometry
