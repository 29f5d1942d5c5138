// SocketCAN backend (see socketcan_bus.hpp): struct can_frame over a CAN_RAW socket,
// Documentation/networking/can.rst of the Linux kernel.
#include "softgrasp/can/socketcan_bus.hpp"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>

#include "softgrasp/common/error.hpp"

namespace softgrasp {

namespace {

int wait_fd(int fd, short events, int timeout_ms) {
  pollfd p{fd, events, 0};
  for (;;) {
    const int r = ::poll(&p, 1, timeout_ms);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return r;
    return (p.revents & (POLLERR | POLLHUP | POLLNVAL)) && !(p.revents & events) ? -1 : 1;
  }
}

class SocketCanBus final : public CanBus {
 public:
  SocketCanBus(int fd, std::string url) : fd_(fd), url_(std::move(url)) {}
  ~SocketCanBus() override { ::close(fd_); }

  CanStatus send(const CanFrame& f, int timeout_ms) override {
    if (f.dlc > 8 || f.id > 0x7FF) return CanStatus::kMalformed;
    can_frame cf{};
    cf.can_id = f.id;
    cf.can_dlc = f.dlc;
    std::memcpy(cf.data, f.data, f.dlc);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    for (;;) {
      const ssize_t n = ::write(fd_, &cf, sizeof cf);
      if (n == static_cast<ssize_t>(sizeof cf)) { ++stats_.tx_frames; return CanStatus::kOk; }
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && (errno == EAGAIN || errno == ENOBUFS)) {
        // ENOBUFS: the interface's tx queue is full, which poll() does not report; retry until
        // the deadline.
        if (std::chrono::steady_clock::now() >= deadline) { ++stats_.tx_timeouts; return CanStatus::kTimeout; }
        std::this_thread::sleep_for(std::chrono::microseconds(200));
        continue;
      }
      return CanStatus::kDown;  // ENETDOWN, ENODEV: interface went away
    }
  }

  CanStatus receive(CanFrame& f, int timeout_ms) override {
    const int w = wait_fd(fd_, POLLIN, timeout_ms);
    if (w == 0) return CanStatus::kTimeout;
    if (w < 0) return CanStatus::kDown;
    can_frame cf{};
    const ssize_t n = ::recv(fd_, &cf, sizeof cf, MSG_DONTWAIT);
    if (n < 0) return (errno == EAGAIN || errno == EINTR) ? CanStatus::kTimeout : CanStatus::kDown;
    if (n != static_cast<ssize_t>(sizeof cf) || cf.can_dlc > 8) { ++stats_.rx_malformed; return CanStatus::kMalformed; }
    if (cf.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) { ++stats_.rx_unsupported; return CanStatus::kMalformed; }
    std::memset(&f, 0, sizeof f);
    f.id = static_cast<uint16_t>(cf.can_id & CAN_SFF_MASK);
    f.dlc = cf.can_dlc;
    std::memcpy(f.data, cf.data, cf.can_dlc);
    ++stats_.rx_frames;
    return CanStatus::kOk;
  }

  int poll_fd() const override { return fd_; }
  const std::string& url() const override { return url_; }
  CanBusStats stats() const override { return stats_; }

 private:
  int fd_;
  std::string url_;
  CanBusStats stats_;
};

}  // namespace

std::string socketcan_unavailable_reason() {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd >= 0) { ::close(fd); return ""; }
  const int e = errno;
  if (e == EAFNOSUPPORT) return "this kernel has no SocketCAN (socket(AF_CAN, SOCK_RAW, CAN_RAW) failed: EAFNOSUPPORT)";
  return std::string("socket(AF_CAN, SOCK_RAW, CAN_RAW) failed: ") + std::strerror(e);
}

std::unique_ptr<CanBus> open_socketcan_bus(const std::string& iface, const std::string& url) {
  if (iface.size() >= IFNAMSIZ) throw InputError(url, "interface name '" + iface + "' longer than " + std::to_string(IFNAMSIZ - 1) + " characters");
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    const int e = errno;
    if (e == EAFNOSUPPORT)
      throw InputError(url, "this kernel has no SocketCAN (AF_CAN: EAFNOSUPPORT; load the can and can_raw modules, "
                            "or use an SLCAN adapter 'slcan:/dev/ttyACM0' or the simulated bus 'sim:NAME')");
    throw InputError(url, std::string("cannot open a CAN_RAW socket: ") + std::strerror(e));
  }
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, iface.c_str(), IFNAMSIZ - 1);
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
    const int e = errno;
    ::close(fd);
    throw InputError(url, "no CAN interface '" + iface + "' (" + std::strerror(e) +
                              "): list them with `ip -details link show type can`, or bring one up with "
                              "`ip link set " + iface + " up type can bitrate 1000000`");
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
    const int e = errno;
    ::close(fd);
    throw InputError(url, std::string("cannot bind to ") + iface + ": " + std::strerror(e));
  }
  return std::make_unique<SocketCanBus>(fd, url);
}

}  // namespace softgrasp
