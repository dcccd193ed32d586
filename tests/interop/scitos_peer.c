/* scitos_peer: a stand-in for a Scitos G5 running nav2 and scitos_drivers, written against the
 * Cyclone DDS C API and the ROS 2 wire types alone (ros2_types.idl), sharing nothing with beckon.
 * It reads what backend.scitos sends and says what it got, one line each (t in s since start):
 *   ready
 *   goal T X Y YAW_DEG FRAME            rt/goal_pose, geometry_msgs/PoseStamped (nav2's topic)
 *   head T NAME POS [NAME POS ...]      rt/head/commanded_state, sensor_msgs/JointState
 *   motor_stop T 0|1                    rt/motor_stop, std_msgs/Bool, read as a latched
 *                                       (transient-local) subscriber does
 * and publishes a localised pose (nav_msgs/Odometry, frame map, at --x --y, at 20 Hz) on rt/odom.
 * Default ROS 2 QoS (reliable, volatile, keep last 10) except the latched reader.
 *   scitos_peer [--domain N] [--x X] [--y Y] [--duration S]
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

static dds_qos_t* ros_default_qos(int latched) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_durability(q, latched ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, latched ? 1 : 10);
  return q;
}

static dds_entity_t reader_on(dds_entity_t participant, const dds_topic_descriptor_t* type,
                              const char* name, int latched) {
  const dds_entity_t topic = dds_create_topic(participant, type, name, NULL, NULL);
  if (topic < 0) return topic;
  dds_qos_t* q = ros_default_qos(latched);
  const dds_entity_t r = dds_create_reader(participant, topic, q, NULL);
  dds_delete_qos(q);
  return r;
}

int main(int argc, char** argv) {
  int domain = 0;
  double x = 0, y = 0, duration = 0;
  for (int i = 1; i < argc; ++i) {
    const int has_value = i + 1 < argc;
    if (strcmp(argv[i], "--domain") == 0 && has_value)
      domain = atoi(argv[++i]);
    else if (strcmp(argv[i], "--x") == 0 && has_value)
      x = atof(argv[++i]);
    else if (strcmp(argv[i], "--y") == 0 && has_value)
      y = atof(argv[++i]);
    else if (strcmp(argv[i], "--duration") == 0 && has_value)
      duration = atof(argv[++i]);
    else {
      fprintf(stderr, "usage: scitos_peer [--domain N] [--x X] [--y Y] [--duration S]\n");
      return 2;
    }
  }
  signal(SIGTERM, on_signal);
  signal(SIGINT, on_signal);
  setvbuf(stdout, NULL, _IOLBF, 0);

  const dds_entity_t participant = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  if (participant < 0) {
    fprintf(stderr, "scitos_peer: cannot create a participant: %s\n", dds_strretcode(participant));
    return 1;
  }
  const dds_entity_t goals =
      reader_on(participant, &geometry_msgs_msg_dds__PoseStamped__desc, "rt/goal_pose", 0);
  const dds_entity_t head =
      reader_on(participant, &sensor_msgs_msg_dds__JointState__desc, "rt/head/commanded_state", 0);
  const dds_entity_t stop =
      reader_on(participant, &std_msgs_msg_dds__Bool__desc, "rt/motor_stop", 1);
  const dds_entity_t odom_topic =
      dds_create_topic(participant, &nav_msgs_msg_dds__Odometry__desc, "rt/odom", NULL, NULL);
  dds_qos_t* q = ros_default_qos(0);
  const dds_entity_t odom =
      odom_topic < 0 ? odom_topic : dds_create_writer(participant, odom_topic, q, NULL);
  dds_delete_qos(q);
  if (goals < 0 || head < 0 || stop < 0 || odom < 0) {
    fprintf(stderr, "scitos_peer: cannot create the readers and the writer\n");
    dds_delete(participant);
    return 1;
  }
  const dds_entity_t waitset = dds_create_waitset(participant);
  const dds_entity_t readers[3] = {goals, head, stop};
  for (int i = 0; i < 3; ++i)
    dds_waitset_attach(waitset, dds_create_readcondition(readers[i], DDS_ANY_STATE), 0);

  const double t0 = mono_s();
  double next_odom = t0;
  printf("ready\n");
  while (!g_stop) {
    const double now = mono_s();
    if (duration > 0 && now - t0 >= duration) break;
    if (now >= next_odom) {
      nav_msgs_msg_dds__Odometry_ o;
      memset(&o, 0, sizeof o);
      o.header_.frame_id_ = "map"; /* a localised pose, as a relay of amcl's would be */
      o.child_frame_id_ = "base_link";
      o.pose_.pose_.position_.x_ = x;
      o.pose_.pose_.position_.y_ = y;
      o.pose_.pose_.orientation_.w_ = 1;
      dds_write(odom, &o);
      next_odom += 0.05;
    }
    dds_waitset_wait(waitset, NULL, 0, DDS_MSECS(20));
    void* samples[8] = {NULL};
    dds_sample_info_t infos[8];
    dds_return_t n;
    while ((n = dds_take(goals, samples, infos, 8, 8)) > 0) {
      for (dds_return_t i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        const geometry_msgs_msg_dds__PoseStamped_* g = samples[i];
        const geometry_msgs_msg_dds__Quaternion_* r = &g->pose_.orientation_;
        const double yaw = atan2(2 * (r->w_ * r->z_ + r->x_ * r->y_),
                                 r->w_ * r->w_ + r->x_ * r->x_ - r->y_ * r->y_ - r->z_ * r->z_);
        printf("goal %.6f %.6f %.6f %.2f %s\n", mono_s() - t0, g->pose_.position_.x_,
               g->pose_.position_.y_, yaw * 180 / M_PI, g->header_.frame_id_);
      }
      dds_return_loan(goals, samples, n);
    }
    while ((n = dds_take(head, samples, infos, 8, 8)) > 0) {
      for (dds_return_t i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        const sensor_msgs_msg_dds__JointState_* j = samples[i];
        printf("head %.6f", mono_s() - t0);
        for (uint32_t k = 0; k < j->name_._length && k < j->position_._length; ++k)
          printf(" %s %.6g", j->name_._buffer[k], j->position_._buffer[k]);
        printf("\n");
      }
      dds_return_loan(head, samples, n);
    }
    while ((n = dds_take(stop, samples, infos, 8, 8)) > 0) {
      for (dds_return_t i = 0; i < n; ++i)
        if (infos[i].valid_data)
          printf("motor_stop %.6f %d\n", mono_s() - t0,
                 ((const std_msgs_msg_dds__Bool_*)samples[i])->data_ ? 1 : 0);
      dds_return_loan(stop, samples, n);
    }
  }
  printf("final\n");
  dds_delete(participant);
  return 0;
}
