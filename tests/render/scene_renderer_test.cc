// SceneRenderer on the machine's EGL (llvmpipe where there is no GPU): what each part of a
// scene puts where in the image. Image regions come from projecting room points with the same
// camera (ViewTransform), never from hard-coded pixel coordinates, and effects are measured
// against a render of the same view without the part under test; lit surfaces are compared with
// the colour scene_style.h says they have.
#include "client/render/scene_renderer.h"

#include <spng.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "client/render/building_mask.h"
#include "client/render/scene_style.h"
#include "client/render/view_transform.h"
#include "gtest/gtest.h"
#include "tests/render/render_test_util.h"
#include "tests/support/status_matchers.h"

namespace smoke::render {
namespace {

using ::smoke::render::testing::Cluster;
using ::smoke::render::testing::MakeGrid;
using ::smoke::render::testing::MakeParticles;
using ::smoke::render::testing::MeanAbsDifference;
using ::smoke::render::testing::MeanOf;
using ::smoke::render::testing::Region;
using ::smoke::render::testing::RegionAround;
using ::smoke::render::testing::RegionOf;
using ::smoke::render::testing::Rgb;
using ::smoke::render::testing::TwoSpaceRoomInfo;
using ::smoke::testing::StatusIs;

constexpr Vec3 kRoom = {8.0f, 3.0f, 6.0f};  // the closed-room scenario's interior
constexpr double kCell = 0.125;
constexpr std::array<int, 3> kCells = {64, 24, 48};
constexpr int kWidth = 320;
constexpr int kHeight = 180;

// Looking at the back wall (z = 6) through the open front (z = 0) from outside: the upper and
// the lower half of the room are the upper and the lower half of the image.
Camera SideCamera() { return Camera{{4.0f, 1.5f, -5.0f}, {4.0f, 1.5f, 3.0f}, 50.0f}; }

class RenderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    RenderSettings settings;
    settings.width = kWidth;
    settings.height = kHeight;
    absl::StatusOr<std::unique_ptr<SceneRenderer>> renderer = SceneRenderer::Create(settings);
    if (!renderer.ok() && renderer.status().code() == absl::StatusCode::kUnavailable &&
        testing::EglSwitchedOff()) {
      GTEST_SKIP() << "EGL switched off: " << renderer.status();
    }
    ASSERT_TRUE(renderer.ok()) << renderer.status();
    renderer_ = *std::move(renderer);
  }

  Image RenderOrDie(const SceneInput& scene, const Camera& camera) {
    absl::StatusOr<Image> image = renderer_->Render(scene, camera);
    EXPECT_TRUE(image.ok()) << image.status();
    if (!image.ok()) return Image{};
    EXPECT_EQ(image->width, kWidth);
    EXPECT_EQ(image->height, kHeight);
    EXPECT_EQ(image->rgba.size(), size_t{kWidth} * kHeight * 4);
    // SMOKE_RENDER_TEST_OUT=dir keeps every rendered image for a look.
    if (const char* out = std::getenv("SMOKE_RENDER_TEST_OUT"); out != nullptr && *out != '\0') {
      const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
      const std::string path =
          std::string(out) + "/" + name + "_" + std::to_string(renders_++) + ".png";
      EXPECT_TRUE(WritePng(*image, path).ok());
    }
    return *std::move(image);
  }

  ViewTransform ViewOf(const Camera& camera, const Vec3& room = kRoom) {
    absl::StatusOr<ViewTransform> view = ViewTransform::Create(camera, kWidth, kHeight, room);
    EXPECT_TRUE(view.ok()) << view.status();
    return *std::move(view);
  }

  std::unique_ptr<SceneRenderer> renderer_;
  int renders_ = 0;
};

