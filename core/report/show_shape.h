// The shape and tempo figures of issue 27, measured on positions sampled through a show (the
// flown CSV export at 1 Hz):
//   peak           the sample with the most drones airborne (z > airborne_z_m);
//   fleet at peak  drones airborne at the peak / fleet;
//   spacing ratio  the median nearest-neighbour distance among the airborne drones at the peak /
//                  the smallest distance between any two airborne drones over the whole show.
// Nearest neighbours by k-d tree (nanoflann) per sample: O(N log N) per sample.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace swan::report {

struct ShowShape {
  int samples = 0;
  int fleet = 0;
  double peak_time_s = 0.0;
  int airborne_at_peak = 0;
  double fleet_at_peak = 0.0;
  double median_nn_at_peak_m = 0.0;
  double min_distance_m = 0.0;  // +infinity when no two drones were airborne together
  double min_distance_time_s = 0.0;
  double spacing_ratio = 0.0;
};

// positions[k] holds every drone's position (3 x fleet) at time k * dt_s.
ShowShape MeasureShowShape(const std::vector<Eigen::Matrix3Xd>& positions, double dt_s,
                           double airborne_z_m = 0.3);

}  // namespace swan::report
