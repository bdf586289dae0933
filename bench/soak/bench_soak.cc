// bench_soak: a soak test for smoke-server. Starts a server process (with a fresh --state_dir,
// so that persistence is soaked too) and runs, side by side and bounded by --cycles and
// --duration_s:
//   * subscribe / cancel cycles on one room (subscribe, read a frame or two, cancel);
//   * stalled readers that subscribe and never read, held for the whole run;
//   * clients that disconnect mid-stream: child processes that subscribe, read a few frames
//     and _exit without closing anything (the kernel drops the connection);
//   * rooms created, subscribed to and deleted (the stream must end with NOT_FOUND).
// It reports the server's resident memory at the baseline, its peak and at the end (after the
// load and a settle time), the requests that failed that should have succeeded (must be 0),
// and the time each load took; --csv FILE writes the same rows.
//
// --scenario amplification instead times one normal subscriber (20 Hz) for --window_s, then
// opens --observers stalled observers on their own connections, each asking other stream
// settings (rate, particle budget, bandwidth budget) and never reading, and times the normal
// subscriber again beside them. It reports both frame rates, how many observers the server
// took and how many it refused (RESOURCE_EXHAUSTED: the distinct-stream caps), the server's
// CPU (cores) and memory before and during; it fails when the normal subscriber falls below
// 90 % of its rate or an observer ends with another error.
//
//   bench_soak --cycles 3000 --duration_s 90 --csv soak.csv
//   bench_soak --scenario amplification --observers 100 --csv amplification.csv
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "grpcpp/grpcpp.h"
#include "smoke/v1/service.grpc.pb.h"

ABSL_FLAG(std::string, server, "", "smoke-server binary (default: next to this build's bench/)");
ABSL_FLAG(std::string, server_args, "", "Extra flags for the started server, space separated");
ABSL_FLAG(int, cycles, 3000, "Subscribe / cancel cycles on the main room");
ABSL_FLAG(int, cycle_threads, 8, "Client threads running the subscribe / cancel cycles");
ABSL_FLAG(int, stalled, 20, "Stalled readers (subscribe, never read) held during the run");
ABSL_FLAG(int, disconnects, 60, "Client processes that drop their connection mid-stream");
ABSL_FLAG(int, rooms, 300, "Rooms created, subscribed to and deleted");
ABSL_FLAG(int, main_particles, 10000, "Particle budget of the main room (filled before the load)");
ABSL_FLAG(double, duration_s, 90.0, "Upper bound on the load phase, seconds");
ABSL_FLAG(double, settle_s, 5.0, "Seconds after the load before the end memory reading");
ABSL_FLAG(bool, persist, true, "Run the server with a fresh --state_dir (saves every second)");
ABSL_FLAG(std::string, csv, "", "Write the results as CSV (metric,value) to this file");
ABSL_FLAG(std::string, scenario, "mixed",
          "mixed: the loads above side by side; amplification: stalled observers with distinct "
          "stream settings beside one normal subscriber");
ABSL_FLAG(int, observers, 100, "amplification: stalled observers, each with its own settings");
ABSL_FLAG(double, window_s, 10.0,
          "amplification: seconds the normal subscriber is timed, before and beside them");
// Internal: the mid-stream disconnecting client (bench_soak runs itself with these).
ABSL_FLAG(std::string, child_address, "", "(internal) subscribe to host:port and drop it");
ABSL_FLAG(std::string, child_room, "", "(internal) room of --child_address");

namespace {

using smoke::v1::SmokeService;
using Clock = std::chrono::steady_clock;

constexpr char kMainRoom[] = "soak-main";

double RssMb(pid_t pid) {
  std::ifstream status(absl::StrCat("/proc/", pid, "/status"));
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  }
  return 0.0;
}

struct ServerProcess {
  pid_t pid = -1;
  int stdout_fd = -1;  // kept open: a later line must not meet a closed pipe
  std::string address;
  ~ServerProcess() {
    if (pid > 0) {
      kill(pid, SIGTERM);
      int status = 0;
      waitpid(pid, &status, 0);
    }
    if (stdout_fd >= 0) close(stdout_fd);
  }
};

