// bench_serve: a load-generating client for smoke-server. Starts a server process (or uses
// --target), then measures
//   1. one room, N subscribers at R Hz: frames delivered per second, tick-to-client latency
//      (server tick time to client receive, same machine clock) p50 / p99, frames dropped;
//   2. M rooms of P particles each stepping at real time: how far each room keeps up;
// with the server's CPU (user + system, cores) and resident memory over each run. --csv FILE
// writes the same figures as rows (run,metric,value).
//
//   bench_serve --subscribers 200 --rate_hz 10 --rooms 32 --particles 10000 --duration_s 10
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "grpcpp/grpcpp.h"
#include "smoke/v1/service.grpc.pb.h"

ABSL_FLAG(std::string, server, "", "smoke-server binary (default: next to this build's bench/)");
ABSL_FLAG(std::string, target, "", "Use a running insecure server at host:port instead");
ABSL_FLAG(std::string, server_args, "", "Extra flags for the started server, space separated");
ABSL_FLAG(int, subscribers, 200, "Subscribers on the one-room run (0: skip it)");
ABSL_FLAG(double, rate_hz, 10.0, "Frames per simulated second per subscriber");
ABSL_FLAG(std::string, channels, "grid,metrics", "Channels: grid, particles, metrics");
ABSL_FLAG(int, lod, 0, "Grid level of detail of the subscribers");
ABSL_FLAG(int, particle_budget, 2000, "Particle budget of the subscribers (particles channel)");
ABSL_FLAG(int, channels_per_client, 8, "Subscribers per gRPC channel (TCP connection)");
ABSL_FLAG(int, rooms, 32, "Rooms on the many-rooms run (0: skip it)");
ABSL_FLAG(int, particles, 10000, "Particles per room (its budget; the fire fills it first)");
ABSL_FLAG(double, duration_s, 10.0, "Measured seconds per run (after warm-up)");
ABSL_FLAG(double, warmup_s, 3.0, "Seconds before measuring");
ABSL_FLAG(std::string, csv, "", "Also write the figures as CSV (run,metric,value) to this file");

namespace {

using Clock = std::chrono::steady_clock;
using smoke::v1::SmokeService;

int64_t NowUnixUs() { return absl::ToUnixMicros(absl::Now()); }

// Server process CPU seconds (user + system) and resident set, from /proc.
struct ProcSample {
  double cpu_s = 0.0;
  double rss_mb = 0.0;
};

ProcSample SampleProc(pid_t pid) {
  ProcSample s;
  if (pid <= 0) return s;
  std::ifstream stat(absl::StrCat("/proc/", pid, "/stat"));
  std::stringstream buffer;
  buffer << stat.rdbuf();
  const std::string text = buffer.str();
  const size_t close = text.rfind(')');
  if (close != std::string::npos) {
    std::vector<std::string> f = absl::StrSplit(text.substr(close + 2), ' ');
    if (f.size() > 13) {
      const double tick = static_cast<double>(sysconf(_SC_CLK_TCK));
      s.cpu_s = (std::stod(f[11]) + std::stod(f[12])) / tick;  // utime, stime
    }
  }
  std::ifstream status(absl::StrCat("/proc/", pid, "/status"));
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmRSS:", 0) == 0) s.rss_mb = std::stod(line.substr(6)) / 1024.0;
  }
  return s;
}

// A started smoke-server child process.
struct ServerProcess {
  pid_t pid = -1;
  std::string address;
  ~ServerProcess() {
    if (pid > 0) {
      kill(pid, SIGTERM);
      int status = 0;
      waitpid(pid, &status, 0);
    }
  }
};

bool StartServer(const std::string& binary, const std::string& extra, ServerProcess* out) {
  int pipe_fds[2];
  if (pipe(pipe_fds) != 0) return false;
  std::vector<std::string> args = {binary, "--insecure", "--listen", "127.0.0.1:0",
                                   "--metrics_port", "-1"};
  for (absl::string_view a : absl::StrSplit(extra, ' ', absl::SkipEmpty())) args.emplace_back(a);
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(pipe_fds[1], 1);
    close(pipe_fds[0]);
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(binary.c_str(), argv.data());
    _exit(127);
  }
  close(pipe_fds[1]);
  out->pid = pid;
  std::string line;
  char c;
  while (read(pipe_fds[0], &c, 1) == 1 && c != '\n') line.push_back(c);
  close(pipe_fds[0]);
  // "smoke-server listening on 127.0.0.1:PORT[, metrics ...]"
  const std::string key = "listening on ";
  const size_t at = line.find(key);
  if (at == std::string::npos) return false;
  out->address = line.substr(at + key.size());
  out->address = out->address.substr(0, out->address.find(','));
  return true;
}

