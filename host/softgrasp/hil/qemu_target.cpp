// The QEMU target (see qemu_target.hpp).
#include "softgrasp/hil/qemu_target.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace softgrasp::hil {
namespace {

constexpr double kConnectTimeout_s = 10.0;
constexpr double kReadyTimeout_s = 10.0;
constexpr int kQemuNice = -5;  // QEMU and the relay thread (see start())

// A pseudo-terminal pair in raw mode; returns the master and the slave (held open by us).
void open_pty_pair(int& master, int& slave, std::string& path) {
  master = posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (master < 0) throw std::runtime_error(std::string("qemu target: posix_openpt: ") + std::strerror(errno));
  const char* name = (grantpt(master) == 0 && unlockpt(master) == 0) ? ptsname(master) : nullptr;
  if (!name) throw std::runtime_error(std::string("qemu target: pty set-up: ") + std::strerror(errno));
  path = name;
  slave = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (slave < 0) throw std::runtime_error("qemu target: cannot open " + path + ": " + std::strerror(errno));
  termios tio{};
  if (tcgetattr(slave, &tio) != 0) throw std::runtime_error("qemu target: tcgetattr " + path + ": " + std::strerror(errno));
  cfmakeraw(&tio);
  if (tcsetattr(slave, TCSANOW, &tio) != 0) throw std::runtime_error("qemu target: tcsetattr " + path + ": " + std::strerror(errno));
}

// Writes what it can without blocking; returns bytes written (0 when full), -1 when gone.
ssize_t write_some(int fd, const uint8_t* b, size_t n) {
  size_t done = 0;
  while (done < n) {
    const ssize_t w = ::write(fd, b + done, n - done);
    if (w > 0) { done += static_cast<size_t>(w); continue; }
    if (w < 0 && errno == EINTR) continue;
    if (w < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) break;
    return -1;
  }
  return static_cast<ssize_t>(done);
}

}  // namespace

std::string QemuTarget::find_qemu() {
  const char* p = std::getenv("PATH");
  std::string path = p ? p : "/usr/local/bin:/usr/bin:/bin";
  size_t at = 0;
  while (at <= path.size()) {
    const size_t colon = path.find(':', at);
    const std::string dir = path.substr(at, colon == std::string::npos ? std::string::npos : colon - at);
    if (!dir.empty()) {
      const std::string cand = dir + "/qemu-system-arm";
      if (::access(cand.c_str(), X_OK) == 0) return cand;
    }
    if (colon == std::string::npos) break;
    at = colon + 1;
  }
  return "";
}

std::vector<std::string> QemuTarget::qemu_command(const std::string& qemu, const std::string& elf,
                                                  const std::vector<std::string>& sockets) {
  std::vector<std::string> args{qemu, "-M", "netduinoplus2", "-display", "none", "-monitor", "none", "-kernel", elf};
  // The emulated MCU keeps time by the wall clock: a starved emulator loses SysTick ticks and
  // USART throughput (docs/qemu.md). On a shared machine it runs at nice -5 when permitted
  // (root; otherwise nice(1) warns on stderr and runs it unchanged), every thread of it.
  if (::access("/usr/bin/nice", X_OK) == 0) args.insert(args.begin(), {"/usr/bin/nice", "-n", std::to_string(kQemuNice)});
  for (size_t i = 0; i < sockets.size(); ++i)
    args.insert(args.end(), {"-chardev", "socket,id=s" + std::to_string(i) + ",path=" + sockets[i] + ",server=on,wait=on",
                             "-serial", "chardev:s" + std::to_string(i)});
  return args;
}

QemuTarget::QemuTarget(std::string build_dir, CanSerialRelayOptions relay)
    : build_dir_(std::move(build_dir)), elf_(build_dir_ + "/firmware/softgrasp-qemu.elf"), relay_opt_(relay) {}

QemuTarget::~QemuTarget() { stop(); }