// The mean colour of `region` is `kind`'s lit colour on `face`, within `tolerance` levels per
// channel.
void ExpectShaded(const Rgb& mean, CellKind kind, Face face, double tolerance) {
  const Rgb3 want = ShadedColor(kind, face);
  EXPECT_NEAR(mean.r, 255.0 * static_cast<double>(want[0]), tolerance);
  EXPECT_NEAR(mean.g, 255.0 * static_cast<double>(want[1]), tolerance);
  EXPECT_NEAR(mean.b, 255.0 * static_cast<double>(want[2]), tolerance);
}

BuildingMask TwoSpaceMask(bool door_open) {
  absl::StatusOr<BuildingMask> mask =
      BuildingMask::FromRoomInfo(TwoSpaceRoomInfo(door_open, false));
  EXPECT_TRUE(mask.ok()) << mask.status();
  return *std::move(mask);
}

TEST_F(RenderTest, AnEmptyRoomShowsItsLitFloorAndFarWallsAndNothingElse) {
  const Camera camera = DefaultCamera(kRoom);
  const ViewTransform view = ViewOf(camera);
  const Image empty = RenderOrDie({kRoom, nullptr, nullptr}, camera);
  ASSERT_FALSE(empty.rgba.empty());
  // From above the (0, 0) corner: the floor, and the far walls' insides, each its material's
  // colour under the light; the near walls and the ceiling face away (the cut-away).
  // (A floor point between the grid's lines, which crowd at this size: their anti-aliased
  // edges reach it.)
  ExpectShaded(MeanOf(empty, RegionAround(view, {5.25f, 0.0f, 4.25f}, 0)), CellKind::kFloor,
               Face::kPlusY, 6.0);
  ExpectShaded(MeanOf(empty, RegionAround(view, {4.5f, 1.5f, 6.0f}, 2)), CellKind::kWall,
               Face::kMinusZ, 3.0);
  ExpectShaded(MeanOf(empty, RegionAround(view, {8.0f, 1.5f, 3.5f}, 2)), CellKind::kWall,
               Face::kMinusX, 3.0);
  // Walls facing the light are lighter than walls facing away.
  EXPECT_GT(ShadedColor(CellKind::kWall, Face::kMinusZ)[0],
            ShadedColor(CellKind::kWall, Face::kPlusZ)[0] + 0.1f);
  // Every pixel is opaque.
  for (size_t i = 3; i < empty.rgba.size(); i += 4) ASSERT_EQ(empty.rgba[i], 255);
  // An all-zero grid and an empty batch change nothing; no building is the room box.
  const codec::DecodedGrid zero = MakeGrid(kCells, kCell, [](float, float, float) { return 0.0f; });
  const codec::DecodedParticles none = MakeParticles(kRoom, {});
  const Image with_nothing = RenderOrDie({kRoom, &zero, &none}, camera);
  EXPECT_EQ(MeanAbsDifference(empty, with_nothing, testing::WholeImage(empty)), 0.0);
  const BuildingMask box = BuildingMask::WholeRoom(kRoom);
  const Image with_box = RenderOrDie({kRoom, nullptr, nullptr, &box}, camera);
  EXPECT_EQ(MeanAbsDifference(empty, with_box, testing::WholeImage(empty)), 0.0);
}

TEST_F(RenderTest, TheFloorGridMarksEveryMetre) {
  const Camera camera{{4.0f, 8.0f, 3.0f}, {4.0f, 0.0f, 3.0f}, 60.0f};  // from straight above
  const ViewTransform view = ViewOf(camera);
  const Image empty = RenderOrDie({kRoom, nullptr, nullptr}, camera);
  // Along the floor at z = 4.25 m, the line at x = 4 m is darker than the floor between lines.
  const Rgb on_line = MeanOf(empty, RegionAround(view, {4.0f, 0.0f, 4.25f}, 0));
  const Rgb between = MeanOf(empty, RegionAround(view, {3.75f, 0.0f, 4.25f}, 0));
  EXPECT_LT(on_line.luminance(), between.luminance() - 20.0);
  ExpectShaded(between, CellKind::kFloor, Face::kPlusY, 3.0);
}