smoke::v1::Scenario BenchScenario(int particles) {
  smoke::v1::Scenario s;
  s.set_name("bench");
  smoke::v1::Room* room = s.mutable_room();
  room->set_name("room");
  room->mutable_size_m()->set_x(4.0);
  room->mutable_size_m()->set_y(3.0);
  room->mutable_size_m()->set_z(4.0);
  room->set_cell_size_m(0.125);  // 32 x 24 x 32
  s.mutable_settings()->set_backend(smoke::v1::BACKEND_CPU);
  s.mutable_settings()->set_particle_budget(particles);
  smoke::v1::Fire* fire = s.add_fires();
  fire->set_name("burner");
  fire->mutable_position_m()->set_x(2.0);
  fire->mutable_position_m()->set_z(2.0);
  fire->set_area_m2(0.25);
  fire->set_emission_particles_per_s(std::max(1000.0, particles / 2.0));
  fire->set_ignited(true);
  return s;
}

class Reader final : public grpc::ClientReadReactor<smoke::v1::SubscribeResponse> {
 public:
  Reader(SmokeService::Stub* stub, const smoke::v1::SubscribeRequest& request,
         std::atomic<bool>* measuring)
      : request_(request), measuring_(measuring) {
    stub->async()->Subscribe(&context_, &request_, this);
    StartRead(&response_);
    StartCall();
  }
  void OnReadDone(bool ok) override {
    if (!ok) return;
    if (measuring_->load(std::memory_order_relaxed)) {
      latencies_us_.push_back(NowUnixUs() - response_.tick_time_unix_us());
      bytes_ += response_.ByteSizeLong();
    }
    dropped_ = response_.dropped_frames();
    StartRead(&response_);
  }
  void OnDone(const grpc::Status& status) override {
    absl::MutexLock lock(&mu_);
    status_ = status;
    done_ = true;
  }
  void Cancel() { context_.TryCancel(); }
  void WaitDone() {
    absl::MutexLock lock(&mu_);
    mu_.Await(absl::Condition(&done_));
  }
  // Valid after WaitDone.
  const std::vector<int64_t>& latencies_us() const { return latencies_us_; }
  uint64_t dropped() const { return dropped_; }
  uint64_t bytes() const { return bytes_; }

 private:
  grpc::ClientContext context_;
  smoke::v1::SubscribeRequest request_;
  smoke::v1::SubscribeResponse response_;
  std::atomic<bool>* measuring_;
  std::vector<int64_t> latencies_us_;
  uint64_t dropped_ = 0;
  uint64_t bytes_ = 0;
  absl::Mutex mu_;
  bool done_ = false;
  grpc::Status status_;
};

double Percentile(std::vector<int64_t>* v, double p) {
  if (v->empty()) return 0.0;
  const size_t k = std::min(v->size() - 1, static_cast<size_t>(p * static_cast<double>(v->size())));
  std::nth_element(v->begin(), v->begin() + static_cast<std::ptrdiff_t>(k), v->end());
  return static_cast<double>((*v)[k]) / 1000.0;
}

// The figures of both runs, for --csv: (run, metric, value).
struct CsvRow {
  std::string run;
  std::string metric;
  double value;
};
using CsvRows = std::vector<CsvRow>;

bool Ok(const grpc::Status& s, const char* what) {
  if (!s.ok()) std::cerr << "bench_serve: " << what << ": " << s.error_message() << "\n";
  return s.ok();
}

