/* beckon plugin ABI: the only thing that crosses a plugin library's boundary.
 *
 * Plain C so a plugin may be built with any compiler or standard library. A library exports one
 * function, beckon_plugin_library(), returning a static descriptor. The host checks the magic
 * value, the descriptor size and the ABI version before it reads anything else:
 *   - major must equal the host's (layouts changed),
 *   - minor must not be newer than the host's (the plugin may rely on host functions that this
 *     host lacks).
 * Nothing here may be removed or reordered within one major version; new fields are appended and
 * bump the minor version. All strings are UTF-8 and owned by the side that returns them.
 */
#ifndef BECKON_PLUGIN_ABI_H
#define BECKON_PLUGIN_ABI_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define BECKON_ABI_MAGIC 0x4E4B4342u /* "BCKN" in little-endian bytes */
#define BECKON_ABI_MAJOR 1u
#define BECKON_ABI_MINOR 1u /* 1: beckon_host_api.qos_for_topic */
#define BECKON_ENTRY_SYMBOL "beckon_plugin_library"

#if defined(_WIN32)
#define BECKON_EXPORT __declspec(dllexport)
#else
#define BECKON_EXPORT __attribute__((visibility("default")))
#endif

typedef enum beckon_kind {
  BECKON_KIND_SENSOR = 0,
  BECKON_KIND_RECOGNIZER = 1,
  BECKON_KIND_FUSION = 2,
  BECKON_KIND_BACKEND = 3,
  BECKON_KIND_OUTPUT = 4
} beckon_kind;

typedef enum beckon_param_type {
  BECKON_PARAM_BOOL = 0,
  BECKON_PARAM_INT = 1,
  BECKON_PARAM_DOUBLE = 2,
  BECKON_PARAM_STRING = 3,
  BECKON_PARAM_PATH = 4,
  BECKON_PARAM_LIST = 5,
  BECKON_PARAM_MAP = 6
} beckon_param_type;

typedef enum beckon_direction { BECKON_READS = 0, BECKON_WRITES = 1 } beckon_direction;

/* Default QoS by the class of data a topic carries (overridable per topic in the config):
 * command: reliable, volatile, keep last 10, with a lifespan so stale commands are dropped;
 * sensor:  best effort, volatile, keep last 5 (the ROS 2 sensor-data profile);
 * state:   reliable, transient-local (latched), keep last 1. */
typedef enum beckon_qos_class {
  BECKON_QOS_COMMAND = 0,
  BECKON_QOS_SENSOR = 1,
  BECKON_QOS_STATE = 2
} beckon_qos_class;

typedef struct beckon_param_desc {
  const char* name;
  beckon_param_type type;
  const char* default_json; /* JSON text of the default; NULL when there is none */
  double min;               /* inclusive range for int/double; NaN when unbounded */
  double max;
  const char* const* allowed; /* NULL-terminated allowed string values, or NULL */
  const char* unit;           /* "m/s", "s", ... or "" */
  int required;               /* nonzero: the config must set it (then default_json is NULL) */
  const char* description;
  const char* example_json; /* a valid value for required parameters (used by `beckon check`) */
} beckon_param_desc;

typedef struct beckon_topic_desc {
  const char* port;          /* name the plugin uses; the config's remap keys */
  const char* type_name;     /* DDS type name, e.g. "geometry_msgs::msg::dds_::Twist_" */
  beckon_direction direction;
  beckon_qos_class qos;
  const char* default_topic; /* DDS topic name unless remapped, e.g. "rt/cmd_vel" */
  const char* description;
} beckon_topic_desc;

/* Callback results. */
#define BECKON_OK 0
#define BECKON_FAILURE 1 /* a transition refused; the instance stays where it was */
#define BECKON_ERROR 2   /* an exception or fault; the host runs error processing */

/* A callback the host runs on the instance's executor. Reader callbacks return the number of
 * samples they handled (>= 0) or -1 on error; others return BECKON_OK or -1. On -1 the callback
 * writes a message into err (at most errlen bytes, NUL-terminated). */
typedef int (*beckon_callback)(void* user, char* err, size_t errlen);

typedef enum beckon_log_level {
  BECKON_LOG_DEBUG = 0,
  BECKON_LOG_INFO = 1,
  BECKON_LOG_WARN = 2,
  BECKON_LOG_ERROR = 3
} beckon_log_level;

