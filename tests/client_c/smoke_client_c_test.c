/* The C API (client/c/smoke_client.h) against a real smoke-server process, in C99.
 *
 * Usage (ctest runs each case): smoke_client_c_test SMOKE_SERVER SCENARIOS_DIR OPENSSL CASE
 *
 * Each case starts its own smoke-server on a free loopback port, drives the library as a game
 * would, and checks what comes back: room geometry, decoded frames of a burning fire (grid,
 * particles, metrics per space and probe), the stream settings taking effect, bearer-token
 * roles, TLS, three threads taking from one subscription, and the status code and message of each
 * kind of error. Exit 0 when every check passed. */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "server_process.h"
#include "smoke_client.h"

static int failures = 0;

#define CHECK(cond)                                                                                \
  do {                                                                                             \
    if (!(cond)) {                                                                                 \
      fprintf(stderr, "%s:%d: CHECK failed: %s (last error: \"%s\")\n", __FILE__, __LINE__, #cond, \
              smoke_last_error_message());                                                         \
      ++failures;                                                                                  \
    }                                                                                              \
  } while (0)

/* Checks that `expr` returns `code`; evaluates to whether it did. */
#define EXPECT_CODE(expr, code) expect_code((expr), (code), #expr, __FILE__, __LINE__)

static int expect_code(int got, int want, const char* expr, const char* file, int line) {
  if (got == want) return 1;
  fprintf(stderr, "%s:%d: %s returned %s, expected %s (last error: \"%s\")\n", file, line, expr,
          smoke_status_name(got), smoke_status_name(want), smoke_last_error_message());
  ++failures;
  return 0;
}

static int message_contains(const char* needle) {
  if (strstr(smoke_last_error_message(), needle) != NULL) return 1;
  fprintf(stderr, "error message \"%s\" lacks \"%s\"\n", smoke_last_error_message(), needle);
  return 0;
}

typedef struct test_context {
  const char* address;
  const char* tls_ca_file; /* the server's self-signed certificate (case Tls) */
  char* flat_scenario;     /* scenarios/flat.textproto: three spaces, doors, a bed fire */
} test_context;

static char* read_file(const char* path) {
  FILE* file = fopen(path, "rb");
  char* text;
  long size;
  if (file == NULL) return NULL;
  fseek(file, 0, SEEK_END);
  size = ftell(file);
  fseek(file, 0, SEEK_SET);
  text = malloc((size_t)size + 1);
  if (text != NULL && fread(text, 1, (size_t)size, file) != (size_t)size) {
    free(text);
    text = NULL;
  }
  if (text != NULL) text[size] = '\0';
  fclose(file);
  return text;
}

static const char kInstructorToken[] = "instructor-token-0123456789";
static const char kObserverToken[] = "observer-token-0123456789ab";

static smoke_connection* connect_with_token(const char* address, const char* token) {
  smoke_connect_options options;
  smoke_connection* connection = NULL;
  smoke_connect_options_init(&options);
  options.address = address;
  options.insecure = 1;
  options.token = token;
  if (!EXPECT_CODE(smoke_connect(&options, &connection), SMOKE_OK)) return NULL;
  return connection;
}

static smoke_connection* connect_to(const char* address) {
  return connect_with_token(address, NULL);
}

/* Takes frames until one at simulated time >= time_s (the others are released); NULL when the
 * stream stops delivering. */
static smoke_frame* frame_at(smoke_subscription* subscription, double time_s) {
  for (;;) {
    smoke_frame* frame = NULL;
    smoke_frame_info info;
    if (!EXPECT_CODE(smoke_subscription_wait_frame(subscription, 20000), SMOKE_OK)) return NULL;
    if (!EXPECT_CODE(smoke_subscription_take_frame(subscription, &frame), SMOKE_OK)) return NULL;
    EXPECT_CODE(smoke_frame_get_info(frame, &info), SMOKE_OK);
    if (info.time_s >= time_s) return frame;
    smoke_frame_release(frame);
  }
}

/* ---- cases ------------------------------------------------------------------------------ */

static void test_version_and_names(const test_context* context) {
  char header[32];
  (void)context;
  snprintf(header, sizeof(header), "%d.%d.%d", SMOKE_CLIENT_VERSION_MAJOR,
           SMOKE_CLIENT_VERSION_MINOR, SMOKE_CLIENT_VERSION_PATCH);
  CHECK(strcmp(smoke_client_version(), header) == 0);
  CHECK(strcmp(smoke_status_name(SMOKE_NOT_FOUND), "NOT_FOUND") == 0);
  CHECK(strcmp(smoke_status_name(SMOKE_NO_NEW_FRAME), "NO_NEW_FRAME") == 0);
  CHECK(strcmp(smoke_status_name(12345), "UNKNOWN_CODE") == 0);
  /* The gRPC numbers, so that a server's code reads the same everywhere. */
  CHECK(SMOKE_INVALID_ARGUMENT == 3 && SMOKE_NOT_FOUND == 5 && SMOKE_UNAVAILABLE == 14 &&
        SMOKE_UNAUTHENTICATED == 16);
}

