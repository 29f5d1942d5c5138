// The firmware's POSIX port as the HIL target: `softgrasp_fw_posix --can DIR/fw.sock HUB --ptys`
// joins the sim bus through the hub and opens one pseudo-terminal per finger's servo bus; it
// prints "servo<f> /dev/pts/N" for each, then "softgrasp_fw_posix ready" (ports/posix/main_posix.c).
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "firmware/ports/posix/port_bounds.h"
#include "softgrasp/hil/firmware_target.hpp"
#include "softgrasp/hil/process.hpp"

namespace softgrasp::hil {
namespace {

class PosixTarget : public FirmwareTarget {
 public:
  explicit PosixTarget(std::string bin_dir) : bin_(std::move(bin_dir) + "/softgrasp_fw_posix") {}
  void start(const FirmwareLaunch& l) override {
    paths_.clear();
    // The socket beside the hub's (a short path: sun_path holds 108 bytes; removed with that directory).
    proc_.start({bin_, "--can", l.can_dir + "/fw.sock", l.can_dir + "/" + l.bus_name + ".hub", "--ptys"}, l.dir + "/firmware.out",
                l.dir + "/firmware.err", "softgrasp_fw_posix");
    if (!proc_.wait_for_line("softgrasp_fw_posix ready", 10.0)) {
      const std::string why = proc_.alive() ? "no ready line within 10 s" : "it exited with status " + std::to_string(proc_.status());
      const std::string err = proc_.err();
      proc_.stop(SIGKILL, 1.0);
      throw std::runtime_error("softgrasp_fw_posix: " + why + (err.empty() ? "" : ": " + err));
    }
    std::istringstream in(proc_.out());
    std::string line;
    paths_.assign(3, "");
    while (std::getline(in, line)) {
      unsigned f = 0;
      char path[256];
      if (std::sscanf(line.c_str(), "servo%u %255s", &f, path) == 2 && f < 3) paths_[f] = path;
    }
    for (unsigned f = 0; f < 3; ++f)
      if (paths_[f].empty()) {
        proc_.stop(SIGKILL, 1.0);
        throw std::runtime_error("softgrasp_fw_posix printed no servo" + std::to_string(f) + " line");
      }
  }
  std::vector<std::string> servo_paths() const override { return paths_; }
  bool alive() override { return proc_.alive(); }
  void stop() override { proc_.stop(SIGTERM, 2.0); }
  std::string name() const override { return "posix"; }
  bool timing_is_real() const override { return true; }
  double ft_silent_s() const override { return SG_POSIX_FT_SILENT_MS / 1000.0; }
  double servo_reply_timeout_s() const override { return SG_POSIX_SERVO_REPLY_TIMEOUT_MS / 1000.0; }

 private:
  std::string bin_;
  Process proc_;
  std::vector<std::string> paths_;
};

}  // namespace

std::unique_ptr<FirmwareTarget> make_posix_target(const std::string& bin_dir) { return std::make_unique<PosixTarget>(bin_dir); }

}  // namespace softgrasp::hil