TEST_F(RenderTest, ADenseUpperLayerDarkensTheUpperHalfAndLeavesTheLowerHalfClear) {
  const Camera camera = SideCamera();
  const ViewTransform view = ViewOf(camera);
  const codec::DecodedGrid layer =
      MakeGrid(kCells, kCell, [](float, float y, float) { return y > 1.5f ? 16.0f : 0.0f; });
  const Image empty = RenderOrDie({kRoom, nullptr, nullptr}, camera);
  const Image smoky = RenderOrDie({kRoom, &layer, nullptr}, camera);
  // The back wall's upper and lower bands, over the same columns.
  const Region upper = RegionOf(view, {{2.0f, 2.0f, 6.0f}, {6.0f, 2.8f, 6.0f}});
  const Region lower = RegionOf(view, {{2.0f, 0.3f, 6.0f}, {6.0f, 1.0f, 6.0f}});
  ASSERT_GT(upper.pixels(), 100);
  ASSERT_GT(lower.pixels(), 100);
  ASSERT_EQ(upper.x0, lower.x0);
  ASSERT_LT(upper.y1, lower.y0);  // upper band above the lower one in the image
  const Rgb smoky_upper = MeanOf(smoky, upper);
  const Rgb smoky_lower = MeanOf(smoky, lower);
  EXPECT_LT(smoky_upper.luminance(), smoky_lower.luminance() - 60.0);
  EXPECT_LT(smoky_upper.saturation(), 10.0);  // grey smoke
  EXPECT_LT(smoky_upper.luminance(), MeanOf(empty, upper).luminance() - 60.0);
  // Below the layer the view is as clear as in the empty room.
  EXPECT_LT(MeanAbsDifference(empty, smoky, lower), 2.0);
}

TEST_F(RenderTest, ThinSmokeDimsLessThanThickSmoke) {
  const Camera camera = SideCamera();
  const ViewTransform view = ViewOf(camera);
  const Region upper = RegionOf(view, {{2.0f, 2.0f, 6.0f}, {6.0f, 2.8f, 6.0f}});
  const Image empty = RenderOrDie({kRoom, nullptr, nullptr}, camera);
  double previous = MeanOf(empty, upper).luminance();
  for (float density : {0.1f, 0.4f, 2.0f}) {
    const codec::DecodedGrid layer = MakeGrid(
        kCells, kCell, [density](float, float y, float) { return y > 1.5f ? density : 0.0f; });
    const double luminance =
        MeanOf(RenderOrDie({kRoom, &layer, nullptr}, camera), upper).luminance();
    EXPECT_LT(luminance, previous - 3.0) << "density " << density;
    previous = luminance;
  }
}

