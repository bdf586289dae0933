// Scenario checking for `smoke-scenario check`: loads a scenario file with the server's own
// loader and validator (server/scenario: nothing is re-implemented here), splits the loader's
// message into one line per problem, and summarises a valid scenario in one line (with what
// the mesh import did when the room had a mesh: solids, open meshes skipped by name, boxes).
//
//   ScenarioCheck check = CheckScenarioFile("scenarios/kitchen-fire.textproto");
//   for (const std::string& line : check.error_lines) std::puts(line.c_str());
//   if (check.ok()) std::puts(check.summary.c_str());
//
// A valid scenario may still carry warnings (scenario::ScenarioWarnings: a space no smoke can
// reach), one line each. Error lines keep the loader's form: "FILE:LINE:COL: message" for a parse problem (the loader
// reports every one it finds), "FILE: field.path: message" for a validation problem (the
// validator reports the first), "FILE: ..." for a file that cannot be read.
//
// Thread-safety: stateless; safe to call concurrently.
#ifndef SMOKE_CLIENT_SCENARIO_CHECK_H_
#define SMOKE_CLIENT_SCENARIO_CHECK_H_

#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "smoke/v1/scenario.pb.h"

namespace smoke::client {

struct ScenarioCheck {
  std::optional<smoke::v1::Scenario> scenario;  // set when the file loaded and validated
  absl::Status status;                           // the loader's status
  std::vector<std::string> error_lines;          // empty when ok()
  std::string summary;  // one line (SummarizeScenario, then "; mesh: ..."); empty unless ok()
  // "FILE: warning: field.path: ..." per scenario::ScenarioWarnings of a valid scenario.
  std::vector<std::string> warning_lines;
  bool ok() const { return status.ok(); }
};

ScenarioCheck CheckScenarioFile(const std::string& path);

// The loader joins several parse problems with "; "; each starts with "<path>:". Splits the
// message back into one line per problem (a "; " inside a problem's text stays).
std::vector<std::string> SplitScenarioErrors(const std::string& message, const std::string& path);

// "FILE: ok: \"name\", room 4 x 2.5 x 3 m, 32 x 20 x 24 = 15360 cells of 0.125 m, 1 fire,
// 2 openings, 2 events (last at 150 s), 3 probes, duration 210 s"; the duration is
// DefaultDurationS() (the last event + 60 s).
std::string SummarizeScenario(const std::string& path, const smoke::v1::Scenario& scenario);

}  // namespace smoke::client

#endif  // SMOKE_CLIENT_SCENARIO_CHECK_H_