void QemuTarget::start(const FirmwareLaunch& l) {
  stop();
  const std::string qemu = find_qemu();
  if (qemu.empty()) throw std::runtime_error("qemu target: qemu-system-arm not found on PATH (Debian package qemu-system-arm)");
  struct stat st {};
  if (::stat(elf_.c_str(), &st) != 0)
    throw std::runtime_error("qemu target: " + elf_ + " missing: build it with `make firmware`");
  dir_ = l.dir;
  sock_paths_.clear();
  for (int i = 0; i < 4; ++i) {
    // in the bus's directory: it is kept short for Unix socket addresses (sim_bus.hpp)
    const std::string sp = l.can_dir + "/qemu-s" + std::to_string(i) + ".sock";
    if (sp.size() >= sizeof(sockaddr_un{}.sun_path))
      throw std::runtime_error("qemu target: socket path " + sp + " too long for a Unix socket: use a shorter bus directory");
    ::unlink(sp.c_str());
    sock_paths_.push_back(sp);
  }
  const std::vector<std::string> args = qemu_command(qemu, elf_, sock_paths_);
  try {
    proc_.start(args, dir_ + "/qemu.out", dir_ + "/qemu.err", "qemu-system-arm");
    // QEMU creates the chardevs in order and waits for a client on each before the next.
    for (int i = 0; i < 4; ++i) {
      sockaddr_un ad{};
      ad.sun_family = AF_UNIX;
      std::snprintf(ad.sun_path, sizeof ad.sun_path, "%s", sock_paths_[static_cast<size_t>(i)].c_str());
      const int64_t end = now_us() + static_cast<int64_t>(kConnectTimeout_s * 1e6);
      for (;;) {
        sock_[i] = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
        if (sock_[i] < 0) throw std::runtime_error(std::string("qemu target: socket: ") + std::strerror(errno));
        if (::connect(sock_[i], reinterpret_cast<const sockaddr*>(&ad), sizeof ad) == 0) break;
        ::close(sock_[i]);
        sock_[i] = -1;
        if (!proc_.alive())
          throw std::runtime_error("qemu target: qemu-system-arm exited (status " + std::to_string(proc_.status()) +
                                   ") before serial" + std::to_string(i) + " connected: " + proc_.err());
        if (now_us() > end) throw std::runtime_error("qemu target: no socket " + sock_paths_[static_cast<size_t>(i)] + " after 10 s");
        ::usleep(5000);
      }
      ::fcntl(sock_[i], F_SETFL, ::fcntl(sock_[i], F_GETFL) | O_NONBLOCK);
    }
    paths_.assign(3, "");
    for (int f = 0; f < 3; ++f) open_pty_pair(master_[f], slave_[f], paths_[static_cast<size_t>(f)]);
    std::unique_ptr<CanBus> bus = open_can_bus("sim:" + l.can_dir + "/" + l.bus_name);
    relay_ = std::make_unique<CanSerialRelay>(sock_[0], std::move(bus), relay_opt_);
    {
      std::lock_guard<std::mutex> g(mu_);
      servo_.assign(3, ServoLineStats{});
    }
    stop_ = false;
    ready_ = false;
    for (int f = 0; f < 3; ++f) {
      servo_closed_[f] = false;
      backlog_[f] = ServoBacklog{};
    }
    th_ = std::thread([this] { run_relay(); });
    const int64_t end = now_us() + static_cast<int64_t>(kReadyTimeout_s * 1e6);
    while (!ready_) {
      if (!proc_.alive())
        throw std::runtime_error("qemu target: qemu-system-arm exited (status " + std::to_string(proc_.status()) + "): " + proc_.err());
      if (now_us() > end || interrupt_requested()) {
        const CanSerialRelayStats s = relay_stats();
        throw std::runtime_error("qemu target: no STATUS or HAND_HB from the firmware within 10 s (" +
                                 std::to_string(s.bytes_from_guest) + " bytes, " + std::to_string(s.guest_frames) +
                                 " frames on serial0)");
      }
      ::usleep(2000);
    }
  } catch (...) {
    stop();
    throw;
  }
}

