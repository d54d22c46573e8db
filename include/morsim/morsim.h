/*
 * morsim: a headless, embeddable re-implementation of the MORSE robotics
 * simulator's socket middleware.
 *
 * This header is the contract. A world is an opaque handle that owns a
 * physics scene (ODE), its robots and components, and the sockets that speak
 * MORSE's wire protocol: the service port (default 4000), one stream socket
 * per streamed component (from 60000) and, optionally, the time-sync port.
 *
 * Life cycle:
 *
 *     morsim_world *w;
 *     morsim_world_new(&w);                      // configure ...
 *     morsim_robot_add(w, "ATRV", "robot");
 *     morsim_component_add(w, "Pose", "robot.pose");
 *     morsim_component_add_stream(w, "robot.pose", 0);
 *     morsim_world_start(w);                     // physics built, ports bound
 *     morsim_world_run(w);                       // until `simulation quit`
 *     morsim_world_free(w);
 *
 * Three ways to run, on one design (pick one per world):
 *   1. morsim_world_run(): the library runs its own libuv loop;
 *   2. morsim_world_attach() (in <morsim/uv.h>): a guest on the host's loop;
 *   3. morsim_world_step() + morsim_world_poll(): the host steps physics by
 *      hand and services the sockets without blocking.
 *
 * Conventions: 0 is success and a negative value an error (libuv/OS codes
 * pass through unchanged; morsim's own are MORSIM_E*). A detailed message is
 * kept on the world (morsim_world_errmsg). Strings passed in are copied.
 * Nothing here aborts on bad input. A world belongs to the thread that runs
 * it; only morsim_world_stop_async() may be called from another thread.
 */
#ifndef MORSIM_MORSIM_H
#define MORSIM_MORSIM_H

#include <stddef.h>
#include <stdint.h>

#include "morsim/export.h"

