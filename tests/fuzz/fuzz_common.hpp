// What the fuzz harnesses share: the input as a temporary file (the readers take a path), and
// the rule on exceptions: a reader may reject its input only with the documented
// std::invalid_argument; any other exception, a crash, a hang or an abort is a bug.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <typeinfo>

namespace clumpdem::fuzz {

// The input bytes in a file named with `extension` (the mesh reader dispatches on it), in
// /dev/shm where it exists (no disk traffic), removed when the object goes.
class TempFile {
 public:
  TempFile(const std::uint8_t* data, std::size_t size, const std::string& extension) {
    std::error_code ec;
    const std::filesystem::path dir = std::filesystem::is_directory("/dev/shm", ec)
                                          ? std::filesystem::path("/dev/shm")
                                          : std::filesystem::temp_directory_path();
    path_ = (dir / ("clumpdem-fuzz-" + std::to_string(::getpid()) + extension)).string();
    std::ofstream f(path_, std::ios::binary | std::ios::trunc);
    if (size > 0) f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    f.close();
    if (!f) {
      std::fprintf(stderr, "fuzz harness: cannot write %s\n", path_.c_str());
      std::abort();
    }
  }
  ~TempFile() { std::remove(path_.c_str()); }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// The raw double at data[at] into x (any bits: NaN, inf, subnormal), at advanced past it;
// nothing when fewer than 8 bytes are left.
inline void take_double(const std::uint8_t* data, std::size_t size, std::size_t& at, double& x) {
  if (size >= at + sizeof(double)) {
    std::memcpy(&x, data + at, sizeof(double));
    at += sizeof(double);
  }
}

// Runs `body`; returns 0 when it returns or throws std::invalid_argument, aborts (a finding for
// libFuzzer, a failure for the replay) on any other exception.
template <typename Body>
int run(const char* reader, Body&& body) {
  try {
    body();
  } catch (const std::invalid_argument&) {
    // The documented rejection of bad input.
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz %s: undocumented exception %s: %s\n", reader, typeid(e).name(), e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "fuzz %s: exception of unknown type\n", reader);
    std::abort();
  }
  return 0;
}

}  // namespace clumpdem::fuzz
