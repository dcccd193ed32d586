/* ros2_peer: a stand-in for a ROS 2 differential-drive robot, written against the Cyclone DDS
 * C API and the ROS 2 wire types alone (ros2_types.idl), sharing nothing with beckon. It does
 * what a TurtleBot's driver does on the bus:
 *   - reads velocity commands on rt/cmd_vel (geometry_msgs/Twist, or TwistStamped with --stamped)
 *     with ROS 2's default QoS (reliable, volatile, keep last 10),
 *   - integrates the latest command as a unicycle (exact arcs, no acceleration limit, so what
 *     arrives is what moves it),
 *   - publishes nav_msgs/Odometry on rt/odom at --rate Hz with the default QoS as well
 *     (reliable, as turtlebot3_node does; a best-effort reader still matches it).
 * It never stops by itself unless --watchdog is given: a test then sees whether the commander
 * sent zero. Output, one line each, t in seconds since start:
 *   ready
 *   twist T LX LY LZ AX AY AZ      every command received, all six components (%.17g)
 *   pose T X Y YAW_DEG             at 10 Hz, yaw in (-180, 180]
 *   final X Y YAW_DEG TWISTS       on SIGTERM/SIGINT or --duration
 */
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "dds/dds.h"
#include "ros2_types.h"

static volatile sig_atomic_t g_stop = 0;
static void on_signal(int sig) {
  (void)sig;
  g_stop = 1;
}

static double mono_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static void usage(void) {
  fprintf(stderr,
          "usage: ros2_peer [--domain N] [--cmd-topic rt/cmd_vel] [--odom-topic rt/odom] [--stamped]\n"
          "                 [--rate HZ] [--watchdog S] [--duration S]\n");
}

struct options {
  int domain;
  const char* cmd_topic;
  const char* odom_topic;
  int stamped;
  double rate;
  double watchdog; /* s without a command before the robot stops by itself; 0 = never */
  double duration; /* s; 0 = until a signal */
};

static int parse(int argc, char** argv, struct options* o) {
  o->domain = 0;
  o->cmd_topic = "rt/cmd_vel";
  o->odom_topic = "rt/odom";
  o->stamped = 0;
  o->rate = 50;
  o->watchdog = 0;
  o->duration = 0;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    const int has_value = i + 1 < argc;
    if (strcmp(a, "--stamped") == 0) o->stamped = 1;
    else if (strcmp(a, "--domain") == 0 && has_value) o->domain = atoi(argv[++i]);
    else if (strcmp(a, "--cmd-topic") == 0 && has_value) o->cmd_topic = argv[++i];
    else if (strcmp(a, "--odom-topic") == 0 && has_value) o->odom_topic = argv[++i];
    else if (strcmp(a, "--rate") == 0 && has_value) o->rate = atof(argv[++i]);
    else if (strcmp(a, "--watchdog") == 0 && has_value) o->watchdog = atof(argv[++i]);
    else if (strcmp(a, "--duration") == 0 && has_value) o->duration = atof(argv[++i]);
    else return -1;
  }
  if (o->domain < 0 || o->domain > 232 || !(o->rate >= 1 && o->rate <= 1000) || !(o->watchdog >= 0) ||
      !(o->duration >= 0))
    return -1;
  return 0;
}

struct robot {
  double x, y, yaw; /* yaw unwrapped */
  double v, w;      /* the command being executed */
  double last_command_s;
};

/* Unicycle on the exact arc of constant (v, w) over dt. */
static void integrate(struct robot* r, double dt) {
  const double turned = r->w * dt;
  if (fabs(turned) < 1e-12) {
    r->x += r->v * dt * cos(r->yaw);
    r->y += r->v * dt * sin(r->yaw);
  } else {
    const double radius = r->v / r->w;
    r->x += radius * (sin(r->yaw + turned) - sin(r->yaw));
    r->y -= radius * (cos(r->yaw + turned) - cos(r->yaw));
  }
  r->yaw += turned;
}

static double yaw_deg(double yaw) { return remainder(yaw, 2 * M_PI) * 180.0 / M_PI; }

/* A received command: printed whole, executed only when its numbers are finite (a real driver
 * would do the same; the test checks the printed values). */
static void command(struct robot* r, const geometry_msgs_msg_dds__Twist_* t, double now, double t0, long* count) {
  printf("twist %.6f %.17g %.17g %.17g %.17g %.17g %.17g\n", now - t0, t->linear_.x_, t->linear_.y_, t->linear_.z_,
         t->angular_.x_, t->angular_.y_, t->angular_.z_);
  ++*count;
  if (isfinite(t->linear_.x_) && isfinite(t->angular_.z_)) {
    r->v = t->linear_.x_;
    r->w = t->angular_.z_;
  }
  r->last_command_s = now;
}