TEST_F(RenderTest, ParticlesShowAsGreyPuffsWhereTheyProjectAndHotOnesAreBrighter) {
  const Camera camera = SideCamera();
  const ViewTransform view = ViewOf(camera);
  const Vec3 hot_centre = {2.5f, 2.6f, 4.0f};
  const Vec3 cold_centre = {5.5f, 2.6f, 4.0f};
  std::vector<testing::TestParticle> list = Cluster(hot_centre, 0.2f, 400, 1.0f);
  for (const testing::TestParticle& p : Cluster(cold_centre, 0.2f, 400, 0.0f)) list.push_back(p);
  const codec::DecodedParticles batch = MakeParticles(kRoom, list);
  const Image empty = RenderOrDie({kRoom, nullptr, nullptr}, camera);
  const Image with_particles = RenderOrDie({kRoom, nullptr, &batch}, camera);
  const Region hot = RegionAround(view, hot_centre, 2);
  const Region cold = RegionAround(view, cold_centre, 2);
  EXPECT_GT(MeanAbsDifference(empty, with_particles, hot), 25.0);
  EXPECT_GT(MeanAbsDifference(empty, with_particles, cold), 25.0);
  // Grey, hot or cold (no orange): heat brightens a puff, never tints it.
  EXPECT_LT(MeanOf(with_particles, hot).saturation(), 6.0);
  EXPECT_LT(MeanOf(with_particles, cold).saturation(), 6.0);
  EXPECT_GT(MeanOf(with_particles, hot).luminance(),
            MeanOf(with_particles, cold).luminance() + 20.0);
  // Away from the clusters nothing changed: the middle of the band under the ceiling, the walls.
  EXPECT_LT(MeanAbsDifference(empty, with_particles, RegionAround(view, {4.0f, 2.6f, 4.0f}, 2)),
            1.0);
  EXPECT_LT(MeanAbsDifference(empty, with_particles, RegionOf(view, {{1.0f, 0.2f, 6.0f},
                                                                     {7.0f, 1.5f, 6.0f}})),
            1.0);
  // With particles switched off in the settings, the batch draws nothing.
  RenderSettings off;
  off.width = kWidth;
  off.height = kHeight;
  off.particles = false;
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<SceneRenderer> renderer, SceneRenderer::Create(off));
  SMOKE_ASSERT_OK_AND_ASSIGN(Image no_particles,
                             renderer->Render({kRoom, nullptr, &batch}, camera));
  EXPECT_EQ(MeanAbsDifference(empty, no_particles, testing::WholeImage(empty)), 0.0);
}

TEST_F(RenderTest, SmokeInFrontHidesParticlesBehindIt) {
  const Camera camera = SideCamera();
  const ViewTransform view = ViewOf(camera);
  const Vec3 centre = {4.0f, 2.5f, 5.0f};
  const codec::DecodedParticles batch = MakeParticles(kRoom, Cluster(centre, 0.2f, 400, 1.0f));
  // A dense slab between the camera and the particles (z in [1, 3)), and the same slab behind
  // them (z in [5.5, 6)).
  const codec::DecodedGrid in_front = MakeGrid(kCells, kCell, [](float, float y, float z) {
    return y > 1.5f && z > 1.0f && z < 3.0f ? 16.0f : 0.0f;
  });
  const codec::DecodedGrid behind = MakeGrid(kCells, kCell, [](float, float y, float z) {
    return y > 1.5f && z > 5.5f ? 16.0f : 0.0f;
  });
  const Region at = RegionAround(view, centre, 2);
  const double hidden = MeanAbsDifference(RenderOrDie({kRoom, &in_front, nullptr}, camera),
                                          RenderOrDie({kRoom, &in_front, &batch}, camera), at);
  const double shown = MeanAbsDifference(RenderOrDie({kRoom, &behind, nullptr}, camera),
                                         RenderOrDie({kRoom, &behind, &batch}, camera), at);
  EXPECT_LT(hidden, 1.0);
  EXPECT_GT(shown, 40.0);
}

