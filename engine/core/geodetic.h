#pragma once
// A WGS84 geodetic position: the rig's site origin (spec "Geo-referencing")
// and every C2 output's position. Height is above the WGS84 ellipsoid.
namespace skywatch {

struct GeodeticPoint {
  double lat_deg = 0;  // [-90, 90], positive north
  double lon_deg = 0;  // [-180, 180], positive east
  double alt_m = 0;    // height above the WGS84 ellipsoid, metres
};

}  // namespace skywatch
