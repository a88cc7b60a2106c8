// Output interface: a writer sees the model and a consistent state after a step
// (world_data.hpp), not the World.
#pragma once

#include "clumpdem/world_data.hpp"

namespace clumpdem {

class Writer {
 public:
  virtual ~Writer() = default;
  // Called once, before the first frame. The scene (bodies, templates, walls) is fixed from
  // here; model.dt and model.skin are the time step and skin in use.
  virtual void begin(const WorldModel& model, const WorldState& state) = 0;
  // Called at the recording times; the state is between steps (positions, velocities and
  // state.angular_velocity(model) all at state.time).
  virtual void write_frame(const WorldModel& model, const WorldState& state) = 0;
  // Makes what was written so far durable in the output (e.g. when a run stops on an error);
  // the writer stays open. Default: nothing to do.
  virtual void flush(const WorldModel& model, const WorldState& state) {
    (void)model;
    (void)state;
  }
  // Called when the world is destroyed or the writer is removed.
  virtual void end(const WorldModel& model, const WorldState& state) {
    (void)model;
    (void)state;
  }
};

}  // namespace clumpdem
