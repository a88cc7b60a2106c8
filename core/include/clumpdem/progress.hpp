// Progress and cancellation of long computations (template generation, docs/python-api.md).
//
// A computation that reports progress opens a ProgressScope with the caller's callback; the
// loops inside call progress_tick(done, total) (a no-op without a scope on this thread), which
// calls the callback with the overall fraction done at most every `interval` seconds, and at
// every stage boundary. The callback returns false to cancel: the computation then throws
// Cancelled from the tick, releasing everything it holds (RAII).
#pragma once

#include <chrono>
#include <functional>
#include <stdexcept>
#include <string>

namespace clumpdem {

// Fraction done in [0, 1], non-decreasing within one computation, 1 at the end.
// Return false to cancel.
using ProgressCallback = std::function<bool(double fraction)>;

struct Cancelled : std::runtime_error {
  explicit Cancelled(const std::string& what) : std::runtime_error(what) {}
};

class ProgressScope {
 public:
  // `what` names the computation in the Cancelled message. An empty callback reports nothing
  // and never cancels.
  ProgressScope(ProgressCallback callback, std::string what, double interval = 0.1);
  ~ProgressScope();
  ProgressScope(const ProgressScope&) = delete;
  ProgressScope& operator=(const ProgressScope&) = delete;

  // The next stage covers [begin, end) of the overall fraction; reports `begin`.
  static void stage(double begin, double end);
  // `done` of `total` of the current stage (throttled by time).
  static void tick(double done, double total);
  // Reports 1 (the computation finished).
  static void finish();

 private:
  void report(double fraction, bool force);
  ProgressCallback callback_;
  std::string what_;
  std::chrono::steady_clock::duration interval_;
  std::chrono::steady_clock::time_point last_;
  double begin_ = 0.0, end_ = 1.0, reported_ = 0.0;
  ProgressScope* outer_ = nullptr;
};

inline void progress_stage(double begin, double end) { ProgressScope::stage(begin, end); }
inline void progress_tick(double done, double total) { ProgressScope::tick(done, total); }

}  // namespace clumpdem