bool StartServer(const std::string& binary, const std::vector<std::string>& extra,
                 const std::string& log, ServerProcess* out) {
  int pipe_fds[2];
  if (pipe(pipe_fds) != 0) return false;
  std::vector<std::string> args = {binary,           "--insecure", "--listen", "127.0.0.1:0",
                                   "--metrics_port", "-1",         "--backend", "cpu"};
  args.insert(args.end(), extra.begin(), extra.end());
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(pipe_fds[1], 1);
    close(pipe_fds[0]);
    const int err = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (err >= 0) dup2(err, 2);
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(binary.c_str(), argv.data());
    _exit(127);
  }
  close(pipe_fds[1]);
  out->pid = pid;
  out->stdout_fd = pipe_fds[0];
  std::string line;
  char c;
  while (read(pipe_fds[0], &c, 1) == 1 && c != '\n') line.push_back(c);
  const std::string key = "listening on ";
  const size_t at = line.find(key);
  if (at == std::string::npos) return false;
  out->address = line.substr(at + key.size());
  out->address = out->address.substr(0, out->address.find(','));
  return true;
}

// A closed room whose fire fills `particles` in about 2.5 s.
smoke::v1::Scenario SoakScenario(const std::string& name, double size_m, int particles) {
  smoke::v1::Scenario s;
  s.set_name(name);
  smoke::v1::Room* room = s.mutable_room();
  room->set_name("room");
  room->mutable_size_m()->set_x(size_m);
  room->mutable_size_m()->set_y(0.75 * size_m);
  room->mutable_size_m()->set_z(size_m);
  room->set_cell_size_m(0.125);
  s.mutable_settings()->set_backend(smoke::v1::BACKEND_CPU);
  s.mutable_settings()->set_particle_budget(particles);
  smoke::v1::Fire* fire = s.add_fires();
  fire->set_name("burner");
  fire->mutable_position_m()->set_x(size_m / 2);
  fire->mutable_position_m()->set_z(size_m / 2);
  fire->set_area_m2(0.25);
  fire->set_emission_particles_per_s(std::max(1000.0, particles / 2.5));
  fire->set_ignited(true);
  return s;
}

smoke::v1::SubscribeRequest Request(const std::string& room, double rate_hz) {
  smoke::v1::SubscribeRequest request;
  request.set_room_id(room);
  request.add_channels(smoke::v1::CHANNEL_GRID);
  request.add_channels(smoke::v1::CHANNEL_METRICS);
  request.set_rate_hz(rate_hz);
  return request;
}

std::unique_ptr<grpc::ClientContext> Context(absl::Duration deadline = absl::Seconds(30)) {
  auto context = std::make_unique<grpc::ClientContext>();
  context->set_deadline(std::chrono::system_clock::now() + absl::ToChronoSeconds(deadline));
  return context;
}

std::shared_ptr<grpc::Channel> OwnChannel(const std::string& address, bool small_window) {
  grpc::ChannelArguments args;
  args.SetInt("grpc.channel_id", std::rand());  // its own TCP connection
  if (small_window) args.SetInt(GRPC_ARG_HTTP2_BDP_PROBE, 0);
  return grpc::CreateCustomChannel(address, grpc::InsecureChannelCredentials(), args);
}

// One kind of load: how many done, how many failed, how long, and the first failure.
struct Load {
  std::string name;
  std::atomic<int> done{0};
  std::atomic<int> failed{0};
  double seconds = 0.0;
  absl::Mutex mu;
  std::string first_failure ABSL_GUARDED_BY(mu);
  void Fail(const std::string& why) {
    failed.fetch_add(1);
    absl::MutexLock lock(&mu);
    if (first_failure.empty()) first_failure = why;
  }
};

void SubscribeCancelCycles(const std::string& address, int cycles, int threads, Clock::time_point end,
                           Load* load) {
  std::atomic<int> next{0};
  std::vector<std::thread> workers;
  for (int t = 0; t < threads; ++t) {
    workers.emplace_back([&, t] {
      auto stub = SmokeService::NewStub(OwnChannel(address, false));
      while (next.fetch_add(1) < cycles && Clock::now() < end) {
        auto context = Context();
        auto reader = stub->Subscribe(context.get(), Request(kMainRoom, 20.0));
        smoke::v1::SubscribeResponse response;
        const int want = 1 + (t % 2);
        int got = 0;
        while (got < want && reader->Read(&response)) ++got;
        context->TryCancel();
        while (reader->Read(&response)) {
        }
        const grpc::Status status = reader->Finish();
        if (got < want) {
          load->Fail(absl::StrCat("subscribe got ", got, " frames: ", status.error_message()));
        } else if (status.error_code() != grpc::StatusCode::CANCELLED &&
                   status.error_code() != grpc::StatusCode::OK) {
          load->Fail(absl::StrCat("cancelled stream ended with ", status.error_code(), ": ",
                                  status.error_message()));
        } else {
          load->done.fetch_add(1);
        }
      }
    });
  }
  for (std::thread& w : workers) w.join();
}

