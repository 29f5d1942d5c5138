// Simulated CAN bus client (see sim_bus.hpp).
#include "softgrasp/can/sim_bus.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <thread>

#include "softgrasp/common/error.hpp"
#include "softgrasp_fw/slcan.h"

namespace softgrasp {

namespace {

std::atomic<unsigned> g_socket_counter{0};

using Clock = std::chrono::steady_clock;

// How long a full hub queue (EAGAIN) is waited out when announcing or sending a control
// datagram before the hub counts as absent [ms].
constexpr int kAnnounceRetryMs = 1000;

int ms_left(Clock::time_point deadline) {
  const auto d = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
  return d > 0 ? static_cast<int>(d) : 0;
}

bool fill_addr(sockaddr_un& a, const std::string& path) {
  std::memset(&a, 0, sizeof a);
  a.sun_family = AF_UNIX;
  if (path.size() >= sizeof a.sun_path) return false;
  std::memcpy(a.sun_path, path.c_str(), path.size() + 1);
  return true;
}

// Binds a fresh non-blocking datagram socket at path (removing a stale file first).
int bind_dgram(const std::string& path, const std::string& url) {
  sockaddr_un a;
  if (!fill_addr(a, path)) throw InputError(url, "socket path too long for a Unix address: " + path);
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) throw InputError(url, std::string("socket(AF_UNIX): ") + std::strerror(errno));
  ::unlink(path.c_str());
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) < 0) {
    const int e = errno;
    ::close(fd);
    throw InputError(url, "cannot bind " + path + ": " + std::strerror(e));
  }
  return fd;
}

void ensure_dir(const std::string& dir, const std::string& url) {
  struct stat st{};
  if (::stat(dir.c_str(), &st) == 0) {
    if (!S_ISDIR(st.st_mode)) throw InputError(url, dir + " is not a directory (SOFTGRASP_CAN_DIR)");
    return;
  }
  if (::mkdir(dir.c_str(), 0700) < 0 && errno != EEXIST)
    throw InputError(url, "cannot create the sim bus directory " + dir + ": " + std::strerror(errno));
}

std::string no_hub_message(const SimBusPaths& p, const std::string& why) {
  return "no hub for sim bus '" + p.name + "' at " + p.hub + " (" + why + "): start it with `softgrasp-canhub " +
         p.name + " --dir " + p.dir + "`";
}

class SimBus final : public CanBus {
 public:
  SimBus(const SimBusPaths& p, const std::string& url) : paths_(p), url_(url) {
    ensure_dir(p.dir, url);
    struct stat st{};
    if (::stat(p.hub.c_str(), &st) != 0) throw InputError(url, no_hub_message(p, "no socket"));
    self_ = p.dir + "/" + p.name + "." + std::to_string(::getpid()) + "." + std::to_string(g_socket_counter++);
    fd_ = bind_dgram(self_, url);
    fill_addr(hub_, p.hub);
    // Announce: an empty datagram registers this node with the hub. EAGAIN is a hub whose
    // socket queue (net.unix.max_dgram_qlen datagrams) is full for the moment, e.g. while every
    // node of a starting system announces at once: retried for up to kAnnounceRetryMs.
    const auto give_up = Clock::now() + std::chrono::milliseconds(kAnnounceRetryMs);
    while (::sendto(fd_, "", 0, 0, reinterpret_cast<const sockaddr*>(&hub_), sizeof hub_) < 0) {
      const int e = errno;
      if ((e == EAGAIN || e == EWOULDBLOCK) && Clock::now() < give_up) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        continue;
      }
      close_socket();
      throw InputError(url, no_hub_message(p, std::string("announce failed: ") + std::strerror(e)));
    }
  }
  ~SimBus() override {
    (void)::sendto(fd_, "!bye", 4, MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&hub_), sizeof hub_);
    close_socket();
  }

  CanStatus send(const CanFrame& f, int timeout_ms) override {
    char line[SG_SLCAN_MAX_LINE];
    const size_t n = sg_slcan_encode(&f, line, sizeof line);
    if (n == 0) return CanStatus::kMalformed;
    const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
    for (;;) {
      const ssize_t r = ::sendto(fd_, line, n, MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&hub_), sizeof hub_);
      if (r == static_cast<ssize_t>(n)) { ++stats_.tx_frames; return CanStatus::kOk; }
      if (r < 0 && errno == EINTR) continue;
      if (r < 0 && errno == EAGAIN) {
        // The hub's queue is full; an unconnected Unix datagram socket cannot poll for room.
        if (ms_left(deadline) <= 0) { ++stats_.tx_timeouts; return CanStatus::kTimeout; }
        std::this_thread::sleep_for(std::chrono::microseconds(200));
        continue;
      }
      return CanStatus::kDown;  // ECONNREFUSED / ENOENT: the hub is gone
    }
  }

  CanStatus receive(CanFrame& f, int timeout_ms) override {
    const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
    for (;;) {
      char buf[256];
      const ssize_t n = ::recv(fd_, buf, sizeof buf, MSG_DONTWAIT);
      if (n > 0) {
        size_t len = static_cast<size_t>(n);
        while (len && (buf[len - 1] == '\r' || buf[len - 1] == '\n')) --len;
        if (len == 0) continue;  // keep-alive / announce: not a frame
        if (sg_slcan_decode(buf, len, &f)) { ++stats_.rx_frames; return CanStatus::kOk; }
        if (buf[0] == 'T' || buf[0] == 'r' || buf[0] == 'R') ++stats_.rx_unsupported;
        else ++stats_.rx_malformed;
        return CanStatus::kMalformed;
      }
      if (n == 0) continue;
      if (errno == EINTR) continue;
      if (errno != EAGAIN) return CanStatus::kDown;
      const int left = ms_left(deadline);
      if (left <= 0) {
        struct stat st{};
        if (::stat(paths_.hub.c_str(), &st) != 0) return CanStatus::kDown;
        // A node that only listens re-announces itself now and then, so a restarted hub learns
        // of it and a killed one (socket file left behind) shows as kDown.
        const auto now = Clock::now();
        if (now - last_announce_ >= std::chrono::seconds(1)) {
          last_announce_ = now;
          if (::sendto(fd_, "", 0, MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&hub_), sizeof hub_) < 0 &&
              errno != EAGAIN)
            return CanStatus::kDown;
        }
        return CanStatus::kTimeout;
      }
      pollfd p{fd_, POLLIN, 0};
      (void)::poll(&p, 1, left);
    }
  }

  int poll_fd() const override { return fd_; }
  const std::string& url() const override { return url_; }
  CanBusStats stats() const override { return stats_; }

 private:
  void close_socket() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
    ::unlink(self_.c_str());
  }

  SimBusPaths paths_;
  std::string url_, self_;
  sockaddr_un hub_{};
  int fd_ = -1;
  Clock::time_point last_announce_ = Clock::now();
  CanBusStats stats_;
};

}  // namespace