static void publish_odometry(dds_entity_t writer, const struct robot* r) {
  struct timespec wall;
  clock_gettime(CLOCK_REALTIME, &wall);
  nav_msgs_msg_dds__Odometry_ odom;
  memset(&odom, 0, sizeof odom);
  odom.header_.stamp_.sec_ = (int32_t)wall.tv_sec;
  odom.header_.stamp_.nanosec_ = (uint32_t)wall.tv_nsec;
  odom.header_.frame_id_ = "odom";
  odom.child_frame_id_ = "base_footprint";
  odom.pose_.pose_.position_.x_ = r->x;
  odom.pose_.pose_.position_.y_ = r->y;
  odom.pose_.pose_.orientation_.z_ = sin(r->yaw / 2); /* rotation about z only */
  odom.pose_.pose_.orientation_.w_ = cos(r->yaw / 2);
  odom.twist_.twist_.linear_.x_ = r->v;
  odom.twist_.twist_.angular_.z_ = r->w;
  dds_write(writer, &odom);
}

int main(int argc, char** argv) {
  struct options o;
  if (parse(argc, argv, &o) != 0) {
    usage();
    return 2;
  }
  signal(SIGTERM, on_signal);
  signal(SIGINT, on_signal);
  setvbuf(stdout, NULL, _IOLBF, 0);

  const dds_entity_t participant = dds_create_participant((dds_domainid_t)o.domain, NULL, NULL);
  if (participant < 0) {
    fprintf(stderr, "ros2_peer: cannot create a participant: %s\n", dds_strretcode(participant));
    return 1;
  }
  /* ROS 2 default profile (rmw qos_profiles.h): keep last 10, reliable, volatile. */
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 10);
  const dds_topic_descriptor_t* cmd_type =
      o.stamped ? &geometry_msgs_msg_dds__TwistStamped__desc : &geometry_msgs_msg_dds__Twist__desc;
  const dds_entity_t cmd_topic = dds_create_topic(participant, cmd_type, o.cmd_topic, NULL, NULL);
  const dds_entity_t odom_topic = dds_create_topic(participant, &nav_msgs_msg_dds__Odometry__desc, o.odom_topic, NULL, NULL);
  const dds_entity_t reader = cmd_topic < 0 ? cmd_topic : dds_create_reader(participant, cmd_topic, qos, NULL);
  const dds_entity_t writer = odom_topic < 0 ? odom_topic : dds_create_writer(participant, odom_topic, qos, NULL);
  dds_delete_qos(qos);
  if (reader < 0 || writer < 0) {
    fprintf(stderr, "ros2_peer: cannot create the reader or writer: %s\n", dds_strretcode(reader < 0 ? reader : writer));
    dds_delete(participant);
    return 1;
  }
  const dds_entity_t waitset = dds_create_waitset(participant);
  const dds_entity_t readable = dds_create_readcondition(reader, DDS_ANY_STATE);
  dds_waitset_attach(waitset, readable, 0);

  struct robot r = {0, 0, 0, 0, 0, 0};
  const double t0 = mono_s();
  const double step = 1.0 / o.rate;
  double last_step = t0, next_step = t0, next_pose = t0;
  long count = 0;
  printf("ready\n");
  while (!g_stop) {
    const double now = mono_s();
    if (o.duration > 0 && now - t0 >= o.duration) break;
    double wait = next_step - now;
    if (wait < 0) wait = 0;
    dds_waitset_wait(waitset, NULL, 0, (dds_duration_t)(wait * 1e9));

    void* samples[16] = {NULL};
    dds_sample_info_t infos[16];
    dds_return_t n;
    while ((n = dds_take(reader, samples, infos, 16, 16)) > 0) {
      for (dds_return_t i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        const geometry_msgs_msg_dds__Twist_* t =
            o.stamped ? &((const geometry_msgs_msg_dds__TwistStamped_*)samples[i])->twist_
                      : (const geometry_msgs_msg_dds__Twist_*)samples[i];
        /* Integrate up to the moment the new command arrived, then switch to it. */
        const double at = mono_s();
        integrate(&r, at - last_step);
        last_step = at;
        command(&r, t, at, t0, &count);
      }
      dds_return_loan(reader, samples, n);
    }

    const double t = mono_s();
    if (t >= next_step) {
      if (o.watchdog > 0 && t - r.last_command_s > o.watchdog) r.v = r.w = 0;
      integrate(&r, t - last_step);
      last_step = t;
      publish_odometry(writer, &r);
      next_step += step;
      if (next_step < t) next_step = t + step; /* late: no burst to catch up */
    }
    if (t >= next_pose) {
      printf("pose %.6f %.6f %.6f %.4f\n", t - t0, r.x, r.y, yaw_deg(r.yaw));
      next_pose += 0.1;
    }
  }
  printf("final %.6f %.6f %.4f %ld\n", r.x, r.y, yaw_deg(r.yaw), count);
  dds_delete(participant);
  return 0;
}