static void test_connect_errors(const test_context* context) {
  smoke_connect_options options;
  smoke_connection* connection = NULL;
  smoke_room* room = NULL;
  (void)context;

  smoke_connect_options_init(&options);
  options.insecure = 1;
  options.connect_timeout_ms = 3000;
  options.address = "127.0.0.1:1"; /* nothing listens on port 1 */
  if (EXPECT_CODE(smoke_connect(&options, &connection), SMOKE_UNAVAILABLE)) {
    CHECK(message_contains("127.0.0.1:1"));
  }
  CHECK(connection == NULL);

  options.address = "";
  if (EXPECT_CODE(smoke_connect(&options, &connection), SMOKE_INVALID_ARGUMENT)) {
    CHECK(message_contains("address"));
  }

  options.address = "127.0.0.1:1";
  options.struct_size = 8; /* a caller built against some other layout */
  if (EXPECT_CODE(smoke_connect(&options, &connection), SMOKE_INVALID_ARGUMENT)) {
    CHECK(message_contains("struct_size"));
  }
  EXPECT_CODE(smoke_connect(NULL, &connection), SMOKE_INVALID_ARGUMENT);

  smoke_connect_options_init(&options);
  options.address = "127.0.0.1:1";
  options.tls_ca_file = "/nonexistent/ca.pem";
  if (EXPECT_CODE(smoke_connect(&options, &connection), SMOKE_NOT_FOUND)) {
    CHECK(message_contains("/nonexistent/ca.pem"));
  }

  /* Without the dial the connection opens; the first call then reports the address. */
  smoke_connect_options_init(&options);
  options.address = "127.0.0.1:1";
  options.insecure = 1;
  options.connect_timeout_ms = 0;
  options.rpc_timeout_ms = 3000;
  if (EXPECT_CODE(smoke_connect(&options, &connection), SMOKE_OK)) {
    smoke_subscribe_settings settings;
    smoke_subscription* subscription = NULL;
    EXPECT_CODE(smoke_connection_get_room(connection, "any", &room), SMOKE_UNAVAILABLE);
    CHECK(room == NULL);
    /* A subscription that may give up does so after its attempts, with the dial's error. */
    smoke_subscribe_settings_init(&settings);
    settings.max_reconnect_attempts = 2;
    settings.connect_timeout_ms = 1000;
    if (EXPECT_CODE(smoke_subscribe(connection, "any", &settings, &subscription), SMOKE_OK)) {
      if (EXPECT_CODE(smoke_subscription_wait_frame(subscription, 20000), SMOKE_UNAVAILABLE)) {
        CHECK(message_contains("127.0.0.1:1"));
      }
      smoke_subscription_close(subscription);
    }
    smoke_connection_close(connection);
  }
  smoke_connection_close(NULL); /* a no-op */
}

static void test_room_geometry(const test_context* context) {
  smoke_connection* connection = connect_to(context->address);
  smoke_room* room = NULL;
  smoke_room_info info;
  smoke_space space;
  smoke_opening opening;
  smoke_point point;
  smoke_box solid;
  size_t i;
  int internal_doors = 0;
  if (connection == NULL) return;
  EXPECT_CODE(smoke_connection_create_room(connection, "geo", context->flat_scenario, 0.0),
              SMOKE_OK);
  if (!EXPECT_CODE(smoke_connection_get_room(connection, "geo", &room), SMOKE_OK)) return;
  EXPECT_CODE(smoke_room_get_info(room, &info), SMOKE_OK);
  CHECK(strcmp(info.room_id, "geo") == 0);
  CHECK(strcmp(info.scenario_name, "flat") == 0);
  CHECK(strcmp(info.backend, "cpu") == 0);
  CHECK(info.size_m[0] == 10.0 && info.size_m[1] == 2.4 && info.size_m[2] == 5.0);
  CHECK(fabs(info.cell_size_m - 0.2) < 1e-6);
  CHECK(info.cells[0] == 50 && info.cells[1] == 12 && info.cells[2] == 25);
  CHECK(info.dt_s > 0.0);
  CHECK(info.space_count == 3 && info.solid_count == 2 && info.opening_count == 3);
  CHECK(info.fire_count == 1 && info.probe_count == 4);

  EXPECT_CODE(smoke_room_get_space(room, 0, &space), SMOKE_OK);
  CHECK(strcmp(space.name, "bedroom") == 0);
  CHECK(space.box.max_m[0] == 3.6 && space.box.max_m[1] == 2.4 && space.box.max_m[2] == 3.6);
  EXPECT_CODE(smoke_room_get_space(room, 2, &space), SMOKE_OK);
  CHECK(strcmp(space.name, "corridor") == 0);
  EXPECT_CODE(smoke_room_get_solid(room, 1, &solid), SMOKE_OK);
  CHECK(solid.min_m[0] == 6.0 && solid.max_m[1] == 0.8);
  for (i = 0; i < info.opening_count; ++i) {
    EXPECT_CODE(smoke_room_get_opening(room, i, &opening), SMOKE_OK);
    CHECK(opening.kind == SMOKE_OPENING_DOOR);
    CHECK(opening.box.min_m[0] < opening.box.max_m[0]);
    if (strcmp(opening.name, "bedroom_door") == 0) {
      CHECK(opening.internal == 1 && opening.open == 1);
      CHECK(strcmp(opening.space_a, "bedroom") == 0 && strcmp(opening.space_b, "corridor") == 0);
    }
    if (strcmp(opening.name, "stair_door") == 0) {
      CHECK(opening.internal == 0 && opening.open == 0 && opening.space_b[0] == '\0');
    }
    internal_doors += opening.internal;
  }
  CHECK(internal_doors == 2);
  EXPECT_CODE(smoke_room_get_fire(room, 0, &point), SMOKE_OK);
  CHECK(strcmp(point.name, "bed") == 0 && point.position_m[0] == 1.0);
  EXPECT_CODE(smoke_room_get_probe(room, 3, &point), SMOKE_OK);
  CHECK(strcmp(point.name, "living_head") == 0 && point.position_m[1] == 1.8);
  if (EXPECT_CODE(smoke_room_get_probe(room, 4, &point), SMOKE_OUT_OF_RANGE)) {
    CHECK(message_contains("index 4 past the 4 probes"));
  }
  EXPECT_CODE(smoke_room_get_space(room, 0, NULL), SMOKE_INVALID_ARGUMENT);
  smoke_room_release(room);
  EXPECT_CODE(smoke_connection_delete_room(connection, "geo"), SMOKE_OK);
  EXPECT_CODE(smoke_connection_get_room(connection, "geo", &room), SMOKE_NOT_FOUND);
  smoke_connection_close(connection);
}

