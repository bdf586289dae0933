/* smoke_client.h: the C API of the smoke client library (libsmoke_client.so).
 *
 * A game engine (Unity, Godot, Unreal, Python ctypes) that cannot build against gRPC++, Abseil
 * or protobuf reads a smoke-server room's stream through these C99 functions: connect, create or
 * look up a room, subscribe, and take the latest decoded frame once per rendered frame.
 *
 *   smoke_connect_options options;
 *   smoke_connect_options_init(&options);
 *   options.address = "127.0.0.1:50051";
 *   options.insecure = 1;
 *   smoke_connection* connection = NULL;
 *   if (smoke_connect(&options, &connection) != SMOKE_OK) puts(smoke_last_error_message());
 *
 *   smoke_subscribe_settings settings;
 *   smoke_subscribe_settings_init(&settings);         // grid + particles + metrics, 10 Hz
 *   smoke_subscription* subscription = NULL;
 *   smoke_subscribe(connection, "kitchen", &settings, &subscription);
 *
 *   // Render thread, every frame: never blocks on the network.
 *   smoke_frame* frame = NULL;
 *   if (smoke_subscription_take_frame(subscription, &frame) == SMOKE_OK) {
 *     smoke_grid grid;
 *     if (smoke_frame_get_grid(frame, &grid) == SMOKE_OK) Upload3dTexture(grid.density, grid.dims);
 *     smoke_frame_release(frame);
 *   }
 *   ...
 *   smoke_subscription_close(subscription);
 *   smoke_connection_close(connection);
 *
 * Units and axes. SI units, named in the field (_m metres, _s seconds, _kw kilowatts, _c degrees
 * Celsius, _kg kilograms, _kg_m3 kilograms per cubic metre). Positions are in the room frame of
 * proto/smoke/v1/scenario.proto: metres, y up, the room's interior is [0, size_m] on each axis.
 * Grids are stored x fastest, then y, then z: cell (i, j, k) is density[i + dims[0] * (j +
 * dims[1] * k)], and its minimum corner is origin_m + cell_size_m * (i, j, k).
 *
 * Errors. Every fallible function returns an int status: SMOKE_OK (0), one of the gRPC codes
 * (1..16, the same numbers as grpc::StatusCode and absl::StatusCode; a server error arrives with
 * its own code) or a client-side code (SMOKE_NO_NEW_FRAME, SMOKE_NOT_IN_FRAME, >= 100). A null
 * handle or output pointer, or a settings struct whose struct_size is not one this library knows,
 * gives SMOKE_INVALID_ARGUMENT; an index past a count gives SMOKE_OUT_OF_RANGE.
 * smoke_last_error_message() describes the last failure on the calling thread (for server errors
 * the server's message, e.g. "GetRoom: room_id: no room \"x\""); it is "" after a success.
 *
 * Ownership. Handles (smoke_connection, smoke_subscription, smoke_frame, smoke_room) are
 * created by the library and freed only by their close / release function; pass NULL to those
 * and nothing happens. Strings and arrays that the read functions return (names, density,
 * positions) point into the handle they were read from and stay valid until that handle is
 * released; copy what you keep. A frame or room handle stays valid after its subscription or
 * connection is closed. Out-structs are plain data the caller owns; they never change layout
 * within a major version (new data comes as new functions), while the in-structs
 * (smoke_connect_options, smoke_subscribe_settings) carry a struct_size so that they can grow:
 * always fill them with their _init function first.
 *
 * Allocation. A subscription's background thread decodes each frame into a small pool of
 * buffers that it reuses. smoke_subscription_take_frame allocates one frame handle, which holds
 * a reference to the decoded frame and the density and xyz position arrays derived from it;
 * smoke_frame_release frees all of it. Nothing else allocates per frame. A frame held keeps its
 * decoded buffers out of the pool (the thread then decodes into new ones): release it promptly.
 *
 * Threading. A subscription owns one background thread that reads the stream, reconnects with
 * exponential backoff after a drop (permanent errors such as NOT_FOUND or INVALID_ARGUMENT end
 * it) and decodes. smoke_subscription_take_frame copies one pointer under a lock that the
 * background thread holds only to swap it, so it never waits on decoding or I/O. Every
 * function may be called from any thread. A connection may serve several subscriptions and
 * threads at once; a frame or room handle is immutable, so several threads may read one. Close
 * a handle once, after every other call on it has returned.
 */