void QemuTarget::run_relay() {
  // the relay is the emulated MCU's bus: same priority as QEMU (per thread on Linux; may fail
  // without privileges, which only costs timing)
  (void)::setpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()), kQemuNice);
  std::vector<pollfd> p;
  while (!stop_) {
    p.clear();
    int timeout_us = 20000;
    {
      std::lock_guard<std::mutex> g(mu_);
      for (int fd : relay_->fds()) p.push_back({fd, POLLIN, 0});
      timeout_us = relay_->poll_timeout_us();
    }
    for (int f = 0; f < 3; ++f) {
      p.push_back({servo_closed_[f] ? -1 : sock_[f + 1], POLLIN, 0});
      p.push_back({master_[f], POLLIN, 0});
    }
    const timespec ts{0, static_cast<long>(timeout_us) * 1000L};
    (void)::ppoll(p.data(), p.size(), &ts, nullptr);
    const int64_t now = now_us();
    std::lock_guard<std::mutex> g(mu_);
    relay_->step(now);
    if (!ready_ && relay_->counters().hand_frames > 0) ready_ = true;
    uint8_t buf[1024];
    for (int f = 0; f < 3; ++f) {
      ServoLineStats& s = servo_[static_cast<size_t>(f)];
      // firmware -> plant; QEMU always gets drained, whether or not the plant listens
      size_t written = 0;
      for (int k = 0; k < 8; ++k) {
        if (servo_closed_[f]) break;
        const ssize_t n = ::read(sock_[f + 1], buf, sizeof buf);
        if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR)) servo_closed_[f] = true;  // QEMU has gone
        if (n <= 0) break;
        const ssize_t w = write_some(master_[f], buf, static_cast<size_t>(n));
        const size_t ok = w > 0 ? static_cast<size_t>(w) : 0;
        s.to_plant += ok;
        written += ok;
        s.dropped += static_cast<size_t>(n) - ok;
      }
      flush_if_unread(f, written, now);
      // plant -> firmware
      for (int k = 0; k < 8; ++k) {
        const ssize_t n = ::read(master_[f], buf, sizeof buf);
        if (n <= 0) break;
        const ssize_t w = write_some(sock_[f + 1], buf, static_cast<size_t>(n));
        if (w > 0) s.to_guest += static_cast<uint64_t>(w);
      }
    }
  }
}

// Nobody reading a servo line (the plant not started yet, or stalled) must not leave a backlog
// of the firmware's old instruction packets in the pty for the plant to answer much later: on
// a real bus with no device attached those bytes are simply gone. The relay knows every byte it
// wrote and when; the slave's input queue (FIONREAD) says how many are still unread, so the age
// of the oldest unread byte is known. Older than kStaleServoBytes_us: the queue is flushed
// (counted as dropped). Bytes still on their way into the queue only make a byte look older by
// that transit time (microseconds).
void QemuTarget::flush_if_unread(int f, size_t written, int64_t now) {
  constexpr int64_t kStaleServoBytes_us = 100000;  // >> the firmware's 20 ms reply timeout
  ServoBacklog& b = backlog_[f];
  if (written) {
    b.written += written;
    b.writes.push_back({b.written, now});
  }
  if (b.writes.empty()) return;
  int q = 0;
  if (::ioctl(slave_[f], FIONREAD, &q) != 0 || q < 0) return;
  const uint64_t read_so_far = b.written >= static_cast<uint64_t>(q) ? b.written - static_cast<uint64_t>(q) : 0;
  while (!b.writes.empty() && b.writes.front().first <= read_so_far) b.writes.pop_front();
  if (b.writes.empty() || now - b.writes.front().second < kStaleServoBytes_us) return;
  ::tcflush(slave_[f], TCIFLUSH);
  servo_[static_cast<size_t>(f)].dropped += static_cast<uint64_t>(q);
  b.writes.clear();
}

bool QemuTarget::alive() { return proc_.alive(); }