static void check_grid(const smoke_frame* frame, const smoke_metrics* metrics) {
  smoke_grid grid;
  double sum = 0.0;
  size_t cells, i;
  if (!EXPECT_CODE(smoke_frame_get_grid(frame, &grid), SMOKE_OK)) return;
  CHECK(grid.dims[0] == 50 && grid.dims[1] == 12 && grid.dims[2] == 25);
  CHECK(grid.room_cells[0] == 50 && grid.lod == 0);
  CHECK(fabs(grid.cell_size_m - 0.2) < 1e-6);
  CHECK(grid.origin_m[0] == 0.0 && grid.origin_m[1] == 0.0 && grid.origin_m[2] == 0.0);
  cells = (size_t)grid.dims[0] * grid.dims[1] * grid.dims[2];
  for (i = 0; i < cells; ++i) {
    CHECK(grid.density[i] >= 0.0f);
    sum += grid.density[i];
  }
  /* At full resolution each cell's density is its particle count: they add up to the alive. */
  CHECK(sum > 0.0);
  CHECK(fabs(sum - (double)metrics->particles_alive) <= grid.max_abs_error * (double)cells + 1e-6);
}

static void check_particles(const smoke_frame* frame, const smoke_metrics* metrics) {
  smoke_particles particles;
  size_t i;
  if (!EXPECT_CODE(smoke_frame_get_particles(frame, &particles), SMOKE_OK)) return;
  CHECK(particles.count > 0);
  CHECK((int64_t)particles.count == metrics->particles_sent);
  CHECK((int64_t)particles.alive == metrics->particles_alive);
  CHECK(particles.weight >= 1.0);
  for (i = 0; i < particles.count; ++i) {
    const float* p = particles.positions_xyz + 3 * i;
    CHECK(p[0] >= 0.0f && p[0] <= 10.0f && p[1] >= 0.0f && p[1] <= 2.4f && p[2] >= 0.0f &&
          p[2] <= 5.0f);
    CHECK(particles.heat[i] >= 0.0f && particles.heat[i] <= 1.0f);
  }
}

static void check_metrics(const smoke_frame* frame, smoke_metrics* metrics) {
  static const char* const kSpaces[] = {"bedroom", "living", "corridor"};
  smoke_space_reading space;
  smoke_probe_reading probe;
  smoke_fire_reading fire;
  size_t i;
  EXPECT_CODE(smoke_frame_get_metrics(frame, metrics), SMOKE_OK);
  CHECK(metrics->particles_alive > 0 && metrics->particles_emitted >= metrics->particles_alive);
  CHECK(metrics->layer_height_m > 0.0 && metrics->layer_height_m <= 2.4 + 1e-6);
  CHECK(metrics->space_count == 3 && metrics->probe_count == 4 && metrics->fire_count == 1);
  for (i = 0; i < metrics->space_count && i < 3; ++i) {
    EXPECT_CODE(smoke_frame_get_space(frame, i, &space), SMOKE_OK);
    CHECK(strcmp(space.name, kSpaces[i]) == 0);
    CHECK(space.layer_height_m > 0.0 && space.layer_height_m <= 2.4 + 1e-6);
    CHECK(space.upper_temperature_c >= space.lower_temperature_c);
  }
  /* The fire's own space holds soot by now; the living room behind its shut door holds less. */
  EXPECT_CODE(smoke_frame_get_space(frame, 0, &space), SMOKE_OK);
  {
    const double bedroom_soot = space.soot_kg;
    EXPECT_CODE(smoke_frame_get_space(frame, 1, &space), SMOKE_OK);
    CHECK(bedroom_soot > 0.0 && bedroom_soot > space.soot_kg);
  }
  EXPECT_CODE(smoke_frame_get_probe(frame, 0, &probe), SMOKE_OK);
  CHECK(strcmp(probe.name, "bedroom_head") == 0);
  CHECK(probe.visibility_m > 0.0);
  for (i = 0; i < probe.value_count; ++i) {
    const char* name = NULL;
    double value = 0.0;
    EXPECT_CODE(smoke_frame_get_probe_value(frame, 0, i, &name, &value), SMOKE_OK);
    CHECK(name != NULL && name[0] != '\0' && isfinite(value));
  }
  EXPECT_CODE(smoke_frame_get_probe_value(frame, 0, probe.value_count, NULL, NULL),
              SMOKE_INVALID_ARGUMENT);
  EXPECT_CODE(smoke_frame_get_fire(frame, 0, &fire), SMOKE_OK);
  CHECK(strcmp(fire.name, "bed") == 0 && fire.burning == 1 && fire.hrr_kw > 0.0);
  EXPECT_CODE(smoke_frame_get_space(frame, 3, &space), SMOKE_OUT_OF_RANGE);
}