std::string sim_bus_default_dir() {
  const char* d = std::getenv("SOFTGRASP_CAN_DIR");
  return (d && *d) ? std::string(d) : std::string("/tmp/softgrasp-can");
}

SimBusPaths sim_bus_paths(const std::string& target, const std::string& url) {
  SimBusPaths p;
  const size_t slash = target.rfind('/');
  if (slash == std::string::npos) {
    p.dir = sim_bus_default_dir();
    p.name = target;
  } else {
    p.dir = slash == 0 ? "/" : target.substr(0, slash);
    p.name = target.substr(slash + 1);
  }
  if (p.name.empty()) throw InputError(url, "missing sim bus name (sim:NAME or sim:DIR/NAME)");
  for (char c : p.name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'))
      throw InputError(url, "sim bus name '" + p.name + "' may hold only letters, digits, '_', '-' and '.'");
  p.hub = p.dir + "/" + p.name + ".hub";
  // Longest path a node binds: DIR/NAME.<pid>.<n>; keep 24 characters of room for the suffix.
  if (p.hub.size() + 24 >= sizeof(sockaddr_un::sun_path))
    throw InputError(url, "sim bus socket paths under " + p.dir + " are too long for a Unix socket address (" +
                              std::to_string(sizeof(sockaddr_un::sun_path) - 1) + " bytes): use a shorter SOFTGRASP_CAN_DIR");
  return p;
}

std::unique_ptr<CanBus> open_sim_bus(const std::string& target, const std::string& url) {
  return std::make_unique<SimBus>(sim_bus_paths(target, url), url);
}

std::string sim_hub_control(const std::string& target, const std::string& command, int timeout_ms) {
  const std::string url = "sim:" + target;
  const SimBusPaths p = sim_bus_paths(target, url);
  struct stat st{};
  if (::stat(p.hub.c_str(), &st) != 0) throw InputError(url, no_hub_message(p, "no socket"));
  const std::string self = p.dir + "/" + p.name + ".ctl." + std::to_string(::getpid()) + "." + std::to_string(g_socket_counter++);
  const int fd = bind_dgram(self, url);
  sockaddr_un hub;
  fill_addr(hub, p.hub);
  const std::string msg = "!" + command;
  std::string answer, why;
  bool ok = false;
  const auto give_up = Clock::now() + std::chrono::milliseconds(kAnnounceRetryMs);
  for (;;) {  // EAGAIN: the hub's queue is full for the moment (see the announce above)
    ok = ::sendto(fd, msg.data(), msg.size(), 0, reinterpret_cast<const sockaddr*>(&hub), sizeof hub) ==
         static_cast<ssize_t>(msg.size());
    if (ok || (errno != EAGAIN && errno != EWOULDBLOCK) || Clock::now() >= give_up) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (!ok) why = std::string("send failed: ") + std::strerror(errno);
  else why = "no answer within " + std::to_string(timeout_ms) + " ms";
  if (ok) {
    const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
    ok = false;
    while (!ok) {
      pollfd pf{fd, POLLIN, 0};
      const int left = ms_left(deadline);
      if (left <= 0 || ::poll(&pf, 1, left) <= 0) break;
      char buf[1024];
      const ssize_t n = ::recv(fd, buf, sizeof buf, MSG_DONTWAIT);
      if (n > 0) { answer.assign(buf, static_cast<size_t>(n)); ok = true; }
    }
  }
  ::close(fd);
  ::unlink(self.c_str());
  if (!ok) throw InputError(url, no_hub_message(p, why));
  while (!answer.empty() && (answer.back() == '\n' || answer.back() == '\r')) answer.pop_back();
  return answer;
}

}  // namespace softgrasp
