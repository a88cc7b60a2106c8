// HDF5 trajectory writer: one file per run, layout in docs/file-format.md.
#pragma once

#include <memory>
#include <string>

#include "clumpdem/writer.hpp"

namespace clumpdem {

// Writes the scene (templates, materials, walls, interactions) at begin() and the body state
// (time, position, orientation, velocity, angular velocity) at every write_frame(). Each frame is
// flushed before /time is extended, and /time after it, so a run that stops at any moment (even
// SIGKILL) leaves a file readable up to the last complete frame; readers take the number of
// frames from the length of /time. (Limit: a kill during the flush of a frame that splits a
// chunk-index node, docs/file-format.md "Flushing and partial files".)
//
// Errors: the constructor throws std::invalid_argument when the file cannot be created (the
// message names the path and the reason), when it exists and `overwrite` is false, and when the
// path holds a NUL byte; HDF5 failures later are std::runtime_error.
class Hdf5Writer : public Writer {
 public:
  // Creates the file at `path` now, so a bad path fails before the run starts. An existing file
  // is refused unless `overwrite` is true (then it is truncated).
  explicit Hdf5Writer(std::string path, bool overwrite = false);
  // Closes the file if end() was not called; never throws.
  ~Hdf5Writer() override;
  Hdf5Writer(const Hdf5Writer&) = delete;
  Hdf5Writer& operator=(const Hdf5Writer&) = delete;

  // Writes the scene; fixes the number of bodies N. Called once.
  void begin(const WorldModel& model, const WorldState& state) override;
  // Appends one frame; throws std::runtime_error if model.n_bodies() differs from N at begin().
  void write_frame(const WorldModel& model, const WorldState& state) override;
  // Flushes the file (every frame already is; for a run that stops on an error). No-op after end().
  void flush(const WorldModel& model, const WorldState& state) override;
  // Closes the file (it is complete after this). Later write_frame() calls throw.
  void end(const WorldModel& model, const WorldState& state) override;

  const std::string& path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace clumpdem