static void test_stream_frames(const test_context* context) {
  smoke_connection* connection = connect_to(context->address);
  smoke_subscribe_settings settings;
  smoke_subscription* subscription = NULL;
  smoke_subscription_stats stats;
  smoke_frame* frame = NULL;
  smoke_frame_info info;
  smoke_metrics metrics;
  uint64_t last_sequence = 0;
  int no_new_frame = 0, i;
  if (connection == NULL) return;
  EXPECT_CODE(smoke_connection_create_room(connection, "stream", context->flat_scenario, 20.0),
              SMOKE_OK);
  smoke_subscribe_settings_init(&settings);
  settings.rate_hz = 2.0;
  if (!EXPECT_CODE(smoke_subscribe(connection, "stream", &settings, &subscription), SMOKE_OK)) {
    return;
  }
  /* Frames as a render loop takes them: never blocking, each newer than the last. */
  for (i = 0; i < 20; ++i) {
    int code;
    EXPECT_CODE(smoke_subscription_wait_frame(subscription, 20000), SMOKE_OK);
    EXPECT_CODE(smoke_subscription_take_frame(subscription, &frame), SMOKE_OK);
    EXPECT_CODE(smoke_frame_get_info(frame, &info), SMOKE_OK);
    CHECK(info.sequence > last_sequence);
    CHECK(strcmp(info.room_id, "stream") == 0);
    last_sequence = info.sequence;
    smoke_frame_release(frame);
    code = smoke_subscription_take_frame(subscription, &frame);
    if (code == SMOKE_NO_NEW_FRAME) {
      CHECK(frame == NULL);
      ++no_new_frame;
    } else if (EXPECT_CODE(code, SMOKE_OK)) {
      smoke_frame_release(frame);
    }
  }
  CHECK(no_new_frame > 0);
  /* 30 simulated seconds in: a growing fire has filled part of the bedroom. */
  frame = frame_at(subscription, 30.0);
  if (frame != NULL) {
    EXPECT_CODE(smoke_frame_get_info(frame, &info), SMOKE_OK);
    CHECK(info.has_grid == 1 && info.has_particles == 1 && info.tick > 0);
    CHECK(info.tick_time_unix_us > 0);
    check_metrics(frame, &metrics);
    check_grid(frame, &metrics);
    check_particles(frame, &metrics);
  }
  EXPECT_CODE(smoke_subscription_get_stats(subscription, &stats), SMOKE_OK);
  CHECK(stats.state == SMOKE_STATE_STREAMING && stats.frames_received >= 20);
  CHECK(stats.frames_decoded >= 20 && stats.bytes_received > 0 && stats.last_error == SMOKE_OK);
  smoke_subscription_close(subscription);
  /* A frame outlives its subscription and its connection. */
  smoke_connection_close(connection);
  if (frame != NULL) {
    smoke_particles particles;
    EXPECT_CODE(smoke_frame_get_particles(frame, &particles), SMOKE_OK);
    CHECK(particles.count > 0 && particles.positions_xyz[1] >= 0.0f);
    smoke_frame_release(frame);
  }
}

