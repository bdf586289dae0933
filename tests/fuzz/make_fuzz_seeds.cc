// make_fuzz_seeds DIR [SCENARIO.textproto...]: writes the seed corpora of the fuzzers, one file
// per input, all real encodings:
//   DIR/grid, DIR/particles, DIR/frame  the messages of the fixed streams in fuzz_streams.h;
//   DIR/request                         fuzz_requests.h's RequestSeeds();
//   DIR/scenario                        each SCENARIO file in binary form, and the known room of
//                                       the request fuzzer as binary and as text (the script
//                                       copies the .textproto files themselves next to them).
// Deterministic: the same files on every run. Exit status 1 when a file cannot be written or a
// SCENARIO file cannot be read or parsed, 2 for a usage error.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <sstream>
#include <vector>

#include "google/protobuf/text_format.h"
#include "tests/fuzz/fuzz_requests.h"
#include "tests/fuzz/fuzz_streams.h"

namespace {

// The scenario seeds: each file's scenario in binary form (parsed with protobuf's own text
// parser; the fuzzer's loader is stricter, which the text seeds exercise), and the known room.
bool ScenarioSeeds(int argc, char** argv, std::vector<std::string>* seeds) {
  for (int i = 2; i < argc; ++i) {
    std::ifstream in(argv[i], std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    smoke::v1::Scenario scenario;
    if (!in.is_open() || !google::protobuf::TextFormat::ParseFromString(text.str(), &scenario)) {
      std::fprintf(stderr, "make_fuzz_seeds: cannot read or parse %s\n", argv[i]);
      return false;
    }
    seeds->push_back(scenario.SerializeAsString());
  }
  const smoke::v1::Scenario known = smoke::service::fuzz::KnownRoomScenario();
  seeds->push_back(known.SerializeAsString());
  std::string text;
  google::protobuf::TextFormat::PrintToString(known, &text);
  seeds->push_back(text);
  return true;
}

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
  if (argc < 2) {
    std::fprintf(stderr, "usage: make_fuzz_seeds DIR [SCENARIO.textproto...]\n");
    return 2;
  }
  namespace fuzz = smoke::codec::fuzz;
  const std::filesystem::path dir = argv[1];
  std::vector<std::string> grid, particles;
  for (const auto& m : fuzz::GridStream()) {
    grid.push_back(fuzz::WithRawPayload(m).SerializeAsString());
  }
  for (const auto& m : fuzz::ParticleStream()) {
    particles.push_back(fuzz::WithRawPayload(m).SerializeAsString());
  }
  std::vector<std::string> scenarios;
  const bool ok = WriteAll(dir / "grid", grid) && WriteAll(dir / "particles", particles) &&
                  WriteAll(dir / "frame", fuzz::FrameStream()) &&
                  WriteAll(dir / "request", smoke::service::fuzz::RequestSeeds()) &&
                  ScenarioSeeds(argc, argv, &scenarios) && WriteAll(dir / "scenario", scenarios);
  return ok ? 0 : 1;
}