TEST_F(RenderTest, Lod1RegionOfInterestGridsLandWhereTheirCellsAre) {
  const Camera camera = SideCamera();
  const ViewTransform view = ViewOf(camera);
  // A dense box over x [2, 4), y [1.5, 3), z [2, 4) m, sent two ways: as a lod 1 region of
  // interest holding only the box, and as the full lod 0 grid.
  codec::DecodedGrid roi;
  roi.geometry.nx = kCells[0];
  roi.geometry.ny = kCells[1];
  roi.geometry.nz = kCells[2];
  roi.geometry.cell_size_m = kCell;
  roi.geometry.lod = 1;
  roi.geometry.origin = {8, 6, 8};  // coded cells of 2x2x2 grid cells: 2 m, 1.5 m, 2 m
  roi.geometry.size = {8, 6, 8};
  roi.values.assign(8 * 6 * 8, 16.0f * 8.0f);  // 16 particles in each of the 8 cells covered
  const codec::DecodedGrid full = MakeGrid(kCells, kCell, [](float x, float y, float z) {
    return x > 2.0f && x < 4.0f && y > 1.5f && z > 2.0f && z < 4.0f ? 16.0f : 0.0f;
  });
  const Image empty = RenderOrDie({kRoom, nullptr, nullptr}, camera);
  const Image from_roi = RenderOrDie({kRoom, &roi, nullptr}, camera);
  const Image from_full = RenderOrDie({kRoom, &full, nullptr}, camera);
  // Inside the box's projection: dark in both; beside it on either side: untouched.
  const Region inside = RegionAround(view, {3.0f, 2.25f, 2.0f}, 3);
  EXPECT_LT(MeanOf(from_roi, inside).luminance(), MeanOf(empty, inside).luminance() - 60.0);
  EXPECT_LT(MeanOf(from_full, inside).luminance(), MeanOf(empty, inside).luminance() - 60.0);
  // (Points beside the box's front face: the rays through them miss the box.)
  for (const Vec3& beside : {Vec3{1.0f, 2.25f, 2.0f}, Vec3{6.0f, 2.25f, 2.0f},
                             Vec3{3.0f, 0.5f, 2.0f}}) {
    const Region r = RegionAround(view, beside, 3);
    EXPECT_LT(MeanAbsDifference(empty, from_roi, r), 1.0);
    EXPECT_LT(MeanAbsDifference(empty, from_full, r), 1.0);
  }
  // The two encodings agree but for the box's edges (the full grid blends into its empty
  // neighbours there).
  EXPECT_LT(MeanAbsDifference(from_roi, from_full, testing::WholeImage(empty)), 3.0);
}

TEST_F(RenderTest, ABuildingShowsLitWallsAndSmokeOverADenseSpaceIsDarkerThanClearAir) {
  const Vec3 room = testing::kTwoSpaceRoom;
  const BuildingMask building = TwoSpaceMask(/*door_open=*/true);
  // From above the east space, looking down over the inner wall into the west one.
  const Camera camera{{3.4f, 7.0f, 1.0f}, {1.8f, 0.0f, 1.0f}, 50.0f};
  const ViewTransform view = ViewOf(camera, room);
  const Image clear = RenderOrDie({room, nullptr, nullptr, &building}, camera);
  // The inner wall's east side (facing +x, away from the light: ambient alone), its top, and
  // the obstacle's top, each its material's lit colour.
  ExpectShaded(MeanOf(clear, RegionAround(view, {2.0f, 1.5f, 0.3f}, 1)), CellKind::kWall,
               Face::kPlusX, 3.0);
  ExpectShaded(MeanOf(clear, RegionAround(view, {1.875f, 2.0f, 1.7f}, 0)), CellKind::kWall,
               Face::kPlusY, 3.0);
  ExpectShaded(MeanOf(clear, RegionAround(view, {2.75f, 0.5f, 0.5f}, 1)), CellKind::kObstacle,
               Face::kPlusY, 3.0);
  // Soot at twice full density in the west space, clear air in the east.
  const codec::DecodedGrid smoke =
      MakeGrid(testing::kTwoSpaceCells, testing::kTwoSpaceCell,
               [](float x, float, float) { return x < 1.75f ? 16.0f : 0.0f; });
  const Image smoky = RenderOrDie({room, &smoke, nullptr, &building}, camera);
  const Region west_floor = RegionAround(view, {0.75f, 0.0f, 1.25f}, 1);
  const Region east_floor = RegionAround(view, {3.25f, 0.0f, 1.25f}, 1);
  ExpectShaded(MeanOf(clear, west_floor), CellKind::kFloor, Face::kPlusY, 3.0);
  ExpectShaded(MeanOf(clear, east_floor), CellKind::kFloor, Face::kPlusY, 3.0);
  const Rgb dense = MeanOf(smoky, west_floor);
  EXPECT_LT(dense.luminance(), MeanOf(smoky, east_floor).luminance() - 100.0);
  EXPECT_LT(dense.luminance(), 50.0);  // dense soot is near black
  EXPECT_LT(dense.saturation(), 4.0);  // and grey
  EXPECT_LT(MeanAbsDifference(clear, smoky, east_floor), 1.0);  // clear air changes nothing
}