#ifndef SMOKE_CLIENT_C_SMOKE_CLIENT_H_
#define SMOKE_CLIENT_C_SMOKE_CLIENT_H_

#include <stddef.h>
#include <stdint.h>

#if defined(__GNUC__)
#define SMOKE_CLIENT_API __attribute__((visibility("default")))
#else
#define SMOKE_CLIENT_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* The version of this header; smoke_client_version() gives the library's. The major version
 * changes when the ABI breaks. */
#define SMOKE_CLIENT_VERSION_MAJOR 0
#define SMOKE_CLIENT_VERSION_MINOR 2
#define SMOKE_CLIENT_VERSION_PATCH 0

/* Status codes. 1..16 are gRPC's codes; >= 100 are the client's own. */
enum {
  SMOKE_OK = 0,
  SMOKE_CANCELLED = 1,
  SMOKE_UNKNOWN = 2,
  SMOKE_INVALID_ARGUMENT = 3,
  SMOKE_DEADLINE_EXCEEDED = 4,
  SMOKE_NOT_FOUND = 5,
  SMOKE_ALREADY_EXISTS = 6,
  SMOKE_PERMISSION_DENIED = 7,
  SMOKE_RESOURCE_EXHAUSTED = 8,
  SMOKE_FAILED_PRECONDITION = 9,
  SMOKE_ABORTED = 10,
  SMOKE_OUT_OF_RANGE = 11,
  SMOKE_UNIMPLEMENTED = 12,
  SMOKE_INTERNAL = 13,
  SMOKE_UNAVAILABLE = 14,
  SMOKE_DATA_LOSS = 15,
  SMOKE_UNAUTHENTICATED = 16,
  SMOKE_NO_NEW_FRAME = 100, /* take_frame: nothing newer than the last frame taken */
  SMOKE_NOT_IN_FRAME = 101  /* the frame lacks that part (its channel was not subscribed) */
};

/* Channels, a bit mask (smoke_subscribe_settings.channels). */
enum {
  SMOKE_CHANNEL_GRID = 1,      /* the density grid */
  SMOKE_CHANNEL_PARTICLES = 2, /* a particle batch */
  SMOKE_CHANNEL_METRICS = 4,   /* layer heights, spaces, probes, fires, counts */
  SMOKE_CHANNEL_SOOT = 8,      /* soot density per cell, kg/m^3 (smoke_frame_get_soot) */
  SMOKE_CHANNEL_TEMPERATURE = 16 /* gas temperature per cell, degrees C (..._get_temperature) */
};

/* Opening kinds (scenario.proto OpeningKind). */
enum {
  SMOKE_OPENING_UNSPECIFIED = 0,
  SMOKE_OPENING_DOOR = 1,
  SMOKE_OPENING_WINDOW = 2,
  SMOKE_OPENING_VENT = 3
};

/* Subscription states (smoke_subscription_stats.state). */
enum {
  SMOKE_STATE_CONNECTING = 0,   /* the first attempt, before any frame */
  SMOKE_STATE_STREAMING = 1,    /* a stream is open and has delivered a frame */
  SMOKE_STATE_RECONNECTING = 2, /* the stream dropped; backing off or retrying */
  SMOKE_STATE_FAILED = 3,       /* a permanent error ended it (take_frame returns it) */
  SMOKE_STATE_STOPPED = 4       /* closed */
};

typedef struct smoke_connection smoke_connection;
typedef struct smoke_subscription smoke_subscription;
typedef struct smoke_frame smoke_frame;
typedef struct smoke_room smoke_room;

/* ---- Library ---------------------------------------------------------------------------- */

