#include "core/common/progress.h"

#include <algorithm>
#include <cassert>

namespace swan {

void Progress::Report(double fraction, std::string_view message) const {
  if (!callback_ || !*callback_) return;
  const double f = std::clamp(fraction, 0.0, 1.0);
  (*callback_)(begin_ + f * (end_ - begin_), message);
}

Progress Progress::Sub(double begin, double end) const {
  assert(0.0 <= begin && begin <= end && end <= 1.0);
  Progress sub = *this;
  sub.begin_ = begin_ + begin * (end_ - begin_);
  sub.end_ = begin_ + end * (end_ - begin_);
  return sub;
}

}  // namespace swan
