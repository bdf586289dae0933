// Scenario previews for `smoke-scenario check --preview DIR`: draws a validated scenario's cell
// map (server/sim/cell_map.h, built by the server's own code) as two PNGs, so that an author can
// see the walls, spaces and openings the simulation will use before running it.
//
//   absl::StatusOr<std::vector<PreviewFile>> files =
//       WriteScenarioPreview("scenarios/flat.textproto", scenario, "out/preview");
//   for (const PreviewFile& file : *files) std::puts(PreviewLine(file).c_str());
//
// The plan is a horizontal slice at 1.5 m above the floor (or mid-height in a lower room) seen
// from above, x to the right and z down; the section a vertical slice at the room's middle z,
// x to the right and y up. Both show the interior plus the one wall layer around it (so that
// openings to the outside show), one square block of PreviewPixelsPerCell pixels per cell.
// Colours: solid cells dark grey, each space's free cells a light colour of a fixed palette
// (space index modulo its size), an internal opening's cells orange when open, a closed
// opening's cells red, an open opening to the outside green, fires red (the burner square on
// the plan, a bar of the burner's width on the section), probes blue dots.
//
// Errors: the cell map's InvalidArgument for a room it rejects (not for a validated scenario);
// WriteScenarioPreview also fails with the errno-derived code (path and reason in the message)
// when DIR cannot be created or a PNG cannot be written. Thread-safety: stateless.
#ifndef SMOKE_CLIENT_SCENARIO_PREVIEW_H_
#define SMOKE_CLIENT_SCENARIO_PREVIEW_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "image/rgb_image.h"
#include "smoke/v1/scenario.pb.h"

namespace smoke::client {

// The colours of a preview, for readers of its pixels (tests, a legend).
inline constexpr image::Rgb kPreviewSolid{64, 64, 64};
inline constexpr image::Rgb kPreviewInternalOpen{255, 165, 0};
inline constexpr image::Rgb kPreviewClosedOpening{200, 30, 30};
inline constexpr image::Rgb kPreviewOutsideOpen{40, 180, 60};
inline constexpr image::Rgb kPreviewFire{255, 0, 0};
inline constexpr image::Rgb kPreviewProbe{30, 60, 230};
// Space s's free cells: kPreviewSpacePalette[s % size].
inline constexpr image::Rgb kPreviewSpacePalette[] = {
    {255, 236, 179}, {187, 222, 251}, {200, 230, 201}, {225, 190, 231},
    {255, 205, 210}, {178, 235, 242}, {240, 244, 195}, {215, 204, 200}};

// One rendered slice.
struct PreviewImage {
  image::RgbImage image{1, 1, {}};
  int cell_px = 0;          // pixels per cell side
  std::string description;  // e.g. "plan at y = 1.50 m, x right, z down"
};

// Pixels per cell side for a slice `cells_across` x `cells_down` cells: the longer side about
// 800 px, at least 2 px per cell.
int PreviewPixelsPerCell(int cells_across, int cells_down);

// The plan and the section of `scenario` (a validated one).
absl::StatusOr<PreviewImage> RenderPlan(const smoke::v1::Scenario& scenario);
absl::StatusOr<PreviewImage> RenderSection(const smoke::v1::Scenario& scenario);

// A written preview image.
struct PreviewFile {
  std::string path;
  int width = 0;
  int height = 0;
  std::string description;
};

// Creates `dir` if missing and writes "<stem>-plan.png" and "<stem>-section.png" there, stem
// being `scenario_path`'s file name without its extension.
absl::StatusOr<std::vector<PreviewFile>> WriteScenarioPreview(
    const std::string& scenario_path, const smoke::v1::Scenario& scenario,
    const std::string& dir);

// "preview: PATH (W x H px, DESCRIPTION)".
std::string PreviewLine(const PreviewFile& file);

}  // namespace smoke::client

#endif  // SMOKE_CLIENT_SCENARIO_PREVIEW_H_
