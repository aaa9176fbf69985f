#pragma once
// Local East-North-Up frame at a WGS-84 origin, through GeographicLib::LocalCartesian
// (exact ellipsoidal conversion, not a flat-earth approximation).
// Altitudes are metres above the WGS-84 ellipsoid; ENU up = 0 at the origin's altitude.
#include <Eigen/Core>
#include <GeographicLib/LocalCartesian.hpp>

namespace skytrack::geometry {

struct Geodetic {
  double latitude_deg = 0;
  double longitude_deg = 0;
  double altitude_m = 0;   // above the WGS-84 ellipsoid
};

class LocalFrame final {
 public:
  // latitude in [-90, 90], longitude in [-180, 180] (checked, throws std::invalid_argument).
  LocalFrame(double latitude_deg, double longitude_deg, double altitude_m);
  explicit LocalFrame(const Geodetic& origin);

  const Geodetic& origin() const { return origin_; }

  // WGS-84 -> local ENU, metres.
  Eigen::Vector3d ToEnu(double latitude_deg, double longitude_deg, double altitude_m) const;
  Eigen::Vector3d ToEnu(const Geodetic& g) const;
  // Local ENU -> WGS-84.
  Geodetic ToGeodetic(const Eigen::Vector3d& p_W) const;

 private:
  Geodetic origin_;
  GeographicLib::LocalCartesian lc_;
};

}  // namespace skytrack::geometry
