// The GPU module's edges: no EGL device, shaders that are missing or do not compile, backend
// selection, and the GLSL port of the counter-based generator against the C++ one.
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_replace.h"
#include "gl/egl_context.h"
#include "gtest/gtest.h"
#include "server/backends/backend_factory.h"
#include "server/gpu/compute_program.h"
#include "server/gpu/gl_buffer.h"
#include "server/gpu/gpu_solver.h"
#include "rng/counter_rng.h"
#include "shaders/embedded_shaders.h"
#include "shaders/sim/sim_bindings.h"
#include "tests/gpu/gpu_test_env.h"
#include "tests/sim/sim_test_util.h"
#include "tests/support/status_matchers.h"

namespace smoke::gpu {
namespace {

using ::smoke::testing::StatusIs;

// Sets an environment variable for one scope.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old, had_ = true;
    setenv(name, value, 1);
  }
  ~ScopedEnv() {
    if (had_) {
      setenv(name_.c_str(), old_.c_str(), 1);
    } else {
      unsetenv(name_.c_str());
    }
  }

 private:
  std::string name_;
  std::string old_;
  bool had_ = false;
};

sim::CellMap SmallRoom() {
  absl::StatusOr<sim::CellMap> cells = sim::CellMap::Build(smoke::testing::MakeRoom(1, 1, 1, 0.1));
  EXPECT_TRUE(cells.ok());
  return *std::move(cells);
}

TEST(GpuUnavailableTest, AMissingEglDeviceIsUnavailableAndNamesIt) {
  SMOKE_SKIP_IF_GPU_TESTS_OFF();
  const sim::CellMap cells = SmallRoom();
  GpuOptions options;
  options.egl.platform = gl::EglPlatform::kDevice;
  options.egl.device_index = 99;
  EXPECT_THAT(GpuSolver::Create(cells, sim::ModelParams{}, options),
              StatusIs(absl::StatusCode::kUnavailable, "no EGL device 99"));
}

TEST(GpuUnavailableTest, ForcedGpuWithoutADeviceFailsAndAutoFallsBackToCpu) {
  ScopedEnv none("SMOKE_GPU_DEVICE", "none");
  const sim::CellMap cells = SmallRoom();
  EXPECT_THAT(backends::CreateAnySolver(smoke::v1::BACKEND_GPU, cells, sim::ModelParams{},
                                        sim::SolverOptions(1)),
              StatusIs(absl::StatusCode::kUnavailable, "backend gpu: no EGL device"));
  absl::StatusOr<std::unique_ptr<sim::Solver>> solver = backends::CreateAnySolver(
      smoke::v1::BACKEND_AUTO, cells, sim::ModelParams{}, sim::SolverOptions(1));
  ASSERT_TRUE(solver.ok()) << solver.status();
  EXPECT_EQ((*solver)->name(), "cpu");
}

TEST(GpuUnavailableTest, ABadDeviceSettingIsInvalidArgument) {
  ScopedEnv bad("SMOKE_GPU_DEVICE", "gpu-please");
  EXPECT_THAT(gl::EglContext::Create(),
              StatusIs(absl::StatusCode::kInvalidArgument, "SMOKE_GPU_DEVICE"));
}

TEST(BackendFactoryTest, NamedCpuBackendsAreTheSimOnes) {
  const sim::CellMap cells = SmallRoom();
  for (auto [backend, name] : {std::pair{smoke::v1::BACKEND_CPU, "cpu"},
                               std::pair{smoke::v1::BACKEND_REFERENCE, "reference"}}) {
    absl::StatusOr<std::unique_ptr<sim::Solver>> solver =
        backends::CreateAnySolver(backend, cells, sim::ModelParams{}, sim::SolverOptions(1));
    ASSERT_TRUE(solver.ok()) << solver.status();
    EXPECT_EQ((*solver)->name(), name);
  }
  EXPECT_THAT(backends::CreateAnySolver(static_cast<smoke::v1::Backend>(77), cells,
                                        sim::ModelParams{}, sim::SolverOptions(1)),
              StatusIs(absl::StatusCode::kInvalidArgument, "unknown backend 77"));
}

class ShaderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SMOKE_SKIP_IF_GPU_TESTS_OFF();
    absl::StatusOr<std::unique_ptr<gl::EglContext>> context = gl::EglContext::Create();
    ASSERT_TRUE(context.ok()) << context.status();
    context_ = *std::move(context);
    ASSERT_TRUE(context_->MakeCurrent().ok());
  }
  std::unique_ptr<gl::EglContext> context_;
};

TEST_F(ShaderTest, EveryEmbeddedKernelCompiles) {
  int kernels = 0;
  for (absl::string_view path : shaders::EmbeddedFilePaths()) {
    if (!absl::EndsWith(path, ".comp")) continue;
    ++kernels;
    EXPECT_TRUE(ComputeProgram::Load(path).ok()) << ComputeProgram::Load(path).status();
  }
  EXPECT_GE(kernels, 8);
}

TEST_F(ShaderTest, AMissingShaderIsNotFoundAndNamed) {
  EXPECT_THAT(ComputeProgram::Load("sim/no_such_kernel.comp"),
              StatusIs(absl::StatusCode::kNotFound, "sim/no_such_kernel.comp"));
  const absl::string_view real = *shaders::FindEmbeddedFile("sim/grid_clear.comp");
  EXPECT_THAT(ComputeProgram::FromSource(
                  "renamed_include.comp",
                  absl::StrReplaceAll(real, {{"sim_common.glsl", "no_such_file.glsl"}})),
              StatusIs(absl::StatusCode::kNotFound, "sim/no_such_file.glsl"));
}

TEST_F(ShaderTest, ACompileErrorNamesTheShaderAndCarriesTheInfoLog) {
  // A real kernel cut before its last closing brace.
  const absl::string_view real = *shaders::FindEmbeddedFile("sim/grid_clear.comp");
  absl::StatusOr<ComputeProgram> broken =
      ComputeProgram::FromSource("truncated_clear.comp", real.substr(0, real.rfind('}')));
  EXPECT_THAT(broken, StatusIs(absl::StatusCode::kInternal, "truncated_clear.comp: compile failed"));
  // The driver's log says what is wrong (wording differs between drivers; it is never empty).
  const std::string message(broken.status().message());
  EXPECT_GT(message.size(), std::string("shader truncated_clear.comp: compile failed: ").size());
}

TEST_F(ShaderTest, GlslCounterHashIsBitIdenticalToTheCpuOne) {
  SMOKE_ASSERT_OK_AND_ASSIGN(ComputeProgram program, ComputeProgram::Load("sim/rng_hash.comp"));
  constexpr int kDraws = 20'000;
  SMOKE_ASSERT_OK_AND_ASSIGN(GlBuffer out, GlBuffer::Create(kDraws * sizeof(uint32_t)));
  SMOKE_ASSERT_OK_AND_ASSIGN(GlBuffer uniforms, GlBuffer::Create(sizeof(bindings::StepParams)));
  for (uint64_t seed : {uint64_t{0}, uint64_t{7}, uint64_t{0x0123456789abcdefu}}) {
    bindings::StepParams p{};
    p.particle_count = kDraws;
    p.rng_seed_lo = static_cast<uint32_t>(seed);
    p.rng_seed_hi = static_cast<uint32_t>(seed >> 32);
    p.rng_a = 3;
    p.rng_b = 123'456;
    ASSERT_TRUE(uniforms.Write(0, &p, sizeof(p)).ok());
    uniforms.BindUniform(SMOKE_UBO_STEP);
    out.BindStorage(SMOKE_SSBO_OUTPUT);
    program.Use();
    ASSERT_TRUE(program.Dispatch(kDraws).ok());
    std::vector<uint32_t> got(kDraws);
    ASSERT_TRUE(out.Read(0, got.size() * sizeof(uint32_t), got.data()).ok());
    for (uint32_t draw = 0; draw < kDraws; ++draw) {
      ASSERT_EQ(got[draw], rng::CounterHash(seed, 3, 123'456, draw)) << "seed " << seed << " draw " << draw;
    }
  }
}

TEST_F(ShaderTest, ContextReportsItsRendererAndPlatform) {
  EXPECT_FALSE(context_->renderer().empty());
  EXPECT_FALSE(context_->platform().empty());
  std::printf("EGL platform %s, GL_RENDERER %s%s\n", context_->platform().c_str(),
              context_->renderer().c_str(), context_->software() ? " (software)" : "");
}

}  // namespace
}  // namespace smoke::gpu
