// make_fuzz_seeds DIR: writes the seed corpora of the codec fuzzers, DIR/grid, DIR/particles and
// DIR/frame, one file per message of the fixed streams in fuzz_streams.h (real encoder output).
// Deterministic: the same files on every run. Exit status 1 when a file cannot be written.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tests/fuzz/fuzz_streams.h"

namespace {

bool WriteAll(const std::filesystem::path& dir, const std::vector<std::string>& seeds) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    std::fprintf(stderr, "make_fuzz_seeds: %s: %s\n", dir.c_str(), ec.message().c_str());
    return false;
  }
  for (size_t i = 0; i < seeds.size(); ++i) {
    const std::filesystem::path path = dir / ("seed-" + std::to_string(i));
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(seeds[i].data(), static_cast<std::streamsize>(seeds[i].size()));
    if (!out.good()) {
      std::fprintf(stderr, "make_fuzz_seeds: cannot write %s\n", path.c_str());
      return false;
    }
  }
  std::printf("%s: %zu seeds\n", dir.c_str(), seeds.size());
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_fuzz_seeds DIR\n");
    return 2;
  }
  namespace fuzz = smoke::codec::fuzz;
  const std::filesystem::path dir = argv[1];
  std::vector<std::string> grid, particles;
  for (const auto& m : fuzz::GridStream()) grid.push_back(fuzz::WithRawPayload(m).SerializeAsString());
  for (const auto& m : fuzz::ParticleStream()) {
    particles.push_back(fuzz::WithRawPayload(m).SerializeAsString());
  }
  const bool ok = WriteAll(dir / "grid", grid) && WriteAll(dir / "particles", particles) &&
                  WriteAll(dir / "frame", fuzz::FrameStream());
  return ok ? 0 : 1;
}
