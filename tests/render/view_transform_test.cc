// ViewTransform and DefaultCamera: pure camera arithmetic, no GL.
#include "client/render/view_transform.h"

#include <cmath>
#include <limits>

#include "gtest/gtest.h"
#include "tests/support/status_matchers.h"

namespace smoke::render {
namespace {

using ::smoke::testing::StatusIs;

TEST(RenderViewTransformTest, TheTargetIsAtTheCentreAndAxesPointTheRightWay) {
  const Camera camera{{4.0f, 1.5f, -5.0f}, {4.0f, 1.5f, 3.0f}, 50.0f};
  SMOKE_ASSERT_OK_AND_ASSIGN(ViewTransform view,
                             ViewTransform::Create(camera, 320, 180, {8.0f, 3.0f, 6.0f}));
  const std::optional<Pixel> centre = view.Project(camera.target_m);
  ASSERT_TRUE(centre.has_value());
  EXPECT_NEAR(centre->x, 160.0f, 1e-3f);
  EXPECT_NEAR(centre->y, 90.0f, 1e-3f);
  // Looking along +z with y up, +x is to the left in the image (right-handed frame).
  EXPECT_LT(view.Project({5.0f, 1.5f, 3.0f})->x, centre->x);
  EXPECT_LT(view.Project({4.0f, 2.5f, 3.0f})->y, centre->y);  // higher: nearer the top
  // The vertical field of view: a point at tan(25 deg) * distance above the target is on the
  // top edge.
  const float up = std::tan(25.0f * 3.14159265f / 180.0f) * 8.0f;
  EXPECT_NEAR(view.Project({4.0f, 1.5f + up, 3.0f})->y, 0.0f, 1e-2f);
  // Farther points have larger depth; points behind the eye do not project.
  EXPECT_LT(view.Project({4.0f, 1.5f, 1.0f})->depth, view.Project({4.0f, 1.5f, 5.0f})->depth);
  EXPECT_FALSE(view.Project({4.0f, 1.5f, -6.0f}).has_value());
  EXPECT_NEAR(view.ViewDepth({0.0f, 0.0f, 3.0f}), 8.0f, 1e-4f);
}

TEST(RenderViewTransformTest, LookingStraightDownWorks) {
  SMOKE_ASSERT_OK_AND_ASSIGN(
      ViewTransform view,
      ViewTransform::Create(Camera{{4.0f, 10.0f, 3.0f}, {4.0f, 0.0f, 3.0f}, 60.0f}, 100, 100,
                            {8.0f, 3.0f, 6.0f}));
  const std::optional<Pixel> p = view.Project({4.0f, 0.0f, 3.0f});
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR(p->x, 50.0f, 1e-3f);
  EXPECT_NEAR(p->y, 50.0f, 1e-3f);
}

TEST(RenderViewTransformTest, BadCamerasAndSizesAreInvalidArgument) {
  const Vec3 room = {8.0f, 3.0f, 6.0f};
  const float inf = std::numeric_limits<float>::infinity();
  EXPECT_THAT(ViewTransform::Create(Camera{{0, 0, 0}, {1, 0, 0}, 60.0f}, 0, 10, room),
              StatusIs(absl::StatusCode::kInvalidArgument, "image size 0x10"));
  EXPECT_THAT(ViewTransform::Create(Camera{{0, 0, 0}, {inf, 0, 0}, 60.0f}, 10, 10, room),
              StatusIs(absl::StatusCode::kInvalidArgument, "finite"));
  EXPECT_THAT(ViewTransform::Create(Camera{{0, 0, 0}, {1, 0, 0}, 0.0f}, 10, 10, room),
              StatusIs(absl::StatusCode::kInvalidArgument, "vertical_fov_deg"));
  EXPECT_THAT(ViewTransform::Create(Camera{{0, 0, 0}, {1, 0, 0}, 60.0f}, 10, 10, {0, 3, 6}),
              StatusIs(absl::StatusCode::kInvalidArgument, "room_size_m"));
}

TEST(RenderDefaultCameraTest, SeesEveryCornerOfTheRoom) {
  for (const Vec3& room : {Vec3{8.0f, 3.0f, 6.0f}, Vec3{3.0f, 2.5f, 3.0f},
                           Vec3{20.0f, 4.0f, 5.0f}, Vec3{1.0f, 6.0f, 1.0f}}) {
    const Camera camera = DefaultCamera(room);
    for (int w : {640, 1920}) {
      const int h = w * 9 / 16;
      SMOKE_ASSERT_OK_AND_ASSIGN(ViewTransform view, ViewTransform::Create(camera, w, h, room));
      for (int c = 0; c < 8; ++c) {
        const std::optional<Pixel> p = view.Project(
            {(c & 1) ? room[0] : 0.0f, (c & 2) ? room[1] : 0.0f, (c & 4) ? room[2] : 0.0f});
        ASSERT_TRUE(p.has_value()) << "corner " << c;
        EXPECT_GE(p->x, 0.0f);
        EXPECT_LE(p->x, static_cast<float>(w));
        EXPECT_GE(p->y, 0.0f);
        EXPECT_LE(p->y, static_cast<float>(h));
      }
    }
  }
}

}  // namespace
}  // namespace smoke::render