void RoomChurn(const std::string& address, int rooms, Clock::time_point end, Load* load) {
  std::atomic<int> next{0};
  std::vector<std::thread> workers;
  for (int t = 0; t < 2; ++t) {
    workers.emplace_back([&] {
      auto stub = SmokeService::NewStub(OwnChannel(address, false));
      int n;
      while ((n = next.fetch_add(1)) < rooms && Clock::now() < end) {
        const std::string id = absl::StrCat("soak-churn-", n);
        smoke::v1::CreateRoomRequest create;
        create.set_room_id(id);
        *create.mutable_scenario() = SoakScenario(id, 2.0, 3000);
        smoke::v1::RoomInfo info;
        grpc::Status status = stub->CreateRoom(Context().get(), create, &info);
        if (!status.ok()) {
          load->Fail(absl::StrCat("CreateRoom ", id, ": ", status.error_message()));
          continue;
        }
        auto context = Context();
        auto reader = stub->Subscribe(context.get(), Request(id, 20.0));
        smoke::v1::SubscribeResponse response;
        const bool first = reader->Read(&response);
        smoke::v1::DeleteRoomRequest del;
        del.set_room_id(id);
        smoke::v1::DeleteRoomResponse deleted;
        const grpc::Status gone = stub->DeleteRoom(Context().get(), del, &deleted);
        while (reader->Read(&response)) {
        }
        status = reader->Finish();
        if (!first) {
          load->Fail(absl::StrCat("no frame from ", id, ": ", status.error_message()));
        } else if (!gone.ok()) {
          load->Fail(absl::StrCat("DeleteRoom ", id, ": ", gone.error_message()));
        } else if (status.error_code() != grpc::StatusCode::NOT_FOUND) {
          load->Fail(absl::StrCat("stream of deleted ", id, " ended with ", status.error_code()));
        } else {
          load->done.fetch_add(1);
        }
      }
    });
  }
  for (std::thread& w : workers) w.join();
}

void Disconnects(const std::string& self, const std::string& address, int clients,
                 Clock::time_point end, Load* load) {
  for (int c = 0; c < clients && Clock::now() < end; ++c) {
    const pid_t pid = fork();
    if (pid == 0) {
      std::string a1 = absl::StrCat("--child_address=", address);
      std::string a2 = absl::StrCat("--child_room=", kMainRoom);
      std::string bin = self;
      char* argv[] = {bin.data(), a1.data(), a2.data(), nullptr};
      execv(bin.c_str(), argv);
      _exit(127);
    }
    int status = 0;
    waitpid(pid, &status, 0);
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
      load->done.fetch_add(1);
    } else {
      load->Fail(absl::StrCat("disconnecting client exited with status ", status));
    }
  }
}

// The child: subscribe, read a few frames, and vanish mid-stream.
// A subscription on a connection of its own that is never read (the server's queue for it
// fills), until CancelAndFinish.
class StalledStream {
 public:
  StalledStream(const std::string& address, const smoke::v1::SubscribeRequest& request,
                absl::Duration deadline)
      : channel_(OwnChannel(address, true)),
        stub_(SmokeService::NewStub(channel_)),
        context_(Context(deadline)),
        reader_(stub_->Subscribe(context_.get(), request)) {}
  // Cancels the stream, drains what it had buffered and returns how it ended (CANCELLED for a
  // stream the server took, its refusal otherwise).
  grpc::Status CancelAndFinish() {
    context_->TryCancel();
    smoke::v1::SubscribeResponse response;
    while (reader_->Read(&response)) {
    }
    return reader_->Finish();
  }

 private:
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<SmokeService::Stub> stub_;
  std::unique_ptr<grpc::ClientContext> context_;
  std::unique_ptr<grpc::ClientReader<smoke::v1::SubscribeResponse>> reader_;
};