void OneRoom(const std::string& address, pid_t pid, CsvRows* rows) {
  const int n = absl::GetFlag(FLAGS_subscribers);
  auto control = SmokeService::NewStub(grpc::CreateChannel(address, grpc::InsecureChannelCredentials()));
  smoke::v1::CreateRoomRequest create;
  create.set_room_id("one");
  *create.mutable_scenario() = BenchScenario(absl::GetFlag(FLAGS_particles));
  smoke::v1::RoomInfo info;
  grpc::ClientContext cc;
  if (!Ok(control->CreateRoom(&cc, create, &info), "CreateRoom")) return;

  smoke::v1::SubscribeRequest request;
  request.set_room_id("one");
  for (absl::string_view c : absl::StrSplit(absl::GetFlag(FLAGS_channels), ',')) {
    if (c == "grid") request.add_channels(smoke::v1::CHANNEL_GRID);
    if (c == "particles") request.add_channels(smoke::v1::CHANNEL_PARTICLES);
    if (c == "metrics") request.add_channels(smoke::v1::CHANNEL_METRICS);
  }
  request.set_rate_hz(absl::GetFlag(FLAGS_rate_hz));
  request.set_lod(static_cast<uint32_t>(absl::GetFlag(FLAGS_lod)));
  request.set_particle_budget(static_cast<uint32_t>(absl::GetFlag(FLAGS_particle_budget)));

  std::atomic<bool> measuring{false};
  std::vector<std::unique_ptr<SmokeService::Stub>> stubs;
  std::vector<std::unique_ptr<Reader>> readers;
  const int per_channel = std::max(1, absl::GetFlag(FLAGS_channels_per_client));
  for (int i = 0; i < n; ++i) {
    if (i % per_channel == 0) {
      grpc::ChannelArguments args;
      args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
      stubs.push_back(SmokeService::NewStub(
          grpc::CreateCustomChannel(address, grpc::InsecureChannelCredentials(), args)));
    }
    readers.push_back(std::make_unique<Reader>(stubs.back().get(), request, &measuring));
  }
  std::this_thread::sleep_for(std::chrono::duration<double>(absl::GetFlag(FLAGS_warmup_s)));
  const ProcSample p0 = SampleProc(pid);
  const Clock::time_point t0 = Clock::now();
  measuring.store(true);
  std::this_thread::sleep_for(std::chrono::duration<double>(absl::GetFlag(FLAGS_duration_s)));
  measuring.store(false);
  const double wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  const ProcSample p1 = SampleProc(pid);
  for (auto& r : readers) r->Cancel();
  std::vector<int64_t> all;
  uint64_t dropped = 0;
  uint64_t bytes = 0;
  for (auto& r : readers) {
    r->WaitDone();
    all.insert(all.end(), r->latencies_us().begin(), r->latencies_us().end());
    dropped += r->dropped();
    bytes += r->bytes();
  }
  const double frames = static_cast<double>(all.size());
  std::printf("\none room, %d subscribers at %.1f Hz (%s, lod %d), %d particles, %.1f s measured\n",
              n, absl::GetFlag(FLAGS_rate_hz), absl::GetFlag(FLAGS_channels).c_str(),
              absl::GetFlag(FLAGS_lod), absl::GetFlag(FLAGS_particles), wall_s);
  std::printf("%14s %12s %10s %10s %10s %10s %10s %10s\n", "frames/s", "expected/s", "p50 ms",
              "p99 ms", "dropped", "MB/s", "srv cores", "srv RSS MB");
  const double p50 = Percentile(&all, 0.5);
  const double p99 = Percentile(&all, 0.99);
  const double expected = n * absl::GetFlag(FLAGS_rate_hz);
  const double mb_s = static_cast<double>(bytes) / wall_s / 1e6;
  const double cores = (p1.cpu_s - p0.cpu_s) / wall_s;
  std::printf("%14.0f %12.0f %10.2f %10.2f %10llu %10.2f %10.2f %10.1f\n", frames / wall_s,
              expected, p50, p99, static_cast<unsigned long long>(dropped), mb_s, cores, p1.rss_mb);
  for (const auto& [metric, value] : std::vector<std::pair<const char*, double>>{
           {"subscribers", n},
           {"frames_per_s", frames / wall_s},
           {"expected_per_s", expected},
           {"latency_p50_ms", p50},
           {"latency_p99_ms", p99},
           {"dropped", static_cast<double>(dropped)},
           {"mb_per_s", mb_s},
           {"server_cores", cores},
           {"server_rss_mb", p1.rss_mb}}) {
    rows->push_back({"one_room", metric, value});
  }
  smoke::v1::DeleteRoomRequest del;
  del.set_room_id("one");
  smoke::v1::DeleteRoomResponse deleted;
  grpc::ClientContext dc;
  control->DeleteRoom(&dc, del, &deleted);
}