static void test_stream_settings(const test_context* context) {
  smoke_connection* connection = connect_to(context->address);
  smoke_subscribe_settings settings;
  smoke_subscription* subscription = NULL;
  smoke_frame* frame;
  smoke_grid grid;
  smoke_field field;
  smoke_particles particles;
  smoke_metrics metrics;
  size_t i;
  if (connection == NULL) return;
  EXPECT_CODE(smoke_connection_create_room(connection, "set", context->flat_scenario, 20.0),
              SMOKE_OK);
  /* Half resolution, the lower metre only, 200 particles, coarse positions and heat. */
  smoke_subscribe_settings_init(&settings);
  settings.rate_hz = 2.0;
  settings.lod = 1;
  settings.has_region_of_interest = 1;
  settings.region_of_interest.min_m[0] = 0.0;
  settings.region_of_interest.min_m[1] = 0.0;
  settings.region_of_interest.min_m[2] = 0.0;
  settings.region_of_interest.max_m[0] = 10.0;
  settings.region_of_interest.max_m[1] = 1.0;
  settings.region_of_interest.max_m[2] = 5.0;
  settings.particle_budget = 200;
  settings.position_bits = 8;
  settings.heat_bits = 4;
  EXPECT_CODE(smoke_subscribe(connection, "set", &settings, &subscription), SMOKE_OK);
  frame = frame_at(subscription, 30.0);
  if (frame != NULL) {
    EXPECT_CODE(smoke_frame_get_grid(frame, &grid), SMOKE_OK);
    CHECK(grid.lod == 1 && fabs(grid.cell_size_m - 0.4) < 1e-6);
    CHECK(grid.dims[0] == 25 && grid.dims[1] == 3 && grid.dims[2] == 13); /* 1 m: 3 of 0.4 m */
    CHECK(grid.origin_m[1] == 0.0 && grid.room_cells[1] == 12);
    EXPECT_CODE(smoke_frame_get_particles(frame, &particles), SMOKE_OK);
    EXPECT_CODE(smoke_frame_get_metrics(frame, &metrics), SMOKE_OK);
    CHECK(particles.count == 200 && metrics.particles_alive > 200);
    CHECK(fabs(particles.weight * 200.0 - (double)metrics.particles_alive) <
          1e-6 * (double)metrics.particles_alive);
    CHECK(particles.max_position_error_m > 0.5 * 10.0 / 255.0 * 0.9);
    for (i = 0; i < particles.count; ++i) {
      const double steps = particles.heat[i] * 15.0; /* 4 bits: multiples of 1/15 */
      CHECK(fabs(steps - floor(steps + 0.5)) < 1e-4);
    }
    smoke_frame_release(frame);
  }
  smoke_subscription_close(subscription);

  /* The bandwidth budget: the soot field of a 250 kbit/s stream comes on coarser cells than
   * that of a 16 Mbit/s one (the fields cost most: the server coarsens them first). */
  {
    const uint32_t budgets[2] = {250, 16000};
    double cell_m[2] = {0.0, 0.0};
    for (i = 0; i < 2; ++i) {
      smoke_subscribe_settings_init(&settings);
      settings.channels = SMOKE_CHANNEL_SOOT;
      settings.max_kbit_per_s = budgets[i];
      EXPECT_CODE(smoke_subscribe(connection, "set", &settings, &subscription), SMOKE_OK);
      frame = frame_at(subscription, 0.0);
      if (frame != NULL) {
        if (EXPECT_CODE(smoke_frame_get_soot(frame, &field), SMOKE_OK)) cell_m[i] = field.cell_size_m;
        smoke_frame_release(frame);
      }
      smoke_subscription_close(subscription);
    }
    CHECK(cell_m[1] > 0.0 && cell_m[0] > cell_m[1]);
  }

  /* Metrics alone: the frame has neither grid nor particles. */
  smoke_subscribe_settings_init(&settings);
  settings.channels = SMOKE_CHANNEL_METRICS;
  EXPECT_CODE(smoke_subscribe(connection, "set", &settings, &subscription), SMOKE_OK);
  frame = frame_at(subscription, 0.0);
  if (frame != NULL) {
    EXPECT_CODE(smoke_frame_get_grid(frame, &grid), SMOKE_NOT_IN_FRAME);
    EXPECT_CODE(smoke_frame_get_particles(frame, &particles), SMOKE_NOT_IN_FRAME);
    EXPECT_CODE(smoke_frame_get_metrics(frame, &metrics), SMOKE_OK);
    CHECK(metrics.space_count == 3);
    EXPECT_CODE(smoke_frame_get_soot(frame, &field), SMOKE_NOT_IN_FRAME);
    smoke_frame_release(frame);
  }
  smoke_subscription_close(subscription);

  /* The soot and temperature fields, as float arrays over the whole room. */
  smoke_subscribe_settings_init(&settings);
  settings.channels = SMOKE_CHANNEL_SOOT | SMOKE_CHANNEL_TEMPERATURE;
  EXPECT_CODE(smoke_subscribe(connection, "set", &settings, &subscription), SMOKE_OK);
  frame = frame_at(subscription, 0.0);
  if (frame != NULL) {
    EXPECT_CODE(smoke_frame_get_grid(frame, &grid), SMOKE_NOT_IN_FRAME);
    if (EXPECT_CODE(smoke_frame_get_soot(frame, &field), SMOKE_OK)) {
      CHECK(field.min_value == 0.0 && field.max_value > 0.0 && field.max_abs_error > 0.0);
      CHECK(field.dims[0] * field.dims[1] * field.dims[2] > 0);
      CHECK(field.cell_size_m > 0.0);
      for (i = 0; i < (size_t)field.dims[0] * field.dims[1] * field.dims[2]; ++i) {
        CHECK(field.values[i] >= 0.0f && field.values[i] <= (float)field.max_value);
      }
    }
    if (EXPECT_CODE(smoke_frame_get_temperature(frame, &field), SMOKE_OK)) {
      CHECK(field.min_value < 20.0 && field.max_value > 20.0);
      /* Ambient air at 20 C everywhere the fire has not warmed. */
      CHECK(fabs(field.values[0] - 20.0f) < 20.0f);
    }
    smoke_frame_release(frame);
  }
  smoke_subscription_close(subscription);
  smoke_connection_close(connection);
}

/* A subscription the server refuses: wait_frame and take_frame report its code and message. */
static void expect_refused(smoke_connection* connection, const char* room,
                           const smoke_subscribe_settings* settings, int code,
                           const char* message) {
  smoke_subscription* subscription = NULL;
  smoke_subscription_stats stats;
  smoke_frame* frame = NULL;
  if (!EXPECT_CODE(smoke_subscribe(connection, room, settings, &subscription), SMOKE_OK)) return;
  if (EXPECT_CODE(smoke_subscription_wait_frame(subscription, 20000), code)) {
    CHECK(message_contains(message));
  }
  EXPECT_CODE(smoke_subscription_take_frame(subscription, &frame), code);
  CHECK(frame == NULL);
  EXPECT_CODE(smoke_subscription_get_stats(subscription, &stats), SMOKE_OK);
  CHECK(stats.state == SMOKE_STATE_FAILED && stats.last_error == code);
  smoke_subscription_close(subscription);
}