// The server's CPU time so far (user + system), seconds.
double CpuSeconds(pid_t pid) {
  std::ifstream stat(absl::StrCat("/proc/", pid, "/stat"));
  std::string text;
  std::getline(stat, text);  // one line
  const size_t close_paren = text.rfind(')');
  if (close_paren == std::string::npos) return 0.0;
  std::istringstream fields(text.substr(close_paren + 2));
  std::string field;
  double ticks = 0.0;
  for (int i = 3; fields >> field && i <= 15; ++i) {
    if (i == 14 || i == 15) ticks += std::stod(field);  // utime, stime
  }
  return ticks / static_cast<double>(sysconf(_SC_CLK_TCK));
}

// One subscription read on a thread of its own, counting its frames until Stop.
class CountingReader {
 public:
  CountingReader(const std::string& address, const smoke::v1::SubscribeRequest& request)
      : channel_(OwnChannel(address, false)), stub_(SmokeService::NewStub(channel_)) {
    context_.set_deadline(std::chrono::system_clock::now() + std::chrono::hours(1));
    reader_ = stub_->Subscribe(&context_, request);
    thread_ = std::thread([this] {
      smoke::v1::SubscribeResponse response;
      while (reader_->Read(&response)) frames_.fetch_add(1);
    });
  }
  int64_t frames() const { return frames_.load(); }
  grpc::Status Stop() {
    context_.TryCancel();
    thread_.join();
    return reader_->Finish();
  }

 private:
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<SmokeService::Stub> stub_;
  grpc::ClientContext context_;
  std::unique_ptr<grpc::ClientReader<smoke::v1::SubscribeResponse>> reader_;
  std::thread thread_;
  std::atomic<int64_t> frames_{0};
};

// What one --window_s of the normal subscriber measured.
struct Window {
  double frames_per_s = 0.0;
  double server_cores = 0.0;
  double rss_mb = 0.0;
};

Window TimeWindow(const CountingReader& normal, pid_t server, double window_s) {
  const int64_t frames0 = normal.frames();
  const double cpu0 = CpuSeconds(server);
  const Clock::time_point t0 = Clock::now();
  absl::SleepFor(absl::Seconds(window_s));
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  return {static_cast<double>(normal.frames() - frames0) / wall,
          (CpuSeconds(server) - cpu0) / wall, RssMb(server)};
}

// Observer i's settings: a rate, particle budget and bandwidth budget no other observer asks.
smoke::v1::SubscribeRequest ObserverRequest(int i) {
  smoke::v1::SubscribeRequest request = Request(kMainRoom, 2.0 + 0.25 * i);
  request.add_channels(smoke::v1::CHANNEL_PARTICLES);
  request.set_particle_budget(static_cast<uint32_t>(500 + 97 * i));
  request.set_max_kbit_per_s(static_cast<uint32_t>(200 + 61 * i));
  return request;
}

