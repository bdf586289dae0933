// Camera: the command-line form (--camera_eye, --camera_target, --fov_deg) and its refusals,
// the default view that frames a whole building, and how a choice fills in from the default.
#include "client/render/camera.h"

#include <cmath>
#include <limits>
#include <optional>

#include "client/render/view_transform.h"
#include "gtest/gtest.h"
#include "tests/support/status_matchers.h"

namespace smoke::render {
namespace {

using ::smoke::testing::StatusIs;

TEST(CameraChoiceTest, ParsesPointsAndTheFieldOfView) {
  absl::StatusOr<CameraChoice> choice = ParseCameraChoice("5, 9.5,-4", "5,0,2.5", 40.0);
  ASSERT_TRUE(choice.ok()) << choice.status();
  EXPECT_EQ(choice->eye_m, (std::array<float, 3>{5.0f, 9.5f, -4.0f}));
  EXPECT_EQ(choice->target_m, (std::array<float, 3>{5.0f, 0.0f, 2.5f}));
  EXPECT_EQ(choice->vertical_fov_deg, 40.0f);
  // Nothing given: nothing chosen.
  choice = ParseCameraChoice("", "", std::nullopt);
  ASSERT_TRUE(choice.ok()) << choice.status();
  EXPECT_FALSE(choice->eye_m.has_value());
  EXPECT_FALSE(choice->target_m.has_value());
  EXPECT_FALSE(choice->vertical_fov_deg.has_value());
}

TEST(CameraChoiceTest, BadValuesAreInvalidArgumentNamingTheFlag) {
  const std::optional<double> none;
  EXPECT_THAT(ParseCameraChoice("1,2", "", none),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "--camera_eye: want x,y,z (three numbers, metres), got \"1,2\""));
  EXPECT_THAT(ParseCameraChoice("1,2,3,4", "", none),
              StatusIs(absl::StatusCode::kInvalidArgument, "--camera_eye: want x,y,z"));
  EXPECT_THAT(
      ParseCameraChoice("", "1,up,3", none),
      StatusIs(absl::StatusCode::kInvalidArgument, "--camera_target: y \"up\" is not a number"));
  EXPECT_THAT(
      ParseCameraChoice("1,2,nan", "", none),
      StatusIs(absl::StatusCode::kInvalidArgument, "--camera_eye: z \"nan\" is not finite"));
  EXPECT_THAT(
      ParseCameraChoice("inf,2,3", "", none),
      StatusIs(absl::StatusCode::kInvalidArgument, "--camera_eye: x \"inf\" is not finite"));
  EXPECT_THAT(ParseCameraChoice("1e39,2,3", "", none),  // finite in double, not in float
              StatusIs(absl::StatusCode::kInvalidArgument, "is not finite"));
  for (double fov : {0.0, 180.0, -10.0, 400.0, std::numeric_limits<double>::quiet_NaN(),
                     std::numeric_limits<double>::infinity()}) {
    EXPECT_THAT(ParseCameraChoice("", "", fov),
                StatusIs(absl::StatusCode::kInvalidArgument,
                         "--fov_deg: must be finite and in (0, 180) degrees"))
        << fov;
  }
  EXPECT_THAT(ParseCameraChoice("1,2,3", "1,2,3", none),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "--camera_eye and --camera_target: both are (1, 2, 3)"));
}

TEST(DefaultCameraTest, FramesTheWholeBoxFromAboveItsLowCorner) {
  for (const Vec3& room : {Vec3{10.0f, 2.4f, 5.0f}, Vec3{8.0f, 3.0f, 6.0f}, Vec3{2.0f, 6.0f, 2.0f},
                           Vec3{40.0f, 8.0f, 30.0f}}) {
    for (float aspect : {16.0f / 9.0f, 1.0f, 0.5f}) {
      const Camera camera = DefaultCamera(room, aspect);
      // Above the room, outside its (0, 0) corner, aimed at the box's middle.
      EXPECT_GT(camera.eye_m[1], room[1]);
      EXPECT_LT(camera.eye_m[0], 0.0f);
      EXPECT_LT(camera.eye_m[2], 0.0f);
      EXPECT_FLOAT_EQ(camera.target_m[0], 0.5f * room[0]);
      EXPECT_FLOAT_EQ(camera.target_m[2], 0.5f * room[2]);
      // Every corner inside the image; the nearest distance that does it (some corner close to
      // an edge).
      const int height = 360;
      const int width = static_cast<int>(std::lround(height * aspect));
      absl::StatusOr<ViewTransform> view = ViewTransform::Create(camera, width, height, room);
      ASSERT_TRUE(view.ok()) << view.status();
      float slack = 1e9f;
      for (int c = 0; c < 8; ++c) {
        const std::optional<Pixel> p = view->Project(
            {(c & 1) ? room[0] : 0.0f, (c & 2) ? room[1] : 0.0f, (c & 4) ? room[2] : 0.0f});
        ASSERT_TRUE(p.has_value());
        EXPECT_GE(p->x, 0.0f);
        EXPECT_LE(p->x, static_cast<float>(width));
        EXPECT_GE(p->y, 0.0f);
        EXPECT_LE(p->y, static_cast<float>(height));
        slack = std::min(
            {slack, p->x / width, 1.0f - p->x / width, p->y / height, 1.0f - p->y / height});
      }
      EXPECT_LT(slack, 0.03f) << room[0] << " " << aspect;
    }
  }
}

TEST(ResolveCameraTest, UnsetPartsComeFromTheDefault) {
  const Vec3 room = {10.0f, 2.4f, 5.0f};
  const Camera fallback = DefaultCamera(room, 2.0f);
  Camera camera = ResolveCamera({}, room, 2.0f);
  EXPECT_EQ(camera.eye_m, fallback.eye_m);
  EXPECT_EQ(camera.target_m, fallback.target_m);
  EXPECT_EQ(camera.vertical_fov_deg, kDefaultFovDeg);
  CameraChoice choice;
  choice.eye_m = Vec3{3.0f, 8.0f, 9.0f};
  camera = ResolveCamera(choice, room, 2.0f);
  EXPECT_EQ(camera.eye_m, (Vec3{3.0f, 8.0f, 9.0f}));
  EXPECT_EQ(camera.target_m, fallback.target_m);
  // A narrower field of view backs the default eye off.
  choice = CameraChoice{};
  choice.vertical_fov_deg = 30.0f;
  camera = ResolveCamera(choice, room, 2.0f);
  EXPECT_EQ(camera.vertical_fov_deg, 30.0f);
  EXPECT_LT(camera.eye_m[0], fallback.eye_m[0]);
}

}  // namespace
}  // namespace smoke::render