void QemuTarget::stop() {
  stop_ = true;
  const bool was_running = th_.joinable();
  if (th_.joinable()) th_.join();
  proc_.stop(SIGTERM, 2.0);
  close_all();
  if (was_running && !dir_.empty()) write_relay_report(dir_ + "/relay.json");
}

void QemuTarget::write_relay_report(const std::string& path) const {
  const CanSerialRelayStats s = relay_stats();
  const std::vector<ServoLineStats> sv = servo_stats();
  std::FILE* f = std::fopen((path + ".tmp").c_str(), "w");
  if (!f) return;
  std::fprintf(f,
               "{\"guest_frames\": %llu, \"guest_malformed\": %llu, \"bus_tx_failures\": %llu, \"bus_tx_retries\": %llu, \"bus_frames\": %llu, "
               "\"filtered\": %llu, \"to_guest\": %llu, \"taken_by_guest\": %llu, \"overruns\": %llu, \"expired\": %llu, "
               "\"bytes_to_guest\": %llu, \"bytes_from_guest\": %llu, \"latency_median_us\": %.0f, "
               "\"latency_p99_us\": %.0f, \"latency_max_us\": %.0f, \"latency_samples\": %zu, \"servo_bytes_to_plant\": [%llu, %llu, %llu], "
               "\"servo_bytes_to_guest\": [%llu, %llu, %llu], \"servo_bytes_dropped\": [%llu, %llu, %llu]}\n",
               static_cast<unsigned long long>(s.guest_frames), static_cast<unsigned long long>(s.guest_malformed),
               static_cast<unsigned long long>(s.bus_tx_failures), static_cast<unsigned long long>(s.bus_tx_retries),
               static_cast<unsigned long long>(s.bus_frames),
               static_cast<unsigned long long>(s.filtered), static_cast<unsigned long long>(s.to_guest),
               static_cast<unsigned long long>(s.taken_by_guest), static_cast<unsigned long long>(s.overruns), static_cast<unsigned long long>(s.expired),
               static_cast<unsigned long long>(s.bytes_to_guest), static_cast<unsigned long long>(s.bytes_from_guest), s.latency_median_us,
               s.latency_p99_us, s.latency_max_us, s.latency_samples, static_cast<unsigned long long>(sv[0].to_plant),
               static_cast<unsigned long long>(sv[1].to_plant), static_cast<unsigned long long>(sv[2].to_plant),
               static_cast<unsigned long long>(sv[0].to_guest), static_cast<unsigned long long>(sv[1].to_guest),
               static_cast<unsigned long long>(sv[2].to_guest), static_cast<unsigned long long>(sv[0].dropped),
               static_cast<unsigned long long>(sv[1].dropped), static_cast<unsigned long long>(sv[2].dropped));
  const bool ok = std::fclose(f) == 0;
  if (ok) std::rename((path + ".tmp").c_str(), path.c_str());
  else std::remove((path + ".tmp").c_str());
}

void QemuTarget::close_all() {
  {
    std::lock_guard<std::mutex> g(mu_);
    if (relay_) last_stats_ = relay_->stats();
    relay_.reset();  // leaves the bus (the sim client says !bye)
  }
  for (int& fd : sock_) {
    if (fd >= 0) ::close(fd);
    fd = -1;
  }
  for (int f = 0; f < 3; ++f) {
    if (master_[f] >= 0) ::close(master_[f]);
    if (slave_[f] >= 0) ::close(slave_[f]);
    master_[f] = slave_[f] = -1;
  }
  for (const std::string& sp : sock_paths_) ::unlink(sp.c_str());
  sock_paths_.clear();
}

CanSerialRelayStats QemuTarget::relay_stats() const {
  std::lock_guard<std::mutex> g(mu_);
  return relay_ ? relay_->stats() : last_stats_;
}

std::vector<ServoLineStats> QemuTarget::servo_stats() const {
  std::lock_guard<std::mutex> g(mu_);
  return servo_;
}

std::unique_ptr<FirmwareTarget> make_qemu_target(const std::string& build_dir) { return std::make_unique<QemuTarget>(build_dir); }

}  // namespace softgrasp::hil