/* "MAJOR.MINOR.PATCH" of the loaded library; static storage. */
SMOKE_CLIENT_API const char* smoke_client_version(void);
/* The status codes' names ("NOT_FOUND", "NO_NEW_FRAME"); "UNKNOWN_CODE" for any other. */
SMOKE_CLIENT_API const char* smoke_status_name(int status);
/* The message of the calling thread's last failure; "" after a success. Valid until the
 * thread's next call into the library. */
SMOKE_CLIENT_API const char* smoke_last_error_message(void);

/* ---- Connection ------------------------------------------------------------------------- */

typedef struct smoke_connect_options {
  uint32_t struct_size;        /* sizeof(smoke_connect_options); set by the init function */
  const char* address;         /* host:port of the smoke-server; required */
  int insecure;                /* 1: plaintext (the server's --insecure, loopback only) */
  const char* tls_ca_file;     /* PEM file of the roots that sign the server; NULL: system */
  const char* tls_cert_file;   /* PEM client certificate for mutual TLS; NULL: none */
  const char* tls_key_file;    /* its PEM private key */
  const char* tls_server_name; /* overrides the name checked in the server's certificate */
  const char* token;           /* bearer token sent with every call; NULL: none */
  int32_t connect_timeout_ms;  /* smoke_connect waits this long for the channel; 0: no dial */
  int32_t rpc_timeout_ms;      /* deadline of each unary call (get/create/delete room), > 0 */
} smoke_connect_options;

/* Defaults: no address, TLS with system roots, no token, 5000 ms dial, 10000 ms calls. */
SMOKE_CLIENT_API void smoke_connect_options_init(smoke_connect_options* options);

/* Opens a channel and, unless connect_timeout_ms is 0, waits for it to connect.
 * INVALID_ARGUMENT: no address, a bad struct_size, a certificate without its key, a negative
 * timeout; NOT_FOUND / PERMISSION_DENIED: an unreadable PEM file; UNAVAILABLE: the server did
 * not answer within connect_timeout_ms (refused, unknown host, TLS failure). */
SMOKE_CLIENT_API int smoke_connect(const smoke_connect_options* options, smoke_connection** out);
/* Closes the connection; subscriptions made from it keep their own reference to the channel. */
SMOKE_CLIENT_API void smoke_connection_close(smoke_connection* connection);

/* Creates room `room_id` from a scenario in protobuf text format (the contents of a file under
 * scenarios/, which must not need a mesh file), running at `time_scale` simulated seconds per
 * wall second (0: real time). Needs an instructor token on a server with tokens. Errors:
 * INVALID_ARGUMENT for text that does not parse (its line and column) or a scenario the server
 * rejects, ALREADY_EXISTS, RESOURCE_EXHAUSTED, PERMISSION_DENIED, UNAVAILABLE. */
SMOKE_CLIENT_API int smoke_connection_create_room(smoke_connection* connection, const char* room_id,
                                                  const char* scenario_textproto,
                                                  double time_scale);
/* Deletes a room; its subscribers end with NOT_FOUND. NOT_FOUND for an unknown room. */
SMOKE_CLIENT_API int smoke_connection_delete_room(smoke_connection* connection,
                                                  const char* room_id);

/* ---- Room geometry (GetRoom) ------------------------------------------------------------ */

typedef struct smoke_box {
  double min_m[3];
  double max_m[3];
} smoke_box;

typedef struct smoke_room_info {
  const char* room_id;
  const char* scenario_name;
  const char* backend; /* "reference", "cpu" or "gpu" */
  double size_m[3];    /* the interior, from the origin */
  double cell_size_m;  /* edge of one grid cell */
  uint32_t cells[3];   /* interior cells per axis (nx, ny, nz) */
  double dt_s;         /* simulation step */
  int64_t particle_budget;
  size_t space_count;
  size_t solid_count;
  size_t opening_count;
  size_t fire_count;
  size_t probe_count;
} smoke_room_info;

typedef struct smoke_space {
  const char* name;
  smoke_box box; /* a room without spaces has one: the whole room */
} smoke_space;