TEST_F(RenderTest, AClosedDoorIsAFilledPaneAndAnOpenOneAnOutline) {
  const Vec3 room = testing::kTwoSpaceRoom;
  // Inside the east space, facing the door in the inner wall.
  const Camera camera{{3.8f, 1.2f, 1.0f}, {2.0f, 0.9f, 1.0f}, 60.0f};
  const ViewTransform view = ViewOf(camera, room);
  const BuildingMask closed = TwoSpaceMask(false);
  const BuildingMask open = TwoSpaceMask(true);
  const Image shut_image = RenderOrDie({room, nullptr, nullptr, &closed}, camera);
  const Image open_image = RenderOrDie({room, nullptr, nullptr, &open}, camera);
  const Region door = RegionAround(view, {2.0f, 0.75f, 1.0f}, 2);
  ExpectShaded(MeanOf(shut_image, door), CellKind::kDoor, Face::kPlusX, 3.0);
  // Open, the ray through the door meets the west space's far wall (x = 0, facing +x).
  ExpectShaded(MeanOf(open_image, door), CellKind::kWall, Face::kPlusX, 3.0);
  // The open door's outline runs along its top edge; the closed one has none.
  const auto greenest = [](const Image& image, const Region& r) {
    double best = -255.0;
    for (int y = r.y0; y < r.y1; ++y) {
      for (int x = r.x0; x < r.x1; ++x) {
        const Rgb p = testing::PixelAt(image, x, y);
        best = std::max(best, p.g - 0.5 * (p.r + p.b));
      }
    }
    return best;
  };
  const Region top_edge = RegionAround(view, {2.0f, 1.5f, 1.0f}, 1);
  EXPECT_GT(greenest(open_image, top_edge), 100.0);
  EXPECT_LT(greenest(shut_image, top_edge), 10.0);
  // Beside the door the wall is the same either way.
  EXPECT_EQ(MeanAbsDifference(shut_image, open_image, RegionAround(view, {2.0f, 1.0f, 0.3f}, 2)),
            0.0);
}

TEST_F(RenderTest, FromOutsideTheNearHullWallDropsAwayAndTheInsideShows) {
  const Vec3 room = testing::kTwoSpaceRoom;
  const BuildingMask building = TwoSpaceMask(true);
  // Outside the x = 0 wall, level with the middle of the room, looking in.
  const Camera camera{{-3.0f, 1.0f, 1.0f}, {2.0f, 1.0f, 1.0f}, 50.0f};
  const ViewTransform view = ViewOf(camera, room);
  const Image image = RenderOrDie({room, nullptr, nullptr, &building}, camera);
  // The inner wall's west side (facing -x) shows through the near hull wall.
  ExpectShaded(MeanOf(image, RegionAround(view, {1.75f, 1.0f, 0.4f}, 2)), CellKind::kWall,
               Face::kMinusX, 3.0);
  // The ceiling's underside shows from below it.
  ExpectShaded(MeanOf(image, RegionAround(view, {1.0f, 2.0f, 1.0f}, 1)), CellKind::kCeiling,
               Face::kMinusY, 3.0);
}

TEST_F(RenderTest, TheVolumeSwitchLeavesOnlyTheRoom) {
  RenderSettings settings;
  settings.width = kWidth;
  settings.height = kHeight;
  settings.volume = false;
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<SceneRenderer> no_volume,
                             SceneRenderer::Create(settings));
  const codec::DecodedGrid layer =
      MakeGrid(kCells, kCell, [](float, float y, float) { return y > 1.5f ? 16.0f : 0.0f; });
  const Image empty = RenderOrDie({kRoom, nullptr, nullptr}, SideCamera());
  SMOKE_ASSERT_OK_AND_ASSIGN(Image image,
                             no_volume->Render({kRoom, &layer, nullptr}, SideCamera()));
  EXPECT_EQ(MeanAbsDifference(empty, image, testing::WholeImage(empty)), 0.0);
}

