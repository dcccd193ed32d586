// example.greeter: answers every intent with a sentence on a ROS 2 std_msgs/String topic, the way
// a third party would add spoken or on-screen feedback to a beckon deployment.
#include <beckon/plugin.hpp>

#include <string>

namespace {

class Greeter : public beckon::Plugin {
 public:
  using Plugin::Plugin;

  static beckon::TypeInfo info() {
    return {
        .name = "example.greeter",
        .kind = beckon::Kind::output,
        .version = "1.0.0",
        .description =
            "Replies to each intent with a short sentence (\"OK, forward.\") on a String topic.",
        .license = "Apache-2.0",
        .params = {beckon::Param::string("prefix", "OK,", "words put before the action"),
                   beckon::Param::real("min_confidence", 0.5,
                                       "intents below this get \"Again, please.\"")
                       .range(0.0, 1.0)},
        .topics = {beckon::reads<beckon_msg_Intent>("intent", "beckon/intent", beckon::Qos::command,
                                                    "what to answer"),
                   beckon::writes<std_msgs_msg_dds__String_>("reply", "rt/beckon/reply",
                                                             beckon::Qos::command,
                                                             "the answer, ROS 2 std_msgs/String")}};
  }

  void on_configure() override {
    prefix_ = param<std::string>("prefix");
    min_confidence_ = param<double>("min_confidence");
    reply_ = publisher<std_msgs_msg_dds__String_>("reply");
    subscribe<beckon_msg_Intent>("intent", [this](const beckon_msg_Intent& intent) { answer(intent); });
  }

 private:
  void answer(const beckon_msg_Intent& intent) {
    const std::string action(beckon::str(intent.action));
    if (action.empty()) return;
    const std::string text =
        intent.confidence < min_confidence_ ? "Again, please." : prefix_ + " " + action + ".";
    beckon::Sample<std_msgs_msg_dds__String_> msg;
    beckon::assign(msg->data_, text);
    reply_.publish(*msg);
    log_info("said: ", text);
  }

  std::string prefix_;
  double min_confidence_ = 0.5;
  beckon::Publisher<std_msgs_msg_dds__String_> reply_;
};

}  // namespace

BECKON_PLUGIN(Greeter)