static void test_unknown_room(const test_context* context) {
  smoke_connection* connection = connect_to(context->address);
  smoke_room* room = NULL;
  if (connection == NULL) return;
  if (EXPECT_CODE(smoke_connection_get_room(connection, "nope", &room), SMOKE_NOT_FOUND)) {
    CHECK(message_contains("nope"));
  }
  CHECK(room == NULL);
  expect_refused(connection, "nope", NULL, SMOKE_NOT_FOUND, "nope");
  EXPECT_CODE(smoke_connection_delete_room(connection, "nope"), SMOKE_NOT_FOUND);
  smoke_connection_close(connection);
}

static void test_bad_settings(const test_context* context) {
  smoke_connection* connection = connect_to(context->address);
  smoke_subscribe_settings settings;
  smoke_subscription* subscription = NULL;
  if (connection == NULL) return;
  EXPECT_CODE(smoke_connection_create_room(connection, "bad", context->flat_scenario, 1.0),
              SMOKE_OK);
  /* Refused by the server, which names the field. */
  smoke_subscribe_settings_init(&settings);
  settings.rate_hz = 1000.0;
  expect_refused(connection, "bad", &settings, SMOKE_INVALID_ARGUMENT, "rate_hz");
  smoke_subscribe_settings_init(&settings);
  settings.heat_bits = 9;
  expect_refused(connection, "bad", &settings, SMOKE_INVALID_ARGUMENT, "heat_bits");
  smoke_subscribe_settings_init(&settings);
  settings.channels = 0;
  expect_refused(connection, "bad", &settings, SMOKE_INVALID_ARGUMENT, "channels");
  /* Refused by the library before any stream. */
  smoke_subscribe_settings_init(&settings);
  settings.channels = 32;
  if (EXPECT_CODE(smoke_subscribe(connection, "bad", &settings, &subscription),
                  SMOKE_INVALID_ARGUMENT)) {
    CHECK(message_contains("channels"));
  }
  CHECK(subscription == NULL);
  smoke_subscribe_settings_init(&settings);
  settings.struct_size = 4;
  if (EXPECT_CODE(smoke_subscribe(connection, "bad", &settings, &subscription),
                  SMOKE_INVALID_ARGUMENT)) {
    CHECK(message_contains("struct_size"));
  }
  smoke_subscribe_settings_init(&settings);
  settings.max_reconnect_attempts = -1;
  EXPECT_CODE(smoke_subscribe(connection, "bad", &settings, &subscription), SMOKE_INVALID_ARGUMENT);
  EXPECT_CODE(smoke_subscribe(connection, "", NULL, &subscription), SMOKE_INVALID_ARGUMENT);
  EXPECT_CODE(smoke_subscribe(connection, "bad", NULL, NULL), SMOKE_INVALID_ARGUMENT);
  EXPECT_CODE(smoke_subscription_take_frame(NULL, NULL), SMOKE_INVALID_ARGUMENT);
  smoke_connection_close(connection);
}

static void test_create_room_errors(const test_context* context) {
  static const char kNegativeCell[] =
      "name: \"neg\" room { name: \"r\" size_m { x: 4 y: 3 z: 4 } cell_size_m: -1 }";
  smoke_connection* connection = connect_to(context->address);
  if (connection == NULL) return;
  if (EXPECT_CODE(smoke_connection_create_room(connection, "c", "room { size_m { x: ", 1.0),
                  SMOKE_INVALID_ARGUMENT)) {
    CHECK(message_contains("line 1"));
  }
  if (EXPECT_CODE(smoke_connection_create_room(connection, "c", kNegativeCell, 1.0),
                  SMOKE_INVALID_ARGUMENT)) {
    CHECK(message_contains("cell_size_m"));
  }
  if (EXPECT_CODE(smoke_connection_create_room(connection, "bad id!", context->flat_scenario, 1.0),
                  SMOKE_INVALID_ARGUMENT)) {
    CHECK(message_contains("room_id"));
  }
  EXPECT_CODE(smoke_connection_create_room(connection, "c", context->flat_scenario, 1.0), SMOKE_OK);
  EXPECT_CODE(smoke_connection_create_room(connection, "c", context->flat_scenario, 1.0),
              SMOKE_ALREADY_EXISTS);
  EXPECT_CODE(smoke_connection_create_room(connection, "d", context->flat_scenario, 1e9),
              SMOKE_INVALID_ARGUMENT);
  EXPECT_CODE(smoke_connection_create_room(connection, "d", NULL, 1.0), SMOKE_INVALID_ARGUMENT);
  smoke_connection_close(connection);
}

/* A server with a token file: the connection's bearer token decides what it may do. */
static void test_token_roles(const test_context* context) {
  smoke_connection* anonymous = connect_with_token(context->address, NULL);
  smoke_connection* observer = connect_with_token(context->address, kObserverToken);
  smoke_connection* instructor = connect_with_token(context->address, kInstructorToken);
  smoke_subscription* subscription = NULL;
  smoke_room* room = NULL;
  smoke_frame* frame;
  if (anonymous == NULL || observer == NULL || instructor == NULL) return;
  EXPECT_CODE(smoke_connection_get_room(anonymous, "tok", &room), SMOKE_UNAUTHENTICATED);
  EXPECT_CODE(smoke_connection_create_room(observer, "tok", context->flat_scenario, 20.0),
              SMOKE_PERMISSION_DENIED);
  EXPECT_CODE(smoke_connection_create_room(instructor, "tok", context->flat_scenario, 20.0),
              SMOKE_OK);
  if (EXPECT_CODE(smoke_connection_get_room(observer, "tok", &room), SMOKE_OK)) {
    smoke_room_release(room);
  }
  expect_refused(anonymous, "tok", NULL, SMOKE_UNAUTHENTICATED, "");
  EXPECT_CODE(smoke_subscribe(observer, "tok", NULL, &subscription), SMOKE_OK);
  frame = frame_at(subscription, 0.0);
  CHECK(frame != NULL);
  smoke_frame_release(frame);
  smoke_subscription_close(subscription);
  EXPECT_CODE(smoke_connection_delete_room(observer, "tok"), SMOKE_PERMISSION_DENIED);
  EXPECT_CODE(smoke_connection_delete_room(instructor, "tok"), SMOKE_OK);
  smoke_connection_close(anonymous);
  smoke_connection_close(observer);
  smoke_connection_close(instructor);
}