typedef struct smoke_opening {
  const char* name;
  int kind;            /* SMOKE_OPENING_* */
  int internal;        /* 1: between two spaces; 0: to the outside */
  int open;            /* when the room was read */
  smoke_box box;       /* the cells it covers, cell faces */
  const char* space_a; /* the space behind it (an internal one's first) */
  const char* space_b; /* an internal one's second space; "" for the outside */
} smoke_opening;

typedef struct smoke_point {
  const char* name;
  double position_m[3];
} smoke_point;

/* Reads room `room_id` (RoomInfo and its RoomGeometry) into a new handle. NOT_FOUND for an
 * unknown room; the server's codes otherwise. */
SMOKE_CLIENT_API int smoke_connection_get_room(smoke_connection* connection, const char* room_id,
                                               smoke_room** out);
SMOKE_CLIENT_API void smoke_room_release(smoke_room* room);
SMOKE_CLIENT_API int smoke_room_get_info(const smoke_room* room, smoke_room_info* out);
/* The index-th item, 0 <= index < its count in smoke_room_info; OUT_OF_RANGE past it. */
SMOKE_CLIENT_API int smoke_room_get_space(const smoke_room* room, size_t index, smoke_space* out);
SMOKE_CLIENT_API int smoke_room_get_solid(const smoke_room* room, size_t index, smoke_box* out);
SMOKE_CLIENT_API int smoke_room_get_opening(const smoke_room* room, size_t index,
                                            smoke_opening* out);
SMOKE_CLIENT_API int smoke_room_get_fire(const smoke_room* room, size_t index, smoke_point* out);
SMOKE_CLIENT_API int smoke_room_get_probe(const smoke_room* room, size_t index, smoke_point* out);

/* ---- Subscription ----------------------------------------------------------------------- */

/* SubscribeRequest's settings (proto/smoke/v1/service.proto). A 0 means "unset: the server's
 * default" for the fields whose valid range excludes 0; the server checks the ranges and ends
 * the stream with INVALID_ARGUMENT (naming the field) for a value outside them. */
typedef struct smoke_subscribe_settings {
  uint32_t struct_size;           /* sizeof(smoke_subscribe_settings); set by the init function */
  uint32_t channels;              /* SMOKE_CHANNEL_* mask, at least one */
  double rate_hz;                 /* frames per simulated second, [0.01, 100]; 0: 10 */
  uint32_t lod;                   /* grid level of detail: 0 full, 1 2x, 2 4x downsampled */
  int has_region_of_interest;     /* 1: only grid cells overlapping region_of_interest */
  smoke_box region_of_interest;   /* metres, min < max on every axis */
  uint32_t particle_budget;       /* most particles per batch; 0: 10,000 */
  uint32_t position_bits;         /* position quantisation per axis, [4, 20]; 0: 10 */
  double max_position_error_m;    /* [0.0005, 1], overrides position_bits; 0: unset */
  uint32_t heat_bits;             /* heat quantisation, [1, 8]; 0: 8 */
  int32_t max_reconnect_attempts; /* consecutive failed attempts before giving up; 0: never */
  int32_t connect_timeout_ms;     /* per attempt, > 0 */
  uint32_t max_kbit_per_s;        /* the stream's bandwidth budget; 0: the server's (1000). The
                                   * server fits the stream to it (level of detail, particles,
                                   * their rate, heat bits: docs/codec.md). Since 0.2: it fills
                                   * what was padding, so the struct's size is unchanged. */
} smoke_subscribe_settings;

/* Defaults: every channel, the server's defaults for the rest, reconnect forever, 5000 ms. */
SMOKE_CLIENT_API void smoke_subscribe_settings_init(smoke_subscribe_settings* settings);

/* Starts the background thread that streams room `room_id` (NULL settings: the defaults).
 * INVALID_ARGUMENT here for a null or empty room id, a bad struct_size, unknown channel bits or
 * a bad reconnect setting; the server's verdict (NOT_FOUND room, INVALID_ARGUMENT setting,
 * PERMISSION_DENIED) arrives from the stream: smoke_subscription_wait_frame and take_frame
 * return it once the subscription has failed. */