TEST_F(RenderTest, BadInputsAreInvalidArgumentAndNamed) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const SceneInput room{kRoom, nullptr, nullptr};
  EXPECT_THAT(renderer_->Render(room, Camera{{nan, 1.0f, 1.0f}, {1.0f, 1.0f, 2.0f}, 60.0f}),
              StatusIs(absl::StatusCode::kInvalidArgument, "finite"));
  EXPECT_THAT(renderer_->Render(room, Camera{{1.0f, 1.0f, 1.0f}, {1.0f, 1.0f, 1.0f}, 60.0f}),
              StatusIs(absl::StatusCode::kInvalidArgument, "coincide"));
  EXPECT_THAT(renderer_->Render(room, Camera{{1.0f, 1.0f, 1.0f}, {1.0f, 1.0f, 2.0f}, 180.0f}),
              StatusIs(absl::StatusCode::kInvalidArgument, "vertical_fov_deg"));
  EXPECT_THAT(renderer_->Render({{8.0f, -3.0f, 6.0f}, nullptr, nullptr}, SideCamera()),
              StatusIs(absl::StatusCode::kInvalidArgument, "room_size_m"));

  codec::DecodedGrid grid = MakeGrid(kCells, kCell, [](float, float, float) { return 1.0f; });
  grid.values.pop_back();
  EXPECT_THAT(renderer_->Render({kRoom, &grid, nullptr}, SideCamera()),
              StatusIs(absl::StatusCode::kInvalidArgument, "grid.values"));
  grid.values.push_back(nan);
  EXPECT_THAT(renderer_->Render({kRoom, &grid, nullptr}, SideCamera()),
              StatusIs(absl::StatusCode::kInvalidArgument, "grid.values["));
  grid.values.back() = 1.0f;
  grid.geometry.origin = {1, 0, 0};  // the region would run past the grid's last cell
  EXPECT_THAT(renderer_->Render({kRoom, &grid, nullptr}, SideCamera()),
              StatusIs(absl::StatusCode::kInvalidArgument, "region of interest on axis 0"));
  grid.geometry.origin = {0, 0, 0};
  grid.geometry.lod = 3;
  EXPECT_THAT(renderer_->Render({kRoom, &grid, nullptr}, SideCamera()),
              StatusIs(absl::StatusCode::kInvalidArgument, "grid.geometry.lod"));

  codec::DecodedParticles batch = MakeParticles(kRoom, Cluster({1.0f, 1.0f, 1.0f}, 0.1f, 10, 0.5f));
  batch.heat.pop_back();
  EXPECT_THAT(renderer_->Render({kRoom, nullptr, &batch}, SideCamera()),
              StatusIs(absl::StatusCode::kInvalidArgument, "particles"));
  batch.heat.push_back(0.5f);
  batch.y[3] = nan;
  EXPECT_THAT(renderer_->Render({kRoom, nullptr, &batch}, SideCamera()),
              StatusIs(absl::StatusCode::kInvalidArgument, "position 3"));
  // The renderer still works after every refusal.
  EXPECT_TRUE(renderer_->Render(room, SideCamera()).ok());
}

