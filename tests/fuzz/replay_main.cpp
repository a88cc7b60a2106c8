// The replay driver of a fuzz harness in the ordinary build (no libFuzzer): feeds every file
// named on the command line, or found directly in a directory named there, to
// LLVMFuzzerTestOneInput, in name order. Files whose name is listed in a --skip=LIST file
// (lines "<reader>/<name>  # why"; the reader is this driver's --reader=) are not fed.
// Exit 0 when every input was handled (a harness aborts on a finding).
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  std::string reader;
  std::set<std::string> skip;
  std::vector<fs::path> inputs;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.rfind("--reader=", 0) == 0) {
      reader = arg.substr(9);
    } else if (arg.rfind("--skip=", 0) == 0) {
      std::ifstream list(arg.substr(7));
      std::string line;
      while (std::getline(list, line)) {
        std::istringstream words(line);
        std::string entry;
        if (words >> entry && entry[0] != '#') skip.insert(entry);
      }
    } else if (fs::is_directory(arg)) {
      std::vector<fs::path> files;
      for (const auto& e : fs::directory_iterator(arg))
        if (e.is_regular_file() && e.path().filename().string()[0] != '.') files.push_back(e.path());
      std::sort(files.begin(), files.end());
      inputs.insert(inputs.end(), files.begin(), files.end());
    } else if (fs::is_regular_file(arg)) {
      inputs.emplace_back(arg);
    } else {
      std::fprintf(stderr, "replay: no such file or directory: %s\n", arg.c_str());
      return 2;
    }
  }
  int fed = 0, skipped = 0;
  for (const fs::path& p : inputs) {
    if (skip.count(reader + "/" + p.filename().string())) {
      std::printf("skipped (listed as a known failure): %s\n", p.c_str());
      ++skipped;
      continue;
    }
    std::ifstream f(p, std::ios::binary);
    const std::vector<char> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    std::printf("replay %s (%zu bytes)\n", p.c_str(), bytes.size());
    std::fflush(stdout);
    LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    ++fed;
  }
  std::printf("replayed %d inputs, skipped %d\n", fed, skipped);
  return 0;
}