SMOKE_CLIENT_API int smoke_subscribe(smoke_connection* connection, const char* room_id,
                                     const smoke_subscribe_settings* settings,
                                     smoke_subscription** out);
/* Stops the thread (cancels the stream, joins) and frees the handle. Frames taken stay valid. */
SMOKE_CLIENT_API void smoke_subscription_close(smoke_subscription* subscription);

/* The newest decoded frame if it is newer than the last one taken from this subscription, as a
 * new handle the caller releases; never blocks. SMOKE_NO_NEW_FRAME (and *out = NULL) when there
 * is none; the subscription's error once it has failed (state SMOKE_STATE_FAILED). Frames taken
 * in a row skip those decoded in between (latest wins). */
SMOKE_CLIENT_API int smoke_subscription_take_frame(smoke_subscription* subscription,
                                                   smoke_frame** out);
/* Blocks up to timeout_ms until take_frame would return a frame: SMOKE_OK then (nothing is
 * taken), DEADLINE_EXCEEDED on timeout, the subscription's error when it failed. For loading
 * screens, tools and tests; not for a render thread. */
SMOKE_CLIENT_API int smoke_subscription_wait_frame(smoke_subscription* subscription,
                                                   int32_t timeout_ms);

typedef struct smoke_subscription_stats {
  int state;                /* SMOKE_STATE_* */
  uint64_t frames_received; /* SubscribeResponses, every stream together */
  uint64_t bytes_received;  /* their serialized size */
  double frames_per_s;      /* over the last 2 s */
  double kbit_per_s;
  uint64_t frames_decoded;        /* published for take_frame */
  uint64_t reconnects;            /* streams after the first that delivered a frame */
  uint64_t server_dropped_frames; /* the server's count for the current stream (slow reader) */
  int last_error;                 /* why the last stream or attempt ended; SMOKE_OK before any */
} smoke_subscription_stats;

SMOKE_CLIENT_API int smoke_subscription_get_stats(const smoke_subscription* subscription,
                                                  smoke_subscription_stats* out);

/* ---- Frame ------------------------------------------------------------------------------ */

typedef struct smoke_frame_info {
  const char* room_id;
  uint64_t sequence;         /* 1 for the subscription's first decoded frame, +1 per frame */
  uint64_t stream_epoch;     /* 0 for the first stream, +1 per reconnect */
  uint64_t tick;             /* simulation step */
  double time_s;             /* simulated time */
  int64_t tick_time_unix_us; /* server wall clock when the step finished */
  int has_grid;
  int has_particles;
} smoke_frame_info;

/* The density grid of a frame: the region of interest at the subscribed level of detail. At
 * lod > 0 a cell averages 2^lod cells of the room per axis, cut at the far walls (the last cell
 * of an axis may reach past the room when its cells are not a multiple of 2^lod). */
typedef struct smoke_grid {
  uint32_t dims[3];       /* cells in `density` per axis (the coded region) */
  double cell_size_m;     /* edge of one of those cells: the room's cell x 2^lod */
  double origin_m[3];     /* the minimum corner of cell (0, 0, 0) */
  uint32_t lod;           /* level of detail */
  uint32_t room_cells[3]; /* the room's full-resolution interior grid */
  double max_abs_error;   /* stated bound on |density error|, particles per cell */
  const float* density;   /* particles per room grid cell, dims[0]*dims[1]*dims[2] */
} smoke_grid;

/* A scalar field over the whole room (proto/smoke/v1/frame.proto EncodedField): cell (i, j, k)
 * is values[i + dims[0] * (j + dims[1] * k)], the MEAN over the room grid cells it covers, its
 * minimum corner at cell_size_m * (i, j, k) from the room's origin. Values are quantised between
 * the stated bounds: within max_abs_error of the truth when it lies inside [min_value,
 * max_value], clamped to the bounds otherwise. The server's bounds: soot 0..0.05 kg/m^3,
 * temperature -20..1180 C. Soot and temperature come in every frame (no keyframes). */