/* Render threads taking from one subscription at once: no frame is handed out twice, each
 * thread's frames come in order, and every frame reads whole. */
enum { kTakers = 3, kMaxTaken = 4096 };

typedef struct taker {
  smoke_subscription* subscription;
  uint64_t sequences[kMaxTaken];
  size_t taken;
  int errors;
} taker;

static void* take_for_a_second(void* arg) {
  taker* self = (taker*)arg;
  const struct timespec pause = {0, 1000000}; /* 1 ms, a short render frame */
  int i;
  for (i = 0; i < 1000 && self->taken < kMaxTaken; ++i) {
    smoke_frame* frame = NULL;
    smoke_frame_info info;
    smoke_particles particles;
    smoke_subscription_stats stats;
    const int code = smoke_subscription_take_frame(self->subscription, &frame);
    if (code == SMOKE_OK) {
      if (smoke_frame_get_info(frame, &info) != SMOKE_OK) ++self->errors;
      if (smoke_frame_get_particles(frame, &particles) != SMOKE_OK ||
          (particles.count > 0 && particles.positions_xyz[3 * particles.count - 1] < 0.0f)) {
        ++self->errors;
      }
      self->sequences[self->taken++] = info.sequence;
      smoke_frame_release(frame);
    } else if (code != SMOKE_NO_NEW_FRAME) {
      ++self->errors;
    }
    if (smoke_subscription_get_stats(self->subscription, &stats) != SMOKE_OK) ++self->errors;
    nanosleep(&pause, NULL);
  }
  return NULL;
}

static void test_concurrent_takers(const test_context* context) {
  smoke_connection* connection = connect_to(context->address);
  smoke_subscribe_settings settings;
  smoke_subscription* subscription = NULL;
  static taker takers[kTakers];
  pthread_t threads[kTakers];
  size_t i, j, k, total = 0;
  if (connection == NULL) return;
  EXPECT_CODE(smoke_connection_create_room(connection, "many", context->flat_scenario, 20.0),
              SMOKE_OK);
  smoke_subscribe_settings_init(&settings);
  settings.rate_hz = 5.0; /* about 100 frames per wall second */
  if (!EXPECT_CODE(smoke_subscribe(connection, "many", &settings, &subscription), SMOKE_OK)) {
    return;
  }
  EXPECT_CODE(smoke_subscription_wait_frame(subscription, 20000), SMOKE_OK);
  for (i = 0; i < kTakers; ++i) {
    takers[i].subscription = subscription;
    CHECK(pthread_create(&threads[i], NULL, take_for_a_second, &takers[i]) == 0);
  }
  for (i = 0; i < kTakers; ++i) pthread_join(threads[i], NULL);
  for (i = 0; i < kTakers; ++i) {
    CHECK(takers[i].errors == 0);
    total += takers[i].taken;
    for (j = 1; j < takers[i].taken; ++j) {
      CHECK(takers[i].sequences[j] > takers[i].sequences[j - 1]);
    }
    for (k = i + 1; k < kTakers; ++k) {
      for (j = 0; j < takers[i].taken; ++j) {
        size_t m;
        for (m = 0; m < takers[k].taken; ++m) {
          CHECK(takers[i].sequences[j] != takers[k].sequences[m]);
        }
      }
    }
  }
  CHECK(total >= 20);
  printf("%zu frames taken by %d threads\n", total, kTakers);
  smoke_subscription_close(subscription);
  smoke_connection_close(connection);
}

/* A server with TLS (a self-signed certificate for 127.0.0.1) and tokens: the connection with
 * the certificate as its root streams frames; one that does not trust it, or speaks plaintext,
 * fails its dial with UNAVAILABLE. */
static void test_tls(const test_context* context) {
  smoke_connect_options options;
  smoke_connection* connection = NULL;
  smoke_subscription* subscription = NULL;
  smoke_frame* frame;
  smoke_connect_options_init(&options);
  options.address = context->address;
  options.token = kInstructorToken;
  options.tls_ca_file = context->tls_ca_file;
  if (!EXPECT_CODE(smoke_connect(&options, &connection), SMOKE_OK)) return;
  EXPECT_CODE(smoke_connection_create_room(connection, "tls", context->flat_scenario, 20.0),
              SMOKE_OK);
  EXPECT_CODE(smoke_subscribe(connection, "tls", NULL, &subscription), SMOKE_OK);
  frame = frame_at(subscription, 1.0);
  CHECK(frame != NULL);
  smoke_frame_release(frame);
  smoke_subscription_close(subscription);
  smoke_connection_close(connection);

  options.tls_ca_file = NULL; /* the system roots do not sign a self-signed certificate */
  options.connect_timeout_ms = 3000;
  EXPECT_CODE(smoke_connect(&options, &connection), SMOKE_UNAVAILABLE);
  options.insecure = 1;
  EXPECT_CODE(smoke_connect(&options, &connection), SMOKE_UNAVAILABLE);
}

