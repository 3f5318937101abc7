// Flight metrics of the paper's Figures 3 and 4 D, computed from a FlightLog against the
// reference trajectories it was flown from, plus the physical footprint (contact) check.
//
// Units: metres, seconds; cm only where a field name says so. Which samples count:
//   - tracking (speed, RMSE, lag): every log frame f and drone d whose reference is airborne
//     (not kGround) at the compared time and which the log records as airborne;
//   - distances: at each log frame, the pairs of drones that are both airborne (in the log for the
//     flown positions, by the reference's phase for the reference positions). Drones on their
//     pads are not part of the formation.
// Nearest-neighbour queries use a k-d tree (nanoflann) per frame: O(N log N) per frame, frames in
// parallel; results do not depend on the thread count.
#pragma once

#include <vector>

#include "core/common/error.h"
#include "core/common/progress.h"
#include "core/model/flight_log.h"
#include "core/model/show.h"

namespace swan::report {

struct LagParams {
  // The shifts searched: tau in [min_lag_s, max_lag_s], first on a grid of step_s, then refined
  // by golden-section search around the best grid point.
  double min_lag_s = -0.5;
  double max_lag_s = 1.5;
  double step_s = 0.02;
  // The search uses at most this many (frame, drone) samples, spread evenly; the final
  // lag-adjusted RMSE uses all of them.
  int max_search_samples = 40000;
};

struct LagEstimate {
  double lag_s = 0.0;            // the flown positions match the reference at t - lag_s
  double rmse_m = 0.0;           // RMSE at lag 0
  double adjusted_rmse_m = 0.0;  // RMSE at lag_s
  int samples = 0;               // (frame, drone) samples compared
};

// The lag by least squares over shifts: the tau minimising
//   J(tau) = mean over samples ||p_flown(t) - p_ref(t - tau)||^2,
// with the reference evaluated exactly from its polynomials. kInvalidArgument when the log and
// the show have different drone counts, or no sample is airborne.
Expected<LagEstimate> EstimateLag(const Show& reference, const FlightLog& log,
                                  const LagParams& params = {});

struct FootprintParams {
  // The vehicle's physical footprint as a vertical cylinder: the radius of the propeller-tip
  // circle and the height of the frame. Two drones touch when their horizontal centre distance
  // is below 2 radius and their vertical distance below height.
  double radius_m = 0.07;  // Crazyflie 2.x: rotors 46 mm from the centre, 45 mm propellers
  double height_m = 0.03;  // Crazyflie 2.x frame height (29 mm)
};

struct Contact {
  int drone = -1;
  int other_drone = -1;
  double time_s = 0.0;      // when the footprints first overlapped
  double distance_m = 0.0;  // centre distance (the smallest over the pair's contact samples)
  int samples = 1;          // log frames in contact
};

struct MinimumDistance {
  double distance_m = 0.0;  // +infinity when fewer than two drones were airborne together
  int drone = -1;
  int other_drone = -1;
  double time_s = 0.0;
};

struct FlightMetricsParams {
  LagParams lag;
  FootprintParams footprint;
  // The minimum allowed distance as the safety filter's envelope (semi-axes xy and z): the
  // normalised distance ||diag(1/xy, 1/xy, 1/z) (p_i - p_j)|| is 1 at the limit (Figure 3).
  double envelope_xy_m = 0.225;
  double envelope_z_m = 0.45;
  // Figure 3's curves keep at most this many points (minimum over each bin of frames).
  int figure3_points = 400;
  // At most this many touching pairs are listed (all are counted).
  int max_listed_contacts = 50;
};

struct Figure3Point {
  double normalised_time = 0.0;  // t / show duration
  // Minimum normalised envelope distance over the bin; +infinity with fewer than two airborne.
  double flown = 0.0;
  double reference = 0.0;
};

struct FlightMetrics {
  // Figure 4 D.
  double mean_reference_speed_mps = 0.0;        // V^_mu
  LagEstimate lag;                              // RMSE, RMSE_adj, t_lag
  MinimumDistance min_distance_flown;           // l_min
  MinimumDistance min_distance_reference;       // l^_min
  double median_nn_distance_flown_m = 0.0;      // l_nn,med
  double median_nn_distance_reference_m = 0.0;  // l^_nn,med
  // Figure 3.
  double min_normalised_distance_flown = 0.0;
  double min_normalised_distance_reference = 0.0;
  std::vector<Figure3Point> figure3;
  // The footprint check.
  int contact_count = 0;  // (frame, pair) samples in contact
  int contact_pairs = 0;  // distinct pairs that touched at least once
  // One entry per pair that touched, ordered by first contact time (then by pair), at most
  // max_listed_contacts of them.
  std::vector<Contact> contacts;
  int drone_count = 0;
  int frame_count = 0;
};

// kInvalidArgument when the log and the show disagree on the drone count or the log is empty;
// kCancelled (checked between frames).
Expected<FlightMetrics> ComputeFlightMetrics(const Show& reference, const FlightLog& log,
                                             const FlightMetricsParams& params = {},
                                             const Progress& progress = {});

// Contacts between flown positions, one per (log frame, pair) in frame order: the footprint
// check alone.
std::vector<Contact> FindContacts(const FlightLog& log, const FootprintParams& footprint);

}  // namespace swan::report
