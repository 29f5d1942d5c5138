#include "softgrasp/hil/rig.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>


namespace softgrasp::hil {

namespace {

std::string exact(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

}  // namespace

void Rig::start(const RigConfig& cfg, const std::string& plan_path, const Placement& placement) {
  cfg_ = cfg;
  stopped_ = false;
  char tmpl[] = "/tmp/sg-hil-XXXXXX";  // sockets: short paths (sun_path holds 108 bytes)
  const char* cd = mkdtemp(tmpl);
  if (!cd) throw std::runtime_error("cannot create a socket directory under /tmp");
  can_dir_ = cd;
  lcm_log_ = cfg.dir + "/hil.lcmlog";
  const std::string& bin = cfg.bin_dir;
  hub_ = &group_.add("hub");
  plant_ = &group_.add("plant");
  bridge_ = &group_.add("bridge");
  logger_ = &group_.add("logger");

  unlink(lcm_log_.c_str());
  hub_->start({bin + "/softgrasp-canhub", bus_, "--dir", can_dir_, "--log", cfg.dir + "/can.log", "--seed", std::to_string(cfg.seed)},
              cfg.dir + "/hub.out", cfg.dir + "/hub.err", "softgrasp-canhub");
  struct stat sb{};
  const std::string hub_sock = can_dir_ + "/" + bus_ + ".hub";
  for (int i = 0; i < 500 && stat(hub_sock.c_str(), &sb) != 0 && hub_->alive(); ++i) usleep(10000);
  if (stat(hub_sock.c_str(), &sb) != 0) throw std::runtime_error("softgrasp-canhub never bound " + hub_sock + ": " + hub_->err());

  target_ = cfg.target == "qemu" ? make_qemu_target(cfg.build_dir) : make_posix_target(bin);
  target_->start(FirmwareLaunch{cfg.dir, can_dir_, bus_});
  const std::vector<std::string> servo = target_->servo_paths();
  if (servo.size() != 3) throw std::runtime_error("the firmware target gave " + std::to_string(servo.size()) + " servo lines, not 3");

  const Eigen::Quaterniond& q = placement.R_HO;
  const Eigen::Vector3d& p = placement.p_HO_m;
  plant_->start({bin + "/softgrasp-plant", "--servo", servo[0], servo[1], servo[2], "--can", "sim:" + bus_, "--can-dir", can_dir_, "--plan", plan_path,
                 "--object-position", exact(p.x()) + "," + exact(p.y()) + "," + exact(p.z()), "--object-quat",
                 exact(q.w()) + "," + exact(q.x()) + "," + exact(q.y()) + "," + exact(q.z()), "--lcm-url", cfg.lcm_url, "--report", cfg.dir + "/plant.json",
                 "--seed", std::to_string(cfg.seed)},
                cfg.dir + "/plant.out", cfg.dir + "/plant.err", "softgrasp-plant");
  if (!plant_->wait_for_line("softgrasp-plant ready", 20.0))
    throw std::runtime_error("softgrasp-plant did not get ready (" +
                             (plant_->alive() ? std::string("no ready line in 20 s") : "exit " + std::to_string(plant_->status())) + "): " + plant_->err());
  refresh_ms_ = std::to_string(std::lround(1e3 * target_->setpoint_period_s()));
  restart_bridge("bridge");
  logger_->start({bin + "/softgrasp", "log", lcm_log_, "--lcm-url", cfg.lcm_url}, cfg.dir + "/log.out", cfg.dir + "/log.err", "softgrasp log");
}

void Rig::kill_bridge() {
  if (bridge_) bridge_->stop(SIGKILL, 1.0);
}

void Rig::restart_bridge(const std::string& tag) {
  if (!bridge_) throw std::runtime_error("the rig was not started");
  const std::string base = cfg_.dir + "/" + tag;
  bridge_->start({cfg_.bin_dir + "/softgrasp-bridge", "--can", "sim:" + bus_path(), "--lcm-url", cfg_.lcm_url, "--refresh-ms", refresh_ms_},
                 base + ".out", base + ".err", "softgrasp-bridge");
}

bool Rig::alive(std::string* who) {
  for (Process* p : {hub_, plant_, bridge_, logger_})
    if (p && !p->alive()) {
      if (who) *who = p->name() + " (exit " + std::to_string(p->status()) + "): " + p->err();
      return false;
    }
  if (target_ && !target_->alive()) {
    if (who) *who = "the firmware (" + target_->name() + ")";
    return false;
  }
  return true;
}

void Rig::stop() {
  if (stopped_) return;
  stopped_ = true;
  // The logger first and with SIGINT: lcm-logger closes its log on it (a SIGTERM loses the tail).
  if (logger_) logger_->stop(SIGINT, 5.0);
  if (plant_) plant_->stop(SIGTERM, 3.0);  // writes its --report on the way out
  if (bridge_) bridge_->stop(SIGTERM, 2.0);
  if (target_) target_->stop();
  if (hub_) hub_->stop(SIGTERM, 2.0);
  group_.stop_all();
  if (!can_dir_.empty()) run_bounded({"/bin/rm", "-rf", can_dir_}, 10);
  can_dir_.clear();
}

}  // namespace softgrasp::hil
