// Progress and cancellation (clumpdem/progress.hpp): one scope per thread at a time (nested
// scopes report through the innermost).
#include "clumpdem/progress.hpp"

#include <algorithm>
#include <utility>

namespace clumpdem {

namespace {
thread_local ProgressScope* current = nullptr;
}

ProgressScope::ProgressScope(ProgressCallback callback, std::string what, double interval)
    : callback_(std::move(callback)),
      what_(std::move(what)),
      interval_(
          std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(interval))),
      last_(std::chrono::steady_clock::now()),
      outer_(current) {
  current = this;
  try {
    report(0.0, true);
  } catch (...) {
    current = outer_;  // no destructor runs for a constructor that throws
    throw;
  }
}

ProgressScope::~ProgressScope() { current = outer_; }

void ProgressScope::report(double fraction, bool force) {
  if (!callback_) return;
  fraction = std::min(std::max(fraction, reported_), 1.0);
  const auto now = std::chrono::steady_clock::now();
  if (!force && now - last_ < interval_) return;
  last_ = now;
  reported_ = fraction;
  if (!callback_(fraction)) throw Cancelled(what_ + " cancelled (by the progress callback)");
}

void ProgressScope::stage(double begin, double end) {
  if (!current) return;
  current->begin_ = begin;
  current->end_ = end;
  current->report(begin, true);
}

void ProgressScope::tick(double done, double total) {
  ProgressScope* s = current;
  if (!s || !s->callback_) return;
  // Reads the clock (tens of nanoseconds): call it per row or per thousand items, not per item.
  const double f = total > 0.0 ? std::min(std::max(done / total, 0.0), 1.0) : 0.0;
  s->report(s->begin_ + (s->end_ - s->begin_) * f, false);
}

void ProgressScope::finish() {
  if (current) current->report(1.0, true);
}

}  // namespace clumpdem
