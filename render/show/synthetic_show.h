// A deterministic synthetic drone show, for benchmarks (`swan bench render`), renderer tests and
// demos, without running the pipeline. Same parameters, bit-identical show.
//
// Layout (world metres, DESIGN.md §5): pads on a square grid on z = 0 centred on the origin,
// `spacing_m` apart; the formation is a sphere of Fibonacci-lattice slots centred above the pad
// grid, rotating once about the vertical axis over the show and breathing in and out, its LEDs a
// rainbow by latitude that drifts with time. Timeline for duration D:
//   [0, 0.04 D)            everyone on the ground, LEDs off
//   [0.04 D, 0.2 D)        takeoff (soft white LEDs), blending from the pad to the drone's slot
//   [0.2 D, 0.8 D)         active: the coloured formation
//   [0.8 D, 0.95 D)        landing (soft white), back to the pad; then on the ground, LEDs off
// Roles by drone index k, so every style of the renderer has something to show:
//   k % 20 == 19  spare: stays on its pad all show, LEDs off (an empty LED track)
//   k % 20 == 17  late: takes off at 0.4 D (newly allocated mid-show), active from 0.5 D
//   k % 20 == 13  reassigned: a transition span at [0.55 D, 0.6 D) with LEDs off
//   k % 9 == 4    (other drones) blinker: LEDs off during [0.45 D, 0.6 D) while active
// Paths are C^1 cubic Hermite splines through the analytic motion, one piece per
// `sample_interval_s`.
#pragma once

#include "core/common/error.h"
#include "core/model/show.h"

namespace swan::render {

struct SyntheticShowParams {
  int drone_count = 120;            // [1, 100000]
  double duration_s = 24.0;         // [4, 3600] s
  double spacing_m = 1.0;           // pad pitch and formation slot pitch, [0.1, 100] m
  double sample_interval_s = 0.25;  // length of one path piece, [0.01, 10] s

  // kInvalidParams naming the field and its range.
  [[nodiscard]] Expected<void> Validate() const;
};

// The show described above, with vehicle_preset "synthetic" and the vertical show plane.
// kInvalidParams if `params` fails Validate().
Expected<Show> MakeSyntheticShow(const SyntheticShowParams& params);

}  // namespace swan::render
