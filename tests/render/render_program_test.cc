// RenderProgram: the render shaders build from the embedded files, in both particle variants
// and both building variants (faces, outlines), and a missing shader or include is NotFound and
// named.
#include "client/render/render_program.h"

#include <memory>
#include <string>

#include "gl/egl_context.h"
#include "gtest/gtest.h"
#include "tests/render/render_test_util.h"
#include "tests/support/status_matchers.h"

namespace smoke::render {
namespace {

using ::smoke::testing::StatusIs;

class RenderProgramTest : public ::testing::Test {
 protected:
  void SetUp() override {
    absl::StatusOr<std::unique_ptr<gl::EglContext>> context = gl::EglContext::Create();
    if (!context.ok() && testing::EglSwitchedOff()) GTEST_SKIP() << context.status();
    ASSERT_TRUE(context.ok()) << context.status();
    context_ = *std::move(context);
    ASSERT_TRUE(context_->MakeCurrent().ok());
  }
  std::unique_ptr<gl::EglContext> context_;
};

TEST_F(RenderProgramTest, EveryRenderShaderPairBuilds) {
  for (const auto& [vert, frag] : {std::pair{"render/room.vert", "render/room.frag"},
                                   std::pair{"render/particle.vert", "render/particle.frag"},
                                   std::pair{"render/composite.vert", "render/composite.frag"}}) {
    absl::StatusOr<RenderProgram> program = RenderProgram::Load(vert, frag);
    ASSERT_TRUE(program.ok()) << program.status();
    EXPECT_NE(program->id(), 0u);
  }
  absl::StatusOr<RenderProgram> depth_only = RenderProgram::Load(
      "render/particle.vert", "render/particle.frag", {"SMOKE_PARTICLE_DEPTH_ONLY"});
  EXPECT_TRUE(depth_only.ok()) << depth_only.status();
  absl::StatusOr<RenderProgram> outlines =
      RenderProgram::Load("render/room.vert", "render/room.frag", {"SMOKE_ROOM_LINES"});
  EXPECT_TRUE(outlines.ok()) << outlines.status();
}

TEST_F(RenderProgramTest, AMissingShaderIsNotFoundAndNamed) {
  EXPECT_THAT(RenderProgram::Load("render/no_such.vert", "render/room.frag"),
              StatusIs(absl::StatusCode::kNotFound, "render/no_such.vert"));
  EXPECT_THAT(RenderProgram::Load("render/room.vert", "sim/no_such.frag"),
              StatusIs(absl::StatusCode::kNotFound, "sim/no_such.frag"));
}

TEST_F(RenderProgramTest, IncludesResolveAgainstRenderFilesOnly) {
  // A simulation kernel's includes are not render files. (Compiling a shader of the wrong stage
  // to test the compile-error path crashes Mesa 22's llvmpipe, so that path is left to the
  // equivalent ComputeProgram test in tests/gpu.)
  EXPECT_THAT(RenderProgram::Load("sim/grid_clear.comp", "render/room.frag"),
              StatusIs(absl::StatusCode::kNotFound, "included file render/sim_bindings.h"));
}

}  // namespace
}  // namespace smoke::render