// The amplification scenario (the header comment). Returns the process exit code.
int RunAmplification(const ServerProcess& server, const std::string& csv) {
  const double window_s = absl::GetFlag(FLAGS_window_s);
  smoke::v1::SubscribeRequest normal_request = Request(kMainRoom, 20.0);
  normal_request.add_channels(smoke::v1::CHANNEL_PARTICLES);
  CountingReader normal(server.address, normal_request);
  absl::SleepFor(absl::Seconds(2));  // the stream is up
  const Window before = TimeWindow(normal, server.pid, window_s);

  std::vector<std::unique_ptr<StalledStream>> observers;
  for (int i = 0; i < absl::GetFlag(FLAGS_observers); ++i) {
    observers.push_back(std::make_unique<StalledStream>(server.address, ObserverRequest(i),
                                                        absl::Seconds(3 * window_s + 60)));
  }
  absl::SleepFor(absl::Seconds(1));  // every observer's stream is set up or refused
  const Window during = TimeWindow(normal, server.pid, window_s);
  const double peak_mb = std::max(before.rss_mb, during.rss_mb);

  int taken = 0, refused = 0, other = 0;
  std::string first_other;
  for (const std::unique_ptr<StalledStream>& o : observers) {
    const grpc::Status status = o->CancelAndFinish();
    if (status.error_code() == grpc::StatusCode::CANCELLED) {
      ++taken;
    } else if (status.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED) {
      ++refused;
    } else {
      if (other++ == 0) first_other = absl::StrCat(status.error_code(), ": ", status.error_message());
    }
  }
  const grpc::Status normal_end = normal.Stop();
  absl::SleepFor(absl::Seconds(absl::GetFlag(FLAGS_settle_s)));
  const double end_mb = RssMb(server.pid);
  const double ratio = before.frames_per_s > 0.0 ? during.frames_per_s / before.frames_per_s : 0.0;

  std::printf("\n%-40s %10s %10s\n", "amplification", "before", "beside");
  std::printf("%-40s %10.1f %10.1f  (%.0f %%)\n", "normal subscriber frames/s", before.frames_per_s,
              during.frames_per_s, 100.0 * ratio);
  std::printf("%-40s %10.2f %10.2f\n", "server CPU (cores)", before.server_cores,
              during.server_cores);
  std::printf("%-40s %10.1f %10.1f  (end %.1f after %.0f s settle)\n", "server RSS (MB)",
              before.rss_mb, during.rss_mb, end_mb, absl::GetFlag(FLAGS_settle_s));
  std::printf("observers: %d distinct settings, %d streamed (stalled), %d refused "
              "RESOURCE_EXHAUSTED, %d other%s%s\n",
              static_cast<int>(observers.size()), taken, refused, other,
              other > 0 ? "; first: " : "", first_other.c_str());
  const bool kept_rate = ratio >= 0.9;
  const bool normal_ok = normal_end.error_code() == grpc::StatusCode::CANCELLED;
  std::printf("verdict: the normal subscriber %s its frame rate (>= 90 %%)%s\n",
              kept_rate ? "keeps" : "LOSES", normal_ok ? "" : "; its stream ended with an error");
  if (!csv.empty()) {
    std::ofstream out(csv);
    out << "metric,value\nnormal_frames_per_s_before," << before.frames_per_s
        << "\nnormal_frames_per_s_beside," << during.frames_per_s << "\nframe_rate_ratio," << ratio
        << "\nserver_cores_before," << before.server_cores << "\nserver_cores_beside,"
        << during.server_cores << "\nrss_before_mb," << before.rss_mb << "\nrss_peak_mb,"
        << peak_mb << "\nrss_end_mb," << end_mb << "\nobservers," << observers.size()
        << "\nobservers_streamed," << taken << "\nobservers_refused," << refused
        << "\nobservers_other," << other << "\n";
    if (!out) {
      std::cerr << "bench_soak: cannot write " << csv << "\n";
      return 1;
    }
  }
  return kept_rate && normal_ok && other == 0 ? 0 : 1;
}

