// Output interface: a writer sees a consistent state of the world after a step.
#pragma once

namespace clumpdem {

class World;

class Writer {
 public:
  virtual ~Writer() = default;
  // Called once, before the first frame. The scene (bodies, templates, walls) is fixed from here.
  virtual void begin(const World& world) = 0;
  // Called at the recording times; the world is between steps (positions, velocities and
  // angular velocities all at world.time()).
  virtual void write_frame(const World& world) = 0;
  // Called when the world is destroyed or the writer is removed.
  virtual void end(const World& world) { (void)world; }
};

}  // namespace clumpdem