typedef struct smoke_field {
  uint32_t dims[3];       /* cells in `values` per axis */
  double cell_size_m;     /* edge of one of those cells: the room's cell x 2^lod */
  uint32_t lod;           /* level of detail */
  uint32_t room_cells[3]; /* the room's full-resolution interior grid */
  double min_value;       /* stated bounds, the field's unit */
  double max_value;
  double max_abs_error;   /* for true values inside the bounds, the field's unit */
  const float* values;    /* dims[0]*dims[1]*dims[2] values, x fastest */
} smoke_field;

typedef struct smoke_particles {
  size_t count;                /* particles in this batch */
  const float* positions_xyz;  /* 3 * count floats, x y z per particle, metres */
  const float* heat;           /* count floats, [0, 1] (1: just emitted, hot) */
  const float* soot_kg;        /* count floats, or NULL when the batch carries no soot */
  double weight;               /* particles each sent one stands for (alive / count) */
  uint64_t alive;              /* particles alive in the room */
  double max_position_error_m; /* stated quantisation bound per axis */
} smoke_particles;

typedef struct smoke_metrics {
  double layer_height_m; /* smoke layer interface over the whole room */
  int64_t particles_alive;
  int64_t particles_emitted;
  int64_t particles_exited;
  int64_t particles_refused;
  int64_t particles_sent;
  size_t space_count;
  size_t probe_count;
  size_t fire_count;
} smoke_metrics;

typedef struct smoke_space_reading {
  const char* name;
  double layer_height_m;         /* soot interface above the room's floor */
  double layer_height_thermal_m; /* Janssens-Tran on the mean temperature profile */
  double upper_temperature_c;
  double lower_temperature_c;
  double soot_kg;
} smoke_space_reading;

typedef struct smoke_probe_reading {
  const char* name;
  double particles_per_cell;
  double visibility_m;
  double soot_kg_m3;
  size_t value_count; /* further named readings (smoke_frame_get_probe_value) */
} smoke_probe_reading;

typedef struct smoke_fire_reading {
  const char* name;
  int burning;
  double hrr_kw;
  double emission_particles_per_s;
} smoke_fire_reading;

SMOKE_CLIENT_API void smoke_frame_release(smoke_frame* frame);
SMOKE_CLIENT_API int smoke_frame_get_info(const smoke_frame* frame, smoke_frame_info* out);
/* SMOKE_NOT_IN_FRAME when the frame has no grid / particles (channel not subscribed). */
SMOKE_CLIENT_API int smoke_frame_get_grid(const smoke_frame* frame, smoke_grid* out);
SMOKE_CLIENT_API int smoke_frame_get_particles(const smoke_frame* frame, smoke_particles* out);
/* The soot density (kg/m^3) and gas temperature (degrees C) fields; SMOKE_NOT_IN_FRAME without
 * SMOKE_CHANNEL_SOOT / SMOKE_CHANNEL_TEMPERATURE. `values` belongs to the frame. */
SMOKE_CLIENT_API int smoke_frame_get_soot(const smoke_frame* frame, smoke_field* out);
SMOKE_CLIENT_API int smoke_frame_get_temperature(const smoke_frame* frame, smoke_field* out);
/* Metrics are zero with empty lists when the metrics channel was not subscribed. */
SMOKE_CLIENT_API int smoke_frame_get_metrics(const smoke_frame* frame, smoke_metrics* out);
/* The index-th item, 0 <= index < its count in smoke_metrics; OUT_OF_RANGE past it. */
SMOKE_CLIENT_API int smoke_frame_get_space(const smoke_frame* frame, size_t index,
                                           smoke_space_reading* out);
SMOKE_CLIENT_API int smoke_frame_get_probe(const smoke_frame* frame, size_t index,
                                           smoke_probe_reading* out);
SMOKE_CLIENT_API int smoke_frame_get_probe_value(const smoke_frame* frame, size_t probe_index,
                                                 size_t value_index, const char** name,
                                                 double* value);
SMOKE_CLIENT_API int smoke_frame_get_fire(const smoke_frame* frame, size_t index,
                                          smoke_fire_reading* out);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* SMOKE_CLIENT_C_SMOKE_CLIENT_H_ */