/* What the host offers one plugin instance. Valid from create() until destroy() returns. */
typedef struct beckon_host_api {
  uint32_t size; /* sizeof(beckon_host_api) as the host knows it */
  void* ctx;     /* pass back to every function below */
  int32_t participant; /* dds_entity_t of the deployment's participant */
  const char* instance_name;

  /* Validated parameter value as JSON text (default applied); NULL for an undeclared name. */
  const char* (*param)(void* ctx, const char* name);
  /* DDS topic name for a declared port after remapping; NULL for an undeclared port. */
  const char* (*topic_name)(void* ctx, const char* port);
  /* QoS for a declared port (a dds_qos_t* owned by the host); NULL for an undeclared port. */
  const void* (*topic_qos)(void* ctx, const char* port);
  /* The port's QoS class (beckon_qos_class), or -1 for an undeclared port. */
  int (*topic_class)(void* ctx, const char* port);
  /* Host clock in nanoseconds (wall clock, or the replay clock under `clock: replay`). */
  int64_t (*now_ns)(void* ctx);
  void (*log)(void* ctx, beckon_log_level level, const char* message);
  /* Timers on the host clock; the callback runs on this instance's executor. Returns an id > 0. */
  uint64_t (*add_timer)(void* ctx, int64_t period_ns, int one_shot, beckon_callback cb, void* user);
  void (*cancel_timer)(void* ctx, uint64_t timer_id);
  /* Tell the host a DDS reader exists; the host calls cb on this instance's executor whenever the
   * instance is active and the reader may have data. */
  int (*add_reader)(void* ctx, int32_t reader, beckon_callback cb, void* user);
  /* Forget a reader before deleting it; its callback is not called afterwards. */
  void (*remove_reader)(void* ctx, int32_t reader);
  /* Run cb on this instance's executor soon. The only function that is safe from other threads. */
  void (*post)(void* ctx, beckon_callback cb, void* user);
  /* Count a sample dropped at the receiving side (non-finite number, ...) and say why. */
  void (*reject_sample)(void* ctx, const char* port, const char* why);
  /* This instance's input is exhausted (a file source reached its end). The host shuts the
   * deployment down `linger` s after every sensor has said so, or after any other kind of
   * instance has (an "exit" command). */
  void (*input_finished)(void* ctx);

  /* Since minor 1. QoS for a topic no port declares (a recording played back onto its topics),
   * made as for a port of qos_class: the class's defaults with the config's overrides for that
   * topic, for a writer; latched (nonzero) makes it transient-local. A dds_qos_t* the host owns
   * until destroy(). */
  const void* (*qos_for_topic)(void* ctx, const char* topic, int qos_class, int latched);
} beckon_host_api;

typedef enum beckon_transition {
  BECKON_TRANSITION_CONFIGURE = 0,
  BECKON_TRANSITION_ACTIVATE = 1,
  BECKON_TRANSITION_DEACTIVATE = 2,
  BECKON_TRANSITION_CLEANUP = 3,
  BECKON_TRANSITION_SHUTDOWN = 4,
  BECKON_TRANSITION_ERROR = 5 /* error processing: BECKON_OK recovers to unconfigured */
} beckon_transition;

typedef struct beckon_type_desc {
  const char* name; /* "area.name", e.g. "backend.turtlebot" */
  beckon_kind kind;
  const char* version; /* semantic version "MAJOR.MINOR.PATCH" */
  const char* description;
  const char* license; /* SPDX identifier */
  const beckon_param_desc* params;
  uint32_t n_params;
  const beckon_topic_desc* topics;
  uint32_t n_topics;
  /* Make an instance; NULL on failure with a message in err. The host api outlives it. */
  void* (*create)(const beckon_host_api* host, char* err, size_t errlen);
  void (*destroy)(void* instance);
  /* Run a lifecycle transition's callback; returns BECKON_OK, BECKON_FAILURE or BECKON_ERROR. */
  int (*transition)(void* instance, beckon_transition transition, char* err, size_t errlen);
} beckon_type_desc;

typedef struct beckon_library_desc {
  uint32_t magic; /* BECKON_ABI_MAGIC */
  uint32_t size;  /* sizeof(beckon_library_desc) as the plugin knows it */
  uint16_t abi_major;
  uint16_t abi_minor;
  uint32_t n_types;
  const beckon_type_desc* types;
  const char* sdk_version; /* the SDK the library was built with, for `beckon plugins` */
  void* reserved[4];       /* zero; room for later minor versions */
} beckon_library_desc;

typedef const beckon_library_desc* (*beckon_entry_fn)(void);

#ifdef __cplusplus
}
#endif

#endif /* BECKON_PLUGIN_ABI_H */