int ChildMain(const std::string& address, const std::string& room) {
  auto stub = SmokeService::NewStub(
      grpc::CreateChannel(address, grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  auto reader = stub->Subscribe(&context, Request(room, 20.0));
  smoke::v1::SubscribeResponse response;
  for (int i = 0; i < 3; ++i) {
    if (!reader->Read(&response)) _exit(3);
  }
  _exit(0);  // no cancel, no close: the kernel drops the connection
}

}  // namespace

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage(
      "Soak test for smoke-server: subscribe/cancel cycles, stalled readers, mid-stream "
      "disconnects and room churn against a started server; reports its memory and failures.\n"
      "  bench_soak --cycles 3000 --rooms 300 --duration_s 90 --csv soak.csv\n"
      "  bench_soak --scenario amplification --observers 100 --window_s 10");
  absl::ParseCommandLine(argc, argv);
  if (const std::string scenario = absl::GetFlag(FLAGS_scenario);
      scenario != "mixed" && scenario != "amplification") {
    std::cerr << "bench_soak: --scenario " << scenario << ": want mixed or amplification\n";
    return 2;
  }
  if (!absl::GetFlag(FLAGS_child_address).empty()) {
    return ChildMain(absl::GetFlag(FLAGS_child_address), absl::GetFlag(FLAGS_child_room));
  }
  signal(SIGPIPE, SIG_IGN);
  const std::string self = std::filesystem::canonical("/proc/self/exe").string();
  std::string binary = absl::GetFlag(FLAGS_server);
  if (binary.empty()) {
    // build/bench/soak/bench_soak -> build/server/service/smoke-server
    binary = (std::filesystem::path(self).parent_path().parent_path().parent_path() /
              "server/service/smoke-server")
                 .string();
  }
  std::vector<std::string> extra;
  for (absl::string_view a :
       absl::StrSplit(absl::GetFlag(FLAGS_server_args), ' ', absl::SkipEmpty())) {
    extra.emplace_back(a);
  }
  char pattern[] = "/tmp/bench_soak_XXXXXX";
  if (mkdtemp(pattern) == nullptr) {
    std::cerr << "bench_soak: cannot make a work directory in /tmp\n";
    return 1;
  }
  const std::string work_dir = pattern;
  const std::string log = work_dir + "/server.log";
  std::string state_dir;
  if (absl::GetFlag(FLAGS_persist)) {
    state_dir = work_dir + "/state";
    extra.push_back("--state_dir");
    extra.push_back(state_dir);
  }
  auto server_process = std::make_unique<ServerProcess>();
  ServerProcess& server = *server_process;
  if (!StartServer(binary, extra, log, &server)) {
    std::cerr << "bench_soak: could not start " << binary << " (log: " << log << ")\n";
    return 1;
  }
  std::printf("bench_soak against %s (server pid %d, log %s)%s%s\n", server.address.c_str(),
              server.pid, log.c_str(), state_dir.empty() ? "" : ", state dir ",
              state_dir.c_str());
  auto stub = SmokeService::NewStub(
      grpc::CreateChannel(server.address, grpc::InsecureChannelCredentials()));
  Load setup;
  {
    smoke::v1::CreateRoomRequest create;
    create.set_room_id(kMainRoom);
    *create.mutable_scenario() = SoakScenario(kMainRoom, 4.0, absl::GetFlag(FLAGS_main_particles));
    smoke::v1::RoomInfo info;
    const grpc::Status status = stub->CreateRoom(Context().get(), create, &info);
    if (!status.ok()) {
      std::cerr << "bench_soak: CreateRoom: " << status.error_message() << "\n";
      return 1;
    }
  }
  absl::SleepFor(absl::Seconds(3));  // the room fills its budget; the first save is written
  if (absl::GetFlag(FLAGS_scenario) == "amplification") {
    const int code = RunAmplification(server, absl::GetFlag(FLAGS_csv));
    server_process.reset();
    if (code == 0) std::filesystem::remove_all(work_dir);
    return code;
  }
  const double baseline_mb = RssMb(server.pid);

  std::atomic<bool> sampling{true};
  std::atomic<double> peak_mb{baseline_mb};
  std::thread sampler([&] {
    while (sampling.load()) {
      const double now = RssMb(server.pid);
      if (now > peak_mb.load()) peak_mb.store(now);
      absl::SleepFor(absl::Milliseconds(100));
    }
  });

  const Clock::time_point start = Clock::now();
  const Clock::time_point end =
      start + std::chrono::duration_cast<Clock::duration>(
                  std::chrono::duration<double>(absl::GetFlag(FLAGS_duration_s)));
  // Stalled readers: each on its own connection, never reading; held through the run.
  Load stalled_load;
  stalled_load.name = "stalled readers";
  std::vector<std::unique_ptr<StalledStream>> stalled;
  for (int i = 0; i < absl::GetFlag(FLAGS_stalled); ++i) {
    stalled.push_back(std::make_unique<StalledStream>(
        server.address, Request(kMainRoom, 20.0), absl::Seconds(absl::GetFlag(FLAGS_duration_s) + 60)));
  }

  Load cycles;
  cycles.name = "subscribe/cancel cycles";
  Load churn;
  churn.name = "rooms created+deleted";
  Load drops;
  drops.name = "mid-stream disconnects";
  auto timed = [&](Load* load, const std::function<void()>& run) {
    return std::thread([load, run, start] {
      run();
      load->seconds = std::chrono::duration<double>(Clock::now() - start).count();
    });
  };
  std::vector<std::thread> loads;
  loads.push_back(timed(&cycles, [&] {
    SubscribeCancelCycles(server.address, absl::GetFlag(FLAGS_cycles),
                          absl::GetFlag(FLAGS_cycle_threads), end, &cycles);
  }));
  loads.push_back(timed(&churn, [&] {
    RoomChurn(server.address, absl::GetFlag(FLAGS_rooms), end, &churn);
  }));
  loads.push_back(timed(&drops, [&] {
    Disconnects(self, server.address, absl::GetFlag(FLAGS_disconnects), end, &drops);
  }));
  for (std::thread& t : loads) t.join();
  // The stalled readers give up: each stream must end CANCELLED, not with an error.
  for (const std::unique_ptr<StalledStream>& s : stalled) {
    const grpc::Status status = s->CancelAndFinish();
    if (status.error_code() == grpc::StatusCode::CANCELLED) {
      stalled_load.done.fetch_add(1);
    } else {
      stalled_load.Fail(absl::StrCat("stalled stream ended with ", status.error_code(), ": ",
                                     status.error_message()));
    }
  }
  stalled_load.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  const double load_s = stalled_load.seconds;

  absl::SleepFor(absl::Seconds(absl::GetFlag(FLAGS_settle_s)));
  sampling.store(false);
  sampler.join();
  const double end_mb = RssMb(server.pid);

  // After the soak the server is still whole: the main room answers, the churned rooms are all
  // gone, and (with persistence) exactly the main room has a state file.
  Load health;
  health.name = "health checks";
  {
    smoke::v1::ListRoomsResponse list;
    const grpc::Status status =
        stub->ListRooms(Context().get(), smoke::v1::ListRoomsRequest(), &list);
    if (!status.ok() || list.rooms_size() != 1 || list.rooms(0).room_id() != kMainRoom) {
      health.Fail(absl::StrCat("ListRooms: ", status.error_message(), ", ", list.rooms_size(),
                               " rooms left"));
    } else {
      health.done.fetch_add(1);
    }
    if (!state_dir.empty()) {
      absl::SleepFor(absl::Milliseconds(1500));  // a save period
      int files = 0;
      bool main_file = false;
      for (const auto& entry : std::filesystem::directory_iterator(state_dir)) {
        ++files;
        main_file |= entry.path().filename() == absl::StrCat("room-", kMainRoom, ".smokestate");
      }
      if (files != 1 || !main_file) {
        health.Fail(absl::StrCat(files, " files in the state dir, expected only the main room's"));
      } else {
        health.done.fetch_add(1);
      }
    }
  }

  std::printf("\n%-26s %8s %8s %10s\n", "load", "done", "failed", "seconds");
  std::vector<Load*> all = {&cycles, &stalled_load, &drops, &churn, &health};
  int failed = 0;
  for (Load* load : all) {
    std::printf("%-26s %8d %8d %10.1f\n", load->name.c_str(), load->done.load(),
                load->failed.load(), load == &health ? 0.0 : load->seconds);
    failed += load->failed.load();
    absl::MutexLock lock(&load->mu);
    if (!load->first_failure.empty()) {
      std::printf("  first failure: %s\n", load->first_failure.c_str());
    }
  }
  std::printf("\nserver RSS: baseline %.1f MB, peak %.1f MB, end %.1f MB after %.0f s settle "
              "(growth %+.1f MB); load %.1f s; failed requests %d\n",
              baseline_mb, peak_mb.load(), end_mb, absl::GetFlag(FLAGS_settle_s),
              end_mb - baseline_mb, load_s, failed);
  const std::string csv = absl::GetFlag(FLAGS_csv);
  if (!csv.empty()) {
    std::ofstream out(csv);
    out << "metric,value\n";
    for (Load* load : all) {
      out << load->name << " done," << load->done.load() << "\n";
      out << load->name << " failed," << load->failed.load() << "\n";
    }
    out << "rss_baseline_mb," << baseline_mb << "\nrss_peak_mb," << peak_mb.load()
        << "\nrss_end_mb," << end_mb << "\nrss_growth_mb," << end_mb - baseline_mb
        << "\nload_s," << load_s << "\nfailed," << failed << "\n";
    if (!out) {
      std::cerr << "bench_soak: cannot write " << csv << "\n";
      return 1;
    }
  }
  server_process.reset();  // SIGTERM: the final save, then the server exits
  {
    // The server's own account of the saves (StateSaver::Summary in its shutdown line).
    std::ifstream in(log);
    std::string line;
    while (std::getline(in, line)) {
      const size_t at = line.find("state: saved");
      if (at != std::string::npos) std::printf("server: %s\n", line.substr(at).c_str());
    }
  }
  if (failed == 0) {
    std::filesystem::remove_all(work_dir);
  } else {
    std::printf("kept %s for a look at the server log\n", work_dir.c_str());
  }
  return failed == 0 ? 0 : 1;
}