void ManyRooms(const std::string& address, pid_t pid, CsvRows* rows) {
  const int m = absl::GetFlag(FLAGS_rooms);
  auto stub = SmokeService::NewStub(grpc::CreateChannel(address, grpc::InsecureChannelCredentials()));
  for (int i = 0; i < m; ++i) {
    smoke::v1::CreateRoomRequest create;
    create.set_room_id(absl::StrCat("room", i));
    *create.mutable_scenario() = BenchScenario(absl::GetFlag(FLAGS_particles));
    smoke::v1::RoomInfo info;
    grpc::ClientContext cc;
    if (!Ok(stub->CreateRoom(&cc, create, &info), "CreateRoom")) return;
  }
  std::atomic<bool> measuring{false};
  std::vector<std::unique_ptr<Reader>> readers;
  for (int i = 0; i < m; ++i) {
    smoke::v1::SubscribeRequest request;
    request.set_room_id(absl::StrCat("room", i));
    request.add_channels(smoke::v1::CHANNEL_METRICS);
    request.set_rate_hz(absl::GetFlag(FLAGS_rate_hz));
    readers.push_back(std::make_unique<Reader>(stub.get(), request, &measuring));
  }
  std::this_thread::sleep_for(std::chrono::duration<double>(absl::GetFlag(FLAGS_warmup_s)));
  auto sim_times = [&](std::vector<double>* t, int64_t* particles, double* lag) {
    t->clear();
    *particles = 0;
    *lag = 0.0;
    for (int i = 0; i < m; ++i) {
      smoke::v1::GetRoomStatusRequest req;
      req.set_room_id(absl::StrCat("room", i));
      smoke::v1::RoomStatus status;
      grpc::ClientContext c;
      stub->GetRoomStatus(&c, req, &status);
      t->push_back(status.sim_time_s());
      *particles += status.particles().alive();
      *lag = std::max(*lag, status.lag_s());
    }
  };
  std::vector<double> s0, s1;
  int64_t particles0 = 0, particles1 = 0;
  double lag0 = 0.0, lag1 = 0.0;
  sim_times(&s0, &particles0, &lag0);
  const ProcSample p0 = SampleProc(pid);
  const Clock::time_point t0 = Clock::now();
  measuring.store(true);
  std::this_thread::sleep_for(std::chrono::duration<double>(absl::GetFlag(FLAGS_duration_s)));
  measuring.store(false);
  const double wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  const ProcSample p1 = SampleProc(pid);
  sim_times(&s1, &particles1, &lag1);
  double min_speed = 1e9, sum_speed = 0.0;
  for (int i = 0; i < m; ++i) {
    const double speed = (s1[static_cast<size_t>(i)] - s0[static_cast<size_t>(i)]) / wall_s;
    min_speed = std::min(min_speed, speed);
    sum_speed += speed;
  }
  std::vector<int64_t> all;
  for (auto& r : readers) r->Cancel();
  for (auto& r : readers) {
    r->WaitDone();
    all.insert(all.end(), r->latencies_us().begin(), r->latencies_us().end());
  }
  std::printf("\n%d rooms of %d particles (32x24x32 cells, cpu backend), one metrics subscriber "
              "each, %.1f s measured\n", m, absl::GetFlag(FLAGS_particles), wall_s);
  std::printf("%12s %16s %16s %12s %10s %10s %10s %10s\n", "particles", "mean sim s/s",
              "slowest sim s/s", "max lag s", "p50 ms", "p99 ms", "srv cores", "srv RSS MB");
  const double p50 = Percentile(&all, 0.5);
  const double p99 = Percentile(&all, 0.99);
  const double cores = (p1.cpu_s - p0.cpu_s) / wall_s;
  std::printf("%12lld %16.3f %16.3f %12.3f %10.2f %10.2f %10.2f %10.1f\n",
              static_cast<long long>(particles1), sum_speed / m, min_speed, lag1, p50, p99, cores,
              p1.rss_mb);
  for (const auto& [metric, value] : std::vector<std::pair<const char*, double>>{
           {"rooms", m},
           {"particles", static_cast<double>(particles1)},
           {"mean_sim_s_per_s", sum_speed / m},
           {"slowest_sim_s_per_s", min_speed},
           {"max_lag_s", lag1},
           {"latency_p50_ms", p50},
           {"latency_p99_ms", p99},
           {"server_cores", cores},
           {"server_rss_mb", p1.rss_mb}}) {
    rows->push_back({"many_rooms", metric, value});
  }
}

}  // namespace

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage(
      "Load-generating client for smoke-server: one room with many subscribers, then many rooms.");
  absl::ParseCommandLine(argc, argv);
  signal(SIGPIPE, SIG_IGN);
  ServerProcess process;
  std::string address = absl::GetFlag(FLAGS_target);
  if (address.empty()) {
    std::string binary = absl::GetFlag(FLAGS_server);
    if (binary.empty()) {
      // build/bench/serve/bench_serve -> build/server/service/smoke-server
      binary = (std::filesystem::canonical("/proc/self/exe").parent_path().parent_path().parent_path() /
                "server/service/smoke-server")
                   .string();
    }
    if (!StartServer(binary, absl::GetFlag(FLAGS_server_args), &process)) {
      std::cerr << "bench_serve: could not start " << binary << "\n";
      return 1;
    }
    address = process.address;
  }
  std::printf("bench_serve against %s (server pid %d)\n", address.c_str(), process.pid);
  CsvRows rows;
  if (absl::GetFlag(FLAGS_subscribers) > 0) OneRoom(address, process.pid, &rows);
  if (absl::GetFlag(FLAGS_rooms) > 0) ManyRooms(address, process.pid, &rows);
  if (const std::string path = absl::GetFlag(FLAGS_csv); !path.empty()) {
    std::ofstream out(path);
    out << "run,metric,value\n";
    for (const CsvRow& row : rows) out << row.run << "," << row.metric << "," << row.value << "\n";
    if (!out) {
      std::cerr << "bench_serve: cannot write " << path << "\n";
      return 1;
    }
  }
  return 0;
}
