// Stage: output. Writers get a frame at their recording times (to half a step); they receive
// the model and the state.
#include "clumpdem/error.hpp"
#include "clumpdem/world.hpp"

namespace clumpdem {

// Whether a writer has a frame due at time t (to half a step).
bool World::frame_due(double t) const {
  const double half = 0.5 * dt();
  for (const WriterEntry& w : writers_)
    if (!w.begun || t >= w.start + static_cast<double>(w.frames) * w.every - half) return true;
  return false;
}

void World::add_writer(std::shared_ptr<Writer> writer, double every) {
  if (!writer) fail("add_writer needs a writer");
  if (!(every > 0.0) || !std::isfinite(every))
    fail("recording interval must be positive and finite (got ", every, " s)");
  writers_.push_back(WriterEntry{std::move(writer), every, state_.time, 0, false});
}

void World::close_writers() {
  for (WriterEntry& w : writers_)
    if (w.begun) w.writer->end(model_, state_);
  writers_.clear();
}

// A frame whenever the time reaches start + k * every (to half a step).
void World::write_due_frames() {
  if (writers_.empty()) return;
  const double half = 0.5 * dt();
  for (WriterEntry& w : writers_) {
    if (!w.begun) {
      w.writer->begin(model_, state_);
      w.begun = true;
    }
    const double next = w.start + static_cast<double>(w.frames) * w.every;
    if (state_.time >= next - half) {
      w.writer->write_frame(model_, state_);
      // Skip frames that fell within this step (an interval shorter than dt).
      while (w.start + static_cast<double>(w.frames) * w.every < state_.time + half) ++w.frames;
    }
  }
}

}  // namespace clumpdem