TEST(RenderSettingsTest, BadSizesAndSettingsAreInvalidArgument) {
  for (auto [w, h] : {std::pair{0, 10}, std::pair{10, 0}, std::pair{-5, 10},
                      std::pair{kMaxImageSize + 1, 10}, std::pair{10, kMaxImageSize + 1}}) {
    RenderSettings settings;
    settings.width = w;
    settings.height = h;
    EXPECT_THAT(SceneRenderer::Create(settings),
                StatusIs(absl::StatusCode::kInvalidArgument, "image size"))
        << w << "x" << h;
  }
  RenderSettings settings;
  settings.full_density = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THAT(SceneRenderer::Create(settings),
              StatusIs(absl::StatusCode::kInvalidArgument, "full_density"));
  settings = RenderSettings{};
  settings.particle_opacity = 1.5f;
  EXPECT_THAT(SceneRenderer::Create(settings),
              StatusIs(absl::StatusCode::kInvalidArgument, "particle_opacity"));
}

TEST(RenderUnavailableTest, NoEglDeviceIsUnavailable) {
  const char* old = std::getenv("SMOKE_GPU_DEVICE");
  const std::string saved = old != nullptr ? old : "";
  setenv("SMOKE_GPU_DEVICE", "none", 1);
  EXPECT_THAT(SceneRenderer::Create({}),
              StatusIs(absl::StatusCode::kUnavailable, "scene renderer: no EGL device"));
  if (old != nullptr) {
    setenv("SMOKE_GPU_DEVICE", saved.c_str(), 1);
  } else {
    unsetenv("SMOKE_GPU_DEVICE");
  }
}

// Reads an 8-bit RGBA PNG back with libspng.
absl::StatusOr<Image> ReadPng(const std::string& path) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) return absl::NotFoundError(path);
  spng_ctx* ctx = spng_ctx_new(0);
  spng_set_png_file(ctx, file);
  spng_ihdr ihdr{};
  Image image;
  size_t size = 0;
  int error = spng_get_ihdr(ctx, &ihdr);
  if (error == 0) error = spng_decoded_image_size(ctx, SPNG_FMT_RGBA8, &size);
  if (error == 0) {
    image.width = static_cast<int>(ihdr.width);
    image.height = static_cast<int>(ihdr.height);
    image.rgba.resize(size);
    error = spng_decode_image(ctx, image.rgba.data(), size, SPNG_FMT_RGBA8, 0);
  }
  spng_ctx_free(ctx);
  std::fclose(file);
  if (error != 0) return absl::DataLossError(spng_strerror(error));
  EXPECT_EQ(ihdr.color_type, SPNG_COLOR_TYPE_TRUECOLOR_ALPHA);
  EXPECT_EQ(ihdr.bit_depth, 8);
  return image;
}

TEST_F(RenderTest, WritePngRoundTripsThePixels) {
  const codec::DecodedGrid layer =
      MakeGrid(kCells, kCell, [](float, float y, float) { return y > 2.0f ? 8.0f : 0.0f; });
  const Image image = RenderOrDie({kRoom, &layer, nullptr}, DefaultCamera(kRoom));
  const std::string path =
      (std::filesystem::temp_directory_path() /
       ("render_test_" + std::to_string(getpid()) + ".png"))
          .string();
  ASSERT_TRUE(WritePng(image, path).ok());
  SMOKE_ASSERT_OK_AND_ASSIGN(Image back, ReadPng(path));
  std::filesystem::remove(path);
  EXPECT_EQ(back.width, image.width);
  EXPECT_EQ(back.height, image.height);
  EXPECT_TRUE(back.rgba == image.rgba);
}

TEST(RenderPngTest, BadImagesAndPathsAreRefused) {
  Image image;
  image.width = 4;
  image.height = 2;
  image.rgba.assign(4 * 2 * 4 - 1, 0);
  EXPECT_THAT(WritePng(image, "/tmp/never.png"),
              StatusIs(absl::StatusCode::kInvalidArgument, "expected width * height * 4"));
  image.rgba.push_back(0);
  EXPECT_THAT(WritePng(image, "/nonexistent-dir/x.png"),
              StatusIs(absl::StatusCode::kNotFound, "/nonexistent-dir/x.png"));
}

}  // namespace
}  // namespace smoke::render
