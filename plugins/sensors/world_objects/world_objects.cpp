// world.objects: the objects a robot knows of (seed 003's world model), read from a YAML file and
// published latched, so a grounding plugin started at any time gets the world at once. The world
// changes while running: the file is read again when it changes on disk, and a detector may send
// updates (objects added or replaced by id, ids removed). A bad file or update is refused with
// its reason and the world stays as it was.
#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>

#include "beckon/deixis/world.hpp"
#include "beckon/deixis/world_msgs.hpp"
#include "beckon/plugin.hpp"
#include "beckon/text/diagnostic.hpp"

namespace {

namespace fs = std::filesystem;
namespace dx = beckon::deixis;

std::optional<fs::file_time_type> modified(const fs::path& file) {
  std::error_code error;
  const auto time = fs::last_write_time(file, error);
  if (error) return std::nullopt;
  return time;
}

}  // namespace

class WorldObjects : public beckon::Plugin {
 public:
  using Plugin::Plugin;

  static beckon::TypeInfo info() {
    using beckon::Param;
    return {
        .name = "world.objects",
        .kind = beckon::Kind::sensor,
        .version = "1.0.0",
        .description =
            "The world model for deictic grounding (seed 003): objects with id, class, "
            "attributes, position and extent from a YAML file, published latched; read again "
            "when the file changes, and updated by a detector's World messages.",
        .license = "Apache-2.0",
        .params = {Param::path("file", "",
                               "world file (YAML: frame, objects); empty = start empty "
                               "and wait for updates"),
                   Param::string("frame", "map", "frame of a world without a file"),
                   Param::real("watch_period", 1.0,
                               "how often the file is checked for changes; 0 = never")
                       .range(0, 3600)
                       .unit("s")},
        .topics = {
            beckon::reads<beckon_msg_World>("updates", "beckon/world/updates", beckon::Qos::command,
                                            "objects to add or replace by id, ids to remove"),
            beckon::writes<beckon_msg_World>("world", "beckon/world", beckon::Qos::state,
                                             "the whole world, latched, on every change")}};
  }

  void on_configure() override {
    file_ = param<std::string>("file");
    world_ = dx::World{};
    world_.frame = param<std::string>("frame");
    revision_ = 0;
    if (!file_.empty()) {
      world_ = read(file_);
      stamp_ = modified(file_);
    }
    watch_period_ = param<double>("watch_period");
    log_info(world_.objects.size(), " objects in frame ", world_.frame,
             file_.empty() ? std::string() : " from " + file_.string());
    world_out_ = publisher<beckon_msg_World>("world");
    subscribe<beckon_msg_World>("updates", [this](const beckon_msg_World& u) { on_update(u); });
  }

  void on_activate() override {
    publish();
    // The world is not a stream that ends: a deployment winds down when its other inputs do.
    input_finished();
    if (!file_.empty() && watch_period_ > 0)
      watch_ = every(beckon::to_nanoseconds(watch_period_), [this] { check_file(); });
  }
  void on_deactivate() override { watch_ = {}; }

 private:
  static dx::World read(const fs::path& file) {
    try {
      return dx::load_world(file);
    } catch (const beckon::text::DiagnosticError& e) {
      throw std::runtime_error(e.summary());
    }
  }

  // A changed file is read until it reads well (one being written may be caught half-way; write
  // it elsewhere and rename it over the old one to be sure); each refusal is logged once.
  void check_file() {
    const auto now = modified(file_);
    if (now == stamp_) return;
    try {
      world_ = read(file_);
    } catch (const std::exception& e) {
      if (now != refused_stamp_)
        log_error("the changed world file is refused, the world stays as it was: ", e.what());
      refused_stamp_ = now;
      return;
    }
    stamp_ = now;
    log_info("world file changed: ", world_.objects.size(), " objects");
    publish();
  }

  void on_update(const beckon_msg_World& update) {
    const std::string frame(beckon::str(update.header.frame_id_));
    if (!frame.empty() && frame != world_.frame) {
      reject("updates", "frame '" + frame + "' is not the world's '" + world_.frame + "'");
      return;
    }
    bool changed = false;
    for (std::uint32_t i = 0; i < update.objects._length; ++i) {
      dx::Object o = dx::object_of(update.objects._buffer[i]);
      if (const std::string problem = dx::object_problem(o); !problem.empty()) {
        reject("updates", problem);
        continue;
      }
      world_.upsert(std::move(o));
      changed = true;
    }
    for (std::uint32_t i = 0; i < update.removed._length; ++i)
      changed = world_.remove(std::string(beckon::str(update.removed._buffer[i]))) || changed;
    if (changed) publish();
  }

  void publish() {
    beckon::Sample<beckon_msg_World> m;
    dx::fill(*m, world_, now_ns());
    m->revision = revision_++;
    beckon::assign(m->source, name());
    if (!world_out_.publish(*m)) log_warn("could not publish the world");
  }

  fs::path file_;
  std::optional<fs::file_time_type> stamp_, refused_stamp_;
  double watch_period_ = 1;
  dx::World world_;
  std::uint64_t revision_ = 0;
  beckon::Publisher<beckon_msg_World> world_out_;
  beckon::Timer watch_;
};

BECKON_PLUGIN(WorldObjects)
