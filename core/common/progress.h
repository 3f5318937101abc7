// Progress reporting and cooperative cancellation for long-running work.
//
// A stage receives a `const Progress&`, reports fractions of its own work in [0, 1] and polls
// IsCancelled() at safe points (between frames, MPC steps, ...), returning ErrorCode::kCancelled
// when asked to stop. Sub() hands a nested step its own [0, 1] range inside the parent's.
// Report() may be called from several threads if the callback is thread-safe (the pipeline's is).
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <string_view>

namespace swan {

// Shared cancellation flag: copies observe the same flag.
class CancelToken {
 public:
  CancelToken() : flag_(std::make_shared<std::atomic<bool>>(false)) {}
  void Cancel() const { flag_->store(true, std::memory_order_relaxed); }
  [[nodiscard]] bool IsCancelled() const { return flag_->load(std::memory_order_relaxed); }

 private:
  std::shared_ptr<std::atomic<bool>> flag_;
};

// fraction in [0, 1] of the whole operation the callback was installed for.
using ProgressCallback = std::function<void(double fraction, std::string_view message)>;

class Progress {
 public:
  // Reports nowhere and is never cancelled.
  Progress() = default;
  Progress(ProgressCallback callback, CancelToken token)
      : callback_(std::make_shared<ProgressCallback>(std::move(callback))),
        token_(std::move(token)) {}

  // `fraction` of this scope's work is done (clamped to [0, 1]).
  void Report(double fraction, std::string_view message = {}) const;
  [[nodiscard]] bool IsCancelled() const { return token_.IsCancelled(); }
  // A scope covering [begin, end] of this one (both in [0, 1], begin <= end).
  [[nodiscard]] Progress Sub(double begin, double end) const;

 private:
  std::shared_ptr<ProgressCallback> callback_;
  CancelToken token_;
  double begin_ = 0.0;
  double end_ = 1.0;
};

}  // namespace swan
