#include "client/scenario_check.h"

#include <cstdint>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "client/scenario_player.h"
#include "server/scenario/mesh_import.h"
#include "server/scenario/scenario_loader.h"
#include "server/scenario/scenario_validator.h"
#include "server/sim/cell_map.h"

namespace smoke::client {
namespace {

std::string Plural(int n, const char* one, const char* many) {
  return absl::StrCat(n, " ", n == 1 ? one : many);
}

// "; mesh: 8 solids of 98 triangles, 1 open mesh skipped (floor_rug), 3044 solid cells in 8
// boxes", for a scenario whose room had a mesh.
std::string SummarizeMesh(const scenario::MeshImportReport& report) {
  std::string skipped;
  if (!report.open_meshes.empty()) {
    skipped = absl::StrCat(", ", Plural(static_cast<int>(report.open_meshes.size()), "open mesh",
                                        "open meshes"),
                           " skipped (", absl::StrJoin(report.open_meshes, ", "), ")");
  }
  return absl::StrCat("; mesh: ", Plural(static_cast<int>(report.solids), "solid", "solids"),
                      " of ", report.triangles, " triangles", skipped, ", ", report.solid_cells,
                      " solid cells in ", Plural(static_cast<int>(report.boxes), "box", "boxes"));
}

}  // namespace

std::vector<std::string> SplitScenarioErrors(const std::string& message, const std::string& path) {
  std::vector<std::string> lines;
  const std::string separator = absl::StrCat("; ", path, ":");
  size_t start = 0;
  while (true) {
    const size_t at = message.find(separator, start);
    if (at == std::string::npos) break;
    lines.push_back(message.substr(start, at - start));
    start = at + 2;  // the next line starts at its path
  }
  lines.push_back(message.substr(start));
  return lines;
}

std::string SummarizeScenario(const std::string& path, const smoke::v1::Scenario& scenario) {
  const smoke::v1::Room& room = scenario.room();
  const double h = room.cell_size_m();
  const auto nx = static_cast<int64_t>(sim::CellMap::CellsAlong(room.size_m().x(), h));
  const auto ny = static_cast<int64_t>(sim::CellMap::CellsAlong(room.size_m().y(), h));
  const auto nz = static_cast<int64_t>(sim::CellMap::CellsAlong(room.size_m().z(), h));
  std::string events = Plural(scenario.events_size(), "event", "events");
  if (scenario.events_size() > 0) {
    absl::StrAppend(&events, absl::StrFormat(" (last at %g s)",
                                             scenario.events(scenario.events_size() - 1).time_s()));
  }
  return absl::StrFormat(
      "%s: ok: \"%s\", room %g x %g x %g m, %d x %d x %d = %d cells of %g m, %s, %s, %s, %s, "
      "duration %g s",
      path, scenario.name(), room.size_m().x(), room.size_m().y(), room.size_m().z(), nx, ny, nz,
      nx * ny * nz, h, Plural(scenario.fires_size(), "fire", "fires"),
      Plural(room.openings_size(), "opening", "openings"), events,
      Plural(scenario.probes_size(), "probe", "probes"), DefaultDurationS(scenario));
}

ScenarioCheck CheckScenarioFile(const std::string& path) {
  ScenarioCheck check;
  scenario::MeshImportReport mesh;
  absl::StatusOr<smoke::v1::Scenario> loaded = scenario::LoadScenarioFile(path, &mesh);
  if (!loaded.ok()) {
    check.status = loaded.status();
    check.error_lines = SplitScenarioErrors(std::string(loaded.status().message()), path);
    return check;
  }
  check.summary = SummarizeScenario(path, *loaded);
  for (const std::string& warning : scenario::ScenarioWarnings(*loaded)) {
    check.warning_lines.push_back(absl::StrCat(path, ": warning: ", warning));
  }
  if (mesh.had_mesh) absl::StrAppend(&check.summary, SummarizeMesh(mesh));
  check.scenario = *std::move(loaded);
  return check;
}

}  // namespace smoke::client