#ifdef __cplusplus
extern "C" {
#endif

#define MORSIM_VERSION_MAJOR 0
#define MORSIM_VERSION_MINOR 1
#define MORSIM_VERSION_PATCH 0
#define MORSIM_VERSION_HEX \
  ((MORSIM_VERSION_MAJOR << 16) | (MORSIM_VERSION_MINOR << 8) | MORSIM_VERSION_PATCH)

/* The version the library was built as (MORSIM_VERSION_HEX of its build);
 * compare it with the header's to detect a mismatched library. */
MORSIM_EXTERN unsigned morsim_version(void);
/* "MAJOR.MINOR.PATCH". Static storage. */
MORSIM_EXTERN const char *morsim_version_string(void);

/* ---------------------------------------------------------------- errors */

/* morsim's own error codes, far from the errno range that libuv uses. */
#define MORSIM_ERRNO_MAP(XX)                                              \
  XX(EINVAL, -40001, "invalid argument")                                  \
  XX(ENOMEM, -40002, "out of memory")                                     \
  XX(ENOENT, -40003, "no such robot, component or object")                \
  XX(EEXIST, -40004, "name already in use")                               \
  XX(ETYPE, -40005, "unknown component type")                             \
  XX(ENAME, -40006, "invalid name")                                       \
  XX(ESTATE, -40007, "not allowed in the world's current state")          \
  XX(EPORT, -40008, "no free port in the allowed range")                  \
  XX(EPARSE, -40009, "malformed input")                                   \
  XX(ERANGE, -40010, "value out of range")                                \
  XX(ENOPROP, -40011, "no such property")                                 \
  XX(ELIMIT, -40012, "limit reached")                                     \
  XX(ESHORT, -40013, "output buffer too small")

typedef enum {
#define MORSIM_ERR_ENUM_(name, code, text) MORSIM_##name = (code),
  MORSIM_ERRNO_MAP(MORSIM_ERR_ENUM_)
#undef MORSIM_ERR_ENUM_
  MORSIM_ERR_MAX_ = -40000
} morsim_error;

/* A short description of `err` (morsim's codes and libuv/OS codes alike).
 * Never NULL; static storage. */
MORSIM_EXTERN const char *morsim_strerror(int err);
/* The symbolic name, e.g. "MORSIM_ENOENT" or "EADDRINUSE". Never NULL. */
MORSIM_EXTERN const char *morsim_err_name(int err);

/* ------------------------------------------------------------------ types */

typedef struct morsim_world morsim_world;

/* World-frame pose: position in metres, Euler angles in radians, MORSE's
 * convention (roll about X, pitch about Y, yaw about Z, R = Rz*Ry*Rx). */
typedef struct morsim_pose {
  double x, y, z;
  double roll, pitch, yaw;
} morsim_pose;

/* How simulated time relates to wall-clock time (MORSE reference §3.4).
 * Every tick advances simulated time by exactly 1/tick_rate; the strategy
 * only decides how ticks are paced. When a world cannot keep its pace it
 * runs as fast as it can, still serving every socket between ticks, and
 * logs one warning when the real-time factor drops below 0.9 of the time
 * scale and one when it recovers (`time statistics` reports it). */
typedef enum {
  /* Ticks paced to wall time times the time scale; after a stall, up to
   * 0.5 s of missed ticks are caught up, the rest dropped. MORSE's "Best
   * Effort", the default. */
  MORSIM_TIME_REALTIME = 0,
  /* MORSE's "Fixed Simulation Step" ("fast mode"): each tick advances
   * exactly 1/tick_rate, paced to wall time times the time scale as MORSE
   * was (Blender capped its frame rate), never catching up in bursts. */
  MORSIM_TIME_FAST = 1,
  /* Fixed steps as fast as the CPU allows, with no pacing: an explicit
   * choice for batch runs and benchmarks (not a MORSE mode; `time mode`
   * answers "Fixed Simulation Step"). */
  MORSIM_TIME_UNTHROTTLED = 2
} morsim_time_strategy;

typedef enum {
  MORSIM_LOG_ERROR = 0,
  MORSIM_LOG_WARNING = 1,
  MORSIM_LOG_INFO = 2,
  MORSIM_LOG_DEBUG = 3
} morsim_log_level;

/* Receives every log line at or above the world's level. `msg` is valid only
 * during the call and has no trailing newline. */
typedef void (*morsim_log_fn)(void *userdata, int level, const char *msg);

/* ------------------------------------------------------------------ world */

/* Creates a world with MORSE's defaults: 60 Hz, real-time pacing, bind
 * 127.0.0.1, service port 4000, environment "empty", time-sync off.
 * On success *out owns a new world (free it with morsim_world_free). */
MORSIM_EXTERN int morsim_world_new(morsim_world **out);

/* Frees the world, closes every socket it owns, and releases its memory.
 * NULL is a harmless no-op. For an attached world, call morsim_world_detach
 * first and let the host loop run until its close callbacks have fired. */
MORSIM_EXTERN void morsim_world_free(morsim_world *w);

/* What went wrong in the last call on `w`, naming the problem (e.g. "port
 * 4000-4010 busy", "no robot or component named 'robto'"). Every function
 * here and in <morsim/uv.h> that takes a world and returns a status sets it
 * when it fails and leaves it empty ("") when it succeeds, so it is valid
 * after a failing call and cleared by every successful one, until the next
 * such call on `w`. The exceptions: morsim_world_stop_async (it may run on
 * another thread, so it never touches the message) and the calls with no
 * world to hold one (a NULL world gives MORSIM_EINVAL; morsim_world_new
 * fails only with MORSIM_EINVAL or MORSIM_ENOMEM). The getters that cannot
 * fail (morsim_world_time, morsim_world_tick_count,
 * morsim_world_quit_requested) leave it as it is. Never NULL; "no world"
 * for a NULL world. */
MORSIM_EXTERN const char *morsim_world_errmsg(const morsim_world *w);

/* Configuration; allowed before morsim_world_start() unless noted. */

/* Ticks per simulated second, [0.1, 10000]. Default 60. */
MORSIM_EXTERN int morsim_world_set_tick_rate(morsim_world *w, double hz);
/* A morsim_time_strategy. Allowed at any time. */
MORSIM_EXTERN int morsim_world_set_time_strategy(morsim_world *w, int strategy);
/* Simulated seconds per real second when pacing to real time, [0.001, 1000].
 * Allowed at any time (the `time set_time_scale` service calls it). */
MORSIM_EXTERN int morsim_world_set_time_scale(morsim_world *w, double scale);
/* The address every port binds to. Default "127.0.0.1"; any other address
 * is logged as a warning, since the protocol has no authentication. */
MORSIM_EXTERN int morsim_world_set_bind_address(morsim_world *w, const char *address);
/* The first service port tried; if busy, up to ten more are tried.
 * Default 4000. 0 asks the OS for any free port. */
MORSIM_EXTERN int morsim_world_set_service_port(morsim_world *w, int port);
/* MORSE's configure_stream_manager('socket', time_sync=..., sync_port=...).
 * Off by default; the default port is 6000 (pass 0 to keep it). */
MORSIM_EXTERN int morsim_world_set_time_sync(morsim_world *w, int enabled, int port);
/* The live view: a Foxglove WebSocket server (subprotocol
 * foxglove.websocket.v1, doc/view.md) on the world's loop and bind address,
 * for Foxglove and Lichtblick. Off by default (port -1); 8765 is Foxglove's
 * usual port, 0 asks the OS for any free port. MORSIM_ESTATE when the
 * library was built without it (MORSIM_VIEW off). Before start. */
MORSIM_EXTERN int morsim_world_set_view_port(morsim_world *w, int port);
/* Non-zero: `time now` starts at 0.0; zero (the default): at the Unix time
 * of morsim_world_start(), as in MORSE. */
MORSIM_EXTERN int morsim_world_set_relative_time(morsim_world *w, int relative);
/* The environment (MORSE's Environment(name)), reported by `simulation
 * details`. "empty" is the infinite ground plane at z = 0; "indoors-1/boxes"
 * adds MORSE's three boxes and two walls (as passive objects, at start).
 * MORSE's other environments (and a name ending in .blend) are accepted
 * with a warning and get the empty ground; a name MORSE never shipped is
 * MORSIM_ENOENT. */
MORSIM_EXTERN int morsim_world_set_environment(morsim_world *w, const char *name);
/* The data of an environment morsim has geometry for ("empty",
 * "indoors-1/boxes"): a scene fragment (doc/scene-format.md, with only
 * `objects` and `zones`) as JSON text with static storage. NULL for any
 * other name. */
MORSIM_EXTERN const char *morsim_environment_json(const char *name);
/* Gravity along -z in m/s^2. Default 9.81. */
MORSIM_EXTERN int morsim_world_set_gravity(morsim_world *w, double g);
/* Seeds everything random in the simulation: the physics solver's
 * constraint order and every component's noise (modifiers included), each
 * component's from this seed and its own name. The same scene, seed and
 * inputs give bit-identical results. Default 0. */
MORSIM_EXTERN int morsim_world_set_seed(morsim_world *w, uint64_t seed);
/* The kinematic ground mode (not MORSE's; doc/scene-format.md): a
 * kinematic robot has no rigid-body solve, its commanded velocities are
 * integrated on the ground plane, it collides as a disc with other
 * kinematic robots and with its shape against static geometry, and every
 * sensor and actuator works on it. For the whole world: every robot whose
 * GroundRobot is set (morsim-server --kinematic); for one robot
 * (MORSIM_ENOENT: no such robot; MORSIM_EINVAL: a robot without a body).
 * Default off; before start. */
MORSIM_EXTERN int morsim_world_set_kinematic(morsim_world *w, int enabled);
MORSIM_EXTERN int morsim_robot_set_kinematic(morsim_world *w, const char *name, int enabled);

/* ------------------------------------------------------------- cluster
 * One scene over several processes and machines (doc/cluster.md), on
 * Cyclone DDS. Every node loads the same scene, steps the robots it owns
 * (with their components) and keeps the other nodes' robots as kinematic
 * ghosts that its sensors see. Any node answers for the whole scene:
 * requests and streams of another node's components are forwarded. A world
 * without a node name is not in a cluster (the default), and a cluster
 * scene then runs whole in one process. All of these: before start. */

/* How cluster time advances. Lockstep: a node runs tick t only once every
 * live node has finished tick t - 1. Free: each node runs at its own pace
 * but waits while it is `skew` ticks ahead of the slowest live node. */
typedef enum morsim_cluster_time { MORSIM_CLUSTER_LOCKSTEP = 0, MORSIM_CLUSTER_FREE = 1 } morsim_cluster_time;
#define MORSIM_CLUSTER_DEFAULT_SKEW 5
/* How long a node may stay silent before the others declare it gone (DDS
 * liveliness lease). */
#define MORSIM_CLUSTER_DEFAULT_LEASE 1.0

/* This process is node `node` (1 to 31 bytes of [A-Za-z0-9_-]; NULL or ""
 * leaves the cluster). MORSIM_EINVAL for a bad name. */
MORSIM_EXTERN int morsim_world_set_cluster_node(morsim_world *w, const char *node);
/* The DDS domain (0 to 232, default 0): clusters on one network stay
 * apart by domain. */
MORSIM_EXTERN int morsim_world_set_cluster_domain(morsim_world *w, int domain);
/* The network interfaces DDS uses: a comma-separated list of interface
 * names or addresses, as Cyclone DDS's General/Interfaces takes them; NULL
 * or "": Cyclone's own choice (its CYCLONEDDS_URI configuration applies
 * either way). Cyclone configures a DDS domain once per process: several
 * worlds of one process on the same domain share the first one's
 * configuration. */
MORSIM_EXTERN int morsim_world_set_cluster_interfaces(morsim_world *w, const char *interfaces);
/* The time mode (morsim_cluster_time) and, for MORSIM_CLUSTER_FREE, the
 * skew in ticks (1 to 100000). Default lockstep. */
MORSIM_EXTERN int morsim_world_set_cluster_time(morsim_world *w, int mode, int skew);
/* The liveliness lease in seconds (0.1 to 60, default 1). */
MORSIM_EXTERN int morsim_world_set_cluster_lease(morsim_world *w, double seconds);
/* The cluster's nodes ("a,b,c": names as above, no duplicates, at most
 * 64) and the rule that gives robots without an explicit node their owner:
 * "hash" (a hash of the robot's name picks the node) or "grid" (the start
 * pose's x picks a stripe `cell` metres wide; stripes go to the nodes in
 * turn). NULL rule: every robot needs an explicit node. */
MORSIM_EXTERN int morsim_world_set_cluster_rule(morsim_world *w, const char *nodes, const char *rule,
                                                double cell);
/* Robot `name` belongs to node `node` (MORSIM_ENOENT: no such robot). */
MORSIM_EXTERN int morsim_robot_set_node(morsim_world *w, const char *name, const char *node);
/* The node that owns robot `name` once the world has started ("" when the
 * world is not in a cluster), or NULL with the message set. */
MORSIM_EXTERN const char *morsim_robot_node(morsim_world *w, const char *name);
/* The most connections the world accepts across all its ports at once
 * (further ones are refused with a log line). Default 4096. */
MORSIM_EXTERN int morsim_world_set_max_connections(morsim_world *w, int max);

/* The most bytes a world holds for all its connections together: queued
 * output (answers, sync acknowledgements, stream lines waiting for a
 * reader, the sender thread's included) and partial input (an unfinished
 * request or stream line). Beyond it the biggest holders are dropped, with
 * a FAILED line where the protocol has one and a log line always.
 * Default MORSIM_DEFAULT_MEMORY_BUDGET; at least 1 MiB. Before start. */
#define MORSIM_DEFAULT_MEMORY_BUDGET ((size_t)256 << 20)
MORSIM_EXTERN int morsim_world_set_memory_budget(morsim_world *w, size_t bytes);
/* Log level (morsim_log_level) and sink. The default sink writes
 * "[morsim][LEVEL] message" lines to stderr. fn == NULL restores it. */
MORSIM_EXTERN int morsim_world_set_log_level(morsim_world *w, int level);
MORSIM_EXTERN int morsim_world_set_log_callback(morsim_world *w, morsim_log_fn fn,
                                                void *userdata);
/* Progress for a host that shows it (morsim-server's status line while it
 * records): `fn` is called on the world's thread, between ticks, about
 * every `interval` seconds of wall time (at least 0.01) while the world is
 * driven (run or attach), with the simulated seconds and ticks run so far,
 * the real-time factor of the last window (0 until one closed) and the
 * number of messages recorded (0 when not recording). fn == NULL: none.
 * Before start. */
typedef void (*morsim_progress_fn)(void *userdata, double sim_time, uint64_t ticks,
                                   double real_time_factor, uint64_t recorded);
MORSIM_EXTERN int morsim_world_set_progress_callback(morsim_world *w, double interval,
                                                     morsim_progress_fn fn, void *userdata);

/* -------------------------------------------------------- robots, comps */

/* Adds a robot of a registered robot type (e.g. "ATRV") named `name`
 * (no dots, unique). It starts at the type's rest pose (for ATRV z = 0.10). */
MORSIM_EXTERN int morsim_robot_add(morsim_world *w, const char *type, const char *name);

/* Adds a sensor or actuator of a registered type (e.g. "Pose", "MotionVW")
 * under its robot. `name` is the fully qualified name, "<robot>.<child>"
 * (for example "robot.pose"); the robot is the first segment and must exist. */
MORSIM_EXTERN int morsim_component_add(morsim_world *w, const char *type, const char *name);

/* Sets the pose of a robot (world frame) or of a component (relative to its
 * robot), as the builder's translate()/rotate() end up, or the start pose of
 * a passive object or zone (world frame). Before start. */
MORSIM_EXTERN int morsim_object_set_pose(morsim_world *w, const char *name,
                                         const morsim_pose *pose);

/* Sets a property the object's type declares (a MORSE builder
 * `properties(**kw)` entry, by its Blender name, e.g. "ControlType") from
 * JSON text (`1.5`, `true`, `"Position"`). Every robot has "NoGravity"
 * and "GroundRobot" (MORSE's Robot properties), "mass" (1e-3 to 1e6 kg)
 * and "friction" (0 to 1000; the builder's set_mass()/set_friction()).
 * An unknown name gives MORSIM_ENOPROP, a value of the wrong type
 * MORSIM_EINVAL, a number out of range MORSIM_ERANGE. Before start. */
MORSIM_EXTERN int morsim_object_set_property(morsim_world *w, const char *name,
                                             const char *prop, const char *json_value);
/* MORSE's builder `properties(**kw)` as it is: a name the type declares is
 * set as morsim_object_set_property sets it; any other name is kept as a
 * free game property (any JSON value: `Obstacle`, `Catch_me`, `Label`...),
 * which sensors filter on and morsim_object_get_game_property reads back.
 * MORSE's get_properties does not list free properties, and neither does
 * morsim's. Before start. */
MORSIM_EXTERN int morsim_object_set_game_property(morsim_world *w, const char *name,
                                                  const char *prop, const char *json_value);
/* Writes free game property `prop` of object `name` as JSON text (as
 * json.dumps writes it) and a NUL into `buf`; returns its length (without
 * the NUL). (NULL, 0) returns the length only; a buffer too small gives
 * MORSIM_ESHORT, no such free property MORSIM_ENOPROP. */
MORSIM_EXTERN int morsim_object_get_game_property(morsim_world *w, const char *name,
                                                  const char *prop, char *buf, size_t len);

/* The component's frequency in Hz (sensors and actuators; default 60 or the
 * type's own). Before start. */
MORSIM_EXTERN int morsim_component_set_frequency(morsim_world *w, const char *name, double hz);
/* The abstraction level (e.g. "integrated"); unknown levels are an error. */
MORSIM_EXTERN int morsim_component_set_level(morsim_world *w, const char *name,
                                             const char *level);
/* Gives the component a socket stream. `port_hint` 0 assigns the next free
 * port from 60000 in sorted-name order; a hint is used if free, otherwise
 * the next free port above it (logged). Before start. */
MORSIM_EXTERN int morsim_component_add_stream(morsim_world *w, const char *name, int port_hint);
/* Exposes the component's services on the service port (MORSE's
 * add_service('socket')). Robots take it too. Before start. */
MORSIM_EXTERN int morsim_component_add_service(morsim_world *w, const char *name);
/* Appends a modifier to the component's chain (MORSE's builder
 * `alter(modifier, **kwargs)`): `modifier` by MORSE's builder name (e.g.
 * "Noise"), `json_params` a JSON object of its parameters
 * (`{"pos_std": 0.1}`) or NULL for the defaults. A sensor's modifiers
 * change its record after each tick, before it is streamed or read; an
 * actuator's change what a stream line brought, before it acts. They run
 * in the order they were added; noise comes from the component's own
 * generator (morsim_world_set_seed). An unknown modifier, or one that
 * does not apply to the component's type, gives MORSIM_EINVAL; an
 * unknown parameter MORSIM_ENOPROP, a value of the wrong type
 * MORSIM_EINVAL, a number out of range MORSIM_ERANGE (the message names
 * it). Before start. */
MORSIM_EXTERN int morsim_component_add_modifier(morsim_world *w, const char *name,
                                                const char *modifier, const char *json_params);

/* Loads a whole scene from JSON text (the format `morsim.builder` writes and
 * doc/scene-format.md describes) into a world that has not started. Unknown
 * keys are errors. All or nothing: on error the world is left as it was,
 * and the message names the offending object and key. */
MORSIM_EXTERN int morsim_world_load_scene(morsim_world *w, const char *json, size_t len);

/* ----------------------------------------------------------------- run */

/* Builds the physics scene and binds every port (service, streams, sync).
 * After this the configuration is frozen. Fails with MORSIM_EPORT (and a
 * message naming the ports) when no port in the allowed range is free. */
MORSIM_EXTERN int morsim_world_start(morsim_world *w);

/* Runs the world on its own loop until `simulation quit`, morsim_world_stop
 * or morsim_world_stop_async. Starts the world first if needed. Returns 0
 * after a normal quit. */
MORSIM_EXTERN int morsim_world_run(morsim_world *w);

/* Advances the simulation by exactly `n` ticks with no socket I/O (the
 * host drives time). Stream data and async completions produced meanwhile
 * are queued and go out on the next poll. MORSIM_ESTATE for a cluster node
 * (morsim_world_set_cluster_node): its time is the cluster's. */
MORSIM_EXTERN int morsim_world_step(morsim_world *w, int n);

/* Services every socket without blocking and without ticking (the host
 * drives time with morsim_world_step): sends what the steps queued, accepts,
 * reads and answers. Returns 0, or a negative error (MORSIM_ESTATE when the
 * world runs on a loop of its own or a host's). */
MORSIM_EXTERN int morsim_world_poll(morsim_world *w);

/* Asks a running world to stop at the end of the current loop iteration.
 * Loop thread only. */
MORSIM_EXTERN int morsim_world_stop(morsim_world *w);
/* The same, safe from any thread and from signal handlers' helper threads.
 * It neither sets nor clears morsim_world_errmsg. */
MORSIM_EXTERN int morsim_world_stop_async(morsim_world *w);

/* Non-zero once a client asked `simulation quit` (or terminate). */
MORSIM_EXTERN int morsim_world_quit_requested(const morsim_world *w);

/* --------------------------------------------------------------- queries */

/* Simulated seconds since start (relative, whatever `time now` reports). */
MORSIM_EXTERN double morsim_world_time(const morsim_world *w);
/* Ticks run since start. */
MORSIM_EXTERN uint64_t morsim_world_tick_count(const morsim_world *w);
/* The bound service port, or a negative error before start. */
MORSIM_EXTERN int morsim_world_service_port(const morsim_world *w);
/* The bound sync port, or a negative error if time-sync is off. */
MORSIM_EXTERN int morsim_world_sync_port(const morsim_world *w);
/* The bound live-view port, or a negative error if the view is off. */
MORSIM_EXTERN int morsim_world_view_port(const morsim_world *w);
/* The bound stream port of a component, or a negative error. */
MORSIM_EXTERN int morsim_world_stream_port(const morsim_world *w, const char *name);

/* The world pose of a robot, a component, a passive object or a zone
 * (scene files' `objects` and `zones`, and the environment's). */
MORSIM_EXTERN int morsim_object_get_pose(morsim_world *w, const char *name, morsim_pose *out);

/* Handles one service request line in process, exactly as if it had come
 * from a socket client, and writes the answer line (with its '\n') to
 * `buf`. Only synchronous services answer here; an async request is
 * refused with a FAILED answer, and so is, on a cluster node, a request
 * for another node's component (its answer cannot be waited for here).
 * Returns the answer's length (the answer is
 * NUL-terminated), or MORSIM_ESHORT if it did not fit in `len` bytes (the
 * request has run all the same). */
MORSIM_EXTERN int morsim_world_request(morsim_world *w, const char *line, size_t line_len,
                                       char *buf, size_t len);

/* The component's current record (`get_local_data`) as one JSON line in
 * MORSE's encoding, without the newline. Returns its length or an error. */
MORSIM_EXTERN int morsim_component_get_data(morsim_world *w, const char *name, char *buf,
                                            size_t len);

/* ------------------------------------------------------------ recording */

/* Records the run to an MCAP file (doc/recording.md): every stream line in
 * both directions, every service request and answer and the log lines, as
 * JSON messages stamped with simulated time (log time) and the tick number
 * (sequence), on channels with JSON Schemas from the type descriptions;
 * the scenes given to morsim_world_load_scene as attachments and the seed,
 * start time and configuration as the "morsim" metadata record. The file is
 * created at morsim_world_start (which fails if it cannot be) and finished
 * by morsim_world_free; chunks are written as the run goes (at least twice
 * a second), so a file cut short is readable up to its last chunk.
 * `compression` is "zstd" (NULL: the default), "lz4" or "none"; path NULL
 * or "" cancels. Before start. */
MORSIM_EXTERN int morsim_world_record(morsim_world *w, const char *path,
                                      const char *compression);
/* The Unix time (seconds) simulated time starts from when relative time is
 * off, instead of the wall clock at morsim_world_start: a re-simulation
 * gives the recorded timestamps. Before start. */
MORSIM_EXTERN int morsim_world_set_start_time(morsim_world *w, double unix_seconds);
/* Inputs without sockets, for hand-stepped worlds (a re-simulation feeds a
 * recording's inputs at their ticks): a stream line for actuator `name`,
 * exactly as if a stream writer had sent it (the newest line before a tick
 * wins), and a service request line as if service connection `conn` had
 * sent it, asynchronous services included. Answers have no socket to go to:
 * they go into the recording only. Both are recorded as inputs. After
 * start. `name` may also be a fleet's command stream ("swarm.motion",
 * doc/fleet-streams.md): each member's record goes to its actuator as a
 * line of its own stream (MORSIM_EPARSE when the line is not a JSON
 * object; unknown names are logged and skipped). */
MORSIM_EXTERN int morsim_world_feed_stream(morsim_world *w, const char *name, const char *line,
                                           size_t len);
MORSIM_EXTERN int morsim_world_feed_request(morsim_world *w, uint64_t conn, const char *line,
                                            size_t len);

/* ------------------------------------------------------------ catalogue */

typedef enum {
  MORSIM_KIND_ROBOT = 0,
  MORSIM_KIND_SENSOR = 1,
  MORSIM_KIND_ACTUATOR = 2
} morsim_kind;

/* The registered component types: count, then name and kind by index
 * (names have static storage; NULL / negative past the end). */
MORSIM_EXTERN int morsim_type_count(void);
MORSIM_EXTERN const char *morsim_type_name(int index);
MORSIM_EXTERN int morsim_type_kind(int index);

/* The catalogue: every registered type described as one JSON document,
 * written from the tables the library runs on. Static storage, built at
 * the first call (thread-safe); NULL only when out of memory.
 *
 *     {"version": "0.1.0", "types": [<type>, ...], "modifiers": [<modifier>, ...]}
 *
 * both in registry index order.
 *
 * <type> is the object morsim_type_describe() writes:
 *
 *     "name"          the builder's class name ("MotionVW", "Sick")
 *     "kind"          "robot", "sensor" or "actuator"
 *     "frequency"     default Hz (sensors and actuators only)
 *     "levels"        abstraction levels, [] when the type has none;
 *     "default_level" the first of them, or null
 *     "morse_class"   the class MORSE instantiates, which `details` reports
 *                     ("LaserScanner" for a Sick; usually "name")
 *     "level_classes" {level: class} where a level instantiates another
 *                     class ({"integrated": "IntegratedOdometry", ...}), {}
 *     "fields"        the record (get_local_data) in MORSE's order, sensors
 *                     starting with "timestamp"; each {"name", "type",
 *                     "default", "doc", "unit", "level", "levels"}: "unit"
 *                     is a number's SI unit ("m", "rad", "m/s", "s"...) or
 *                     null (properties and modifier parameters have it
 *                     too), and "type" is
 *                     the Python type name get_properties uses ("float",
 *                     "int", "bool", "string", "list", "dict"), "levels" the
 *                     levels the field belongs to ([] for all) and "level"
 *                     them joined by ", " (null for all). Lists and maps
 *                     add "items" ("float", "vec3" or "record": what they
 *                     hold) and "max_items"; lists of records add "record",
 *                     the fields of one element (as fields are described)
 *     "properties"    MORSE's properties (Blender names; a robot's start with
 *                     every robot's NoGravity and GroundRobot), each {"name",
 *                     "type", "default", "doc", "attribute"}: "attribute" is
 *                     MORSE's Python attribute name. A robot's "mass" and
 *                     "friction" (builder-only) are in its "robot" entry
 *     "services"      the type's own services (not those every component
 *                     has), each {"name", "async", "policy", "params"}:
 *                     "policy" is null for synchronous services, else "none",
 *                     "interruptible" or "noninterruptible"; each parameter
 *                     {"name", "type", "required", "default"}, "type" one of
 *                     "float", "int", "string", "bool", "vec3", "any"
 *     "modifiers"     the names alter() accepts on the type, each once
 *     "robot"         robots only: the body, {"mass" (kg), "friction",
 *                     "mass_range", "friction_range" ([min, max]: what the
 *                     "mass" and "friction" properties accept),
 *                     "size" ([x, y, z] m), "rest_height" (m: the origin's
 *                     height at rest on the ground), "ground_robot",
 *                     "no_gravity"}
 *
 * Fields and properties may also carry "range" ([min, max], both included:
 * other numbers, or each number of a list or map, are refused with
 * MORSIM_ERANGE) and, for strings,
 * "max_length" (bytes).
 *
 * <modifier> is {"name" (as alter() spells it), "morse_class" (MORSE's
 * implementation), "doc", "types" (the type names it applies to), "params"
 * (each like a property: "name", "type", "default", "doc", "attribute",
 * maybe "range")}. Several modifiers may share a name, one per set of
 * types, as MORSE's do.
 *
 * Keys may be added in later versions; none is removed. */
MORSIM_EXTERN const char *morsim_types_json(void);

/* Writes the description of type `index` (one <type> object above,
 * NUL-terminated) to `buf`. Returns its length, MORSIM_ESHORT if it does
 * not fit in `len` bytes, MORSIM_EINVAL past the end. `buf` NULL with
 * `len` 0 only returns the length. */
MORSIM_EXTERN int morsim_type_describe(int index, char *buf, size_t len);

#ifdef __cplusplus
}
#endif

#endif /* MORSIM_MORSIM_H */