enum server_mode {
  kPlain,  /* --insecure */
  kTokens, /* --insecure with a token file: kInstructorToken, kObserverToken */
  kTls     /* TLS with a certificate made by the test, and the token file */
};

typedef struct test_case {
  const char* name;
  void (*run)(const test_context* context);
  enum server_mode mode;
} test_case;

static const test_case kCases[] = {
    {"VersionAndNames", test_version_and_names, kPlain},
    {"ConnectErrors", test_connect_errors, kPlain},
    {"RoomGeometry", test_room_geometry, kPlain},
    {"StreamFrames", test_stream_frames, kPlain},
    {"StreamSettings", test_stream_settings, kPlain},
    {"UnknownRoom", test_unknown_room, kPlain},
    {"BadSettings", test_bad_settings, kPlain},
    {"CreateRoomErrors", test_create_room_errors, kPlain},
    {"TokenRoles", test_token_roles, kTokens},
    {"ConcurrentTakers", test_concurrent_takers, kPlain},
    {"Tls", test_tls, kTls},
};

/* The files a case's server needs, in a temporary directory. */
typedef struct server_files {
  char dir[64];
  char tokens[128];
  char cert[128];
  char key[128];
} server_files;

/* A token file in the server's format ("<token> <role> [name]" lines). */
static int write_token_file(const char* path) {
  FILE* file = fopen(path, "w");
  if (file == NULL) {
    perror(path);
    return -1;
  }
  fprintf(file, "# test tokens\n%s instructor alice\n%s observer bob\n", kInstructorToken,
          kObserverToken);
  fclose(file);
  /* The server refuses a token file that others may read. */
  if (chmod(path, S_IRUSR | S_IWUSR) != 0) {
    perror(path);
    return -1;
  }
  return 0;
}

/* A self-signed certificate for localhost and 127.0.0.1, by the openssl CLI. */
static int make_certificate(const char* openssl, const server_files* files) {
  char command[1024];
  snprintf(command, sizeof(command),
           "%s req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=localhost -addext "
           "subjectAltName=DNS:localhost,IP:127.0.0.1 -keyout %s -out %s 2>/dev/null",
           openssl, files->key, files->cert);
  if (system(command) == 0) return 0;
  fprintf(stderr, "failed: %s\n", command);
  return -1;
}

/* The server's flags for `mode` into args (NULL-terminated); -1 when its files cannot be made. */
static int prepare_server(enum server_mode mode, const char* openssl, server_files* files,
                          const char** args) {
  size_t n = 0;
  snprintf(files->dir, sizeof(files->dir), "/tmp/smoke_client_c.XXXXXX");
  if (mkdtemp(files->dir) == NULL) {
    perror("mkdtemp");
    return -1;
  }
  snprintf(files->tokens, sizeof(files->tokens), "%s/tokens", files->dir);
  snprintf(files->cert, sizeof(files->cert), "%s/server.crt", files->dir);
  snprintf(files->key, sizeof(files->key), "%s/server.key", files->dir);
  if (mode != kTls) args[n++] = "--insecure";
  if (mode != kPlain) {
    if (write_token_file(files->tokens) != 0) return -1;
    args[n++] = "--token_file";
    args[n++] = files->tokens;
  }
  if (mode == kTls) {
    if (make_certificate(openssl, files) != 0) return -1;
    args[n++] = "--tls_cert_file";
    args[n++] = files->cert;
    args[n++] = "--tls_key_file";
    args[n++] = files->key;
  }
  args[n] = NULL;
  return 0;
}

static void remove_server_files(const server_files* files) {
  unlink(files->tokens);
  unlink(files->cert);
  unlink(files->key);
  rmdir(files->dir);
}

int main(int argc, char** argv) {
  server_process server;
  server_files files;
  test_context context;
  char path[4096];
  const char* server_args[8];
  size_t i;
  const test_case* selected = NULL;
  if (argc != 5) {
    fprintf(stderr, "usage: %s SMOKE_SERVER SCENARIOS_DIR OPENSSL CASE\n", argv[0]);
    return 2;
  }
  for (i = 0; i < sizeof(kCases) / sizeof(kCases[0]); ++i) {
    if (strcmp(kCases[i].name, argv[4]) == 0) selected = &kCases[i];
  }
  if (selected == NULL) {
    fprintf(stderr, "no case %s\n", argv[4]);
    return 2;
  }
  snprintf(path, sizeof(path), "%s/flat.textproto", argv[2]);
  context.flat_scenario = read_file(path);
  if (context.flat_scenario == NULL) {
    fprintf(stderr, "cannot read %s\n", path);
    return 2;
  }
  if (prepare_server(selected->mode, argv[3], &files, server_args) != 0 ||
      server_process_start(argv[1], server_args, &server) != 0) {
    remove_server_files(&files);
    return 2;
  }
  context.address = server.address;
  context.tls_ca_file = files.cert;
  selected->run(&context);
  if (server_process_stop(&server) != 0) {
    fprintf(stderr, "smoke-server did not shut down cleanly\n");
    ++failures;
  }
  free(context.flat_scenario);
  remove_server_files(&files);
  printf("%s: %s (%d failed checks)\n", selected->name, failures == 0 ? "PASS" : "FAIL", failures);
  return failures == 0 ? 0 : 1;
}
