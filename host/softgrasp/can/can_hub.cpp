// Simulated CAN bus hub (see can_hub.hpp).
#include "softgrasp/can/can_hub.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <thread>

#include "softgrasp/can/sim_bus.hpp"
#include "softgrasp/common/error.hpp"
#include "softgrasp_fw/slcan.h"

namespace softgrasp {

namespace {

int64_t steady_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string printable(const char* buf, size_t n) {
  std::string s;
  for (size_t i = 0; i < n && i < 64; ++i) {
    const unsigned char c = static_cast<unsigned char>(buf[i]);
    if (c >= 0x20 && c < 0x7F && c != '\\') {
      s += static_cast<char>(c);
    } else {
      char e[8];
      std::snprintf(e, sizeof e, "\\x%02X", c);
      s += e;
    }
  }
  if (n > 64) s += "...";
  return s;
}

std::string sender_path(const sockaddr_un& a, socklen_t len) {
  const size_t off = offsetof(sockaddr_un, sun_path);
  if (len <= off || a.sun_path[0] == '\0') return "";  // unbound or abstract: cannot be answered by path
  return std::string(a.sun_path, strnlen(a.sun_path, len - off));
}

bool parse_probability(const std::string& v, double& out) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !(x >= 0.0 && x <= 1.0)) return false;
  out = x;
  return true;
}

}  // namespace

std::string format_hub_stats(const HubStats& s) {
  std::ostringstream o;
  o << "received=" << s.received << " forwarded=" << s.forwarded << " deliveries=" << s.deliveries
    << " dropped=" << s.dropped << " corrupted=" << s.corrupted << " delayed=" << s.delayed
    << " reordered=" << s.reordered << " malformed=" << s.malformed << " control=" << s.control
    << " queue_full=" << s.queue_full << " joined=" << s.joined << " left=" << s.left
    << " clients=" << s.clients << " pending=" << s.pending << " backlog=" << s.backlog;
  return o.str();
}

std::string format_hub_faults(const HubFaults& f) {
  std::ostringstream o;
  o << "drop=" << f.drop << " corrupt=" << f.corrupt << " reorder=" << f.reorder << " delay_ms=" << f.delay_ms;
  return o.str();
}

bool apply_hub_setting(const std::string& kv, HubFaults& f, std::string* why) {
  const size_t eq = kv.find('=');
  const std::string key = kv.substr(0, eq), val = eq == std::string::npos ? "" : kv.substr(eq + 1);
  auto bad = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (eq == std::string::npos) return bad("expected KEY=VALUE, got '" + kv + "'");
  if (key == "drop" || key == "corrupt" || key == "reorder") {
    double p = 0;
    if (!parse_probability(val, p)) return bad(key + "=" + val + ": a probability must be a number in 0..1");
    (key == "drop" ? f.drop : key == "corrupt" ? f.corrupt : f.reorder) = p;
    return true;
  }
  if (key == "delay_ms" || key == "delay-ms") {
    char* end = nullptr;
    const long d = std::strtol(val.c_str(), &end, 10);
    if (val.empty() || *end != '\0' || d < 0 || d > 10000) return bad(key + "=" + val + ": delay must be an integer 0..10000 [ms]");
    f.delay_ms = static_cast<int>(d);
    return true;
  }
  return bad("unknown setting '" + key + "' (drop, corrupt, reorder, delay_ms)");
}

CanHub::CanHub(const HubOptions& o) : opt_(o), faults_(o.faults), rng_(o.seed) {
  const std::string url = "sim:" + o.name;
  HubFaults check;
  for (const std::string& kv : {"drop=" + std::to_string(o.faults.drop), "corrupt=" + std::to_string(o.faults.corrupt),
                               "reorder=" + std::to_string(o.faults.reorder), "delay_ms=" + std::to_string(o.faults.delay_ms)}) {
    std::string why;
    if (!apply_hub_setting(kv, check, &why)) throw InputError(url, why);
  }
  if (o.reorder_hold_ms < 0) throw InputError(url, "reorder hold time must be >= 0 ms");
  const SimBusPaths p = sim_bus_paths(o.dir.empty() ? o.name : o.dir + "/" + o.name, url);
  opt_.dir = p.dir;
  path_ = p.hub;
  struct stat st{};
  if (::stat(p.dir.c_str(), &st) != 0 && ::mkdir(p.dir.c_str(), 0700) < 0 && errno != EEXIST)
    throw InputError(url, "cannot create the sim bus directory " + p.dir + ": " + std::strerror(errno));
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::memcpy(a.sun_path, path_.c_str(), path_.size() + 1);
  if (::stat(path_.c_str(), &st) == 0) {
    // Is a hub alive there? An unbound probe cannot register as a node.
    const int probe = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    const bool alive = probe >= 0 && ::sendto(probe, "", 0, MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
    if (probe >= 0) ::close(probe);
    if (alive) throw InputError(url, "a hub already serves this bus at " + path_ + " (stop it, or choose another NAME)");
    ::unlink(path_.c_str());
  }
  fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw InputError(url, std::string("socket(AF_UNIX): ") + std::strerror(errno));
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) < 0) {
    const int e = errno;
    ::close(fd_);
    throw InputError(url, "cannot bind " + path_ + ": " + std::strerror(e));
  }
  try {
    if (!o.log_path.empty()) log_ = std::make_unique<CandumpWriter>(o.log_path);
    std::string notes = o.faults_path;
    if (notes.empty() && !o.log_path.empty()) {
      notes = o.log_path;
      if (notes.size() > 4 && notes.compare(notes.size() - 4, 4, ".log") == 0) notes.resize(notes.size() - 4);
      notes += ".faults";
    }
    if (!notes.empty()) {
      notes_ = std::fopen(notes.c_str(), "w");
      if (!notes_) throw InputError(notes, std::string("cannot write the faults file: ") + std::strerror(errno));
    }
  } catch (...) {
    ::close(fd_);
    ::unlink(path_.c_str());
    throw;
  }
  note("hub " + opt_.name + " at " + path_ + " seed=" + std::to_string(o.seed) + " " + format_hub_faults(faults_));
}

CanHub::~CanHub() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    // What is still delayed or held goes out now: stopping the hub does not lose frames silently.
    release_due(INT64_MAX);
    if (held_) { Item it = held_->item; held_.reset(); forward(it); }
    // Give slow nodes up to 200 ms to take their backlog.
    for (int k = 0; k < 200; ++k) {
      flush_backlogs();
      size_t waiting = 0;
      for (const auto& c : clients_) waiting += c.backlog.size();
      if (waiting == 0) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    HubStats s = stats_;
    s.clients = clients_.size();
    note("exit " + format_hub_stats(s));
  }
  if (notes_) std::fclose(notes_);
  ::close(fd_);
  ::unlink(path_.c_str());
}

double CanHub::uniform() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }

void CanHub::note(const std::string& text) {
  if (!notes_) return;
  const int64_t t = can_log_now_us();
  std::fprintf(notes_, "(%010lld.%06lld) %s\n", static_cast<long long>(t / 1000000), static_cast<long long>(t % 1000000), text.c_str());
  std::fflush(notes_);
}

HubStats CanHub::stats() const {
  std::lock_guard<std::mutex> lock(mu_);
  HubStats s = stats_;
  s.clients = clients_.size();
  s.pending = queue_.size() + (held_ ? 1u : 0u);
  for (const auto& c : clients_) s.backlog += c.backlog.size();
  return s;
}

HubFaults CanHub::faults() const {
  std::lock_guard<std::mutex> lock(mu_);
  return faults_;
}

void CanHub::set_faults(const HubFaults& f) {
  std::lock_guard<std::mutex> lock(mu_);
  faults_ = f;
  note("set " + format_hub_faults(f));
}

void CanHub::register_sender(const std::string& sender) {
  if (sender.empty()) return;
  for (const auto& c : clients_)
    if (c.path == sender) return;
  clients_.push_back(Client{sender, {}});
  ++stats_.joined;
  note("join " + sender);
}

int CanHub::next_due_ms(int64_t now_us) const {
  int64_t next = INT64_MAX;
  if (!queue_.empty()) next = queue_.front().due_us;
  if (held_) next = std::min(next, held_->deadline_us);
  for (const auto& c : clients_)
    if (!c.backlog.empty()) next = std::min(next, now_us + 1000);  // retry in 1 ms
  if (next == INT64_MAX) return -1;
  const int64_t d = next - now_us;
  return d <= 0 ? 0 : static_cast<int>((d + 999) / 1000);
}

void CanHub::poll_once(int timeout_ms) {
  int wait_ms;
  {
    std::lock_guard<std::mutex> lock(mu_);
    const int due = next_due_ms(steady_us());
    wait_ms = due < 0 ? timeout_ms : std::min(due, timeout_ms);
  }
  pollfd p{fd_, POLLIN, 0};
  (void)::poll(&p, 1, wait_ms);
  std::lock_guard<std::mutex> lock(mu_);
  for (int k = 0; k < 1024; ++k) {
    char buf[512];
    sockaddr_un from{};
    socklen_t fromlen = sizeof from;
    const ssize_t n = ::recvfrom(fd_, buf, sizeof buf, MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&from), &fromlen);
    if (n < 0) {
      if (errno == EINTR) continue;
      break;
    }
    handle_datagram(buf, static_cast<size_t>(n), from, fromlen, steady_us());
  }
  flush_backlogs();
  release_due(steady_us());
}

void CanHub::run(const std::atomic<bool>& stop) {
  while (!stop.load()) poll_once(50);
}

void CanHub::handle_datagram(const char* buf, size_t n, const sockaddr_un& from, socklen_t fromlen, int64_t now_us) {
  const std::string sender = sender_path(from, fromlen);
  if (n > 0 && buf[0] == '!') {
    handle_control(std::string(buf + 1, n - 1), sender, from, fromlen);
    return;
  }
  size_t len = n;
  while (len && (buf[len - 1] == '\r' || buf[len - 1] == '\n')) --len;
  if (len == 0) {  // announce
    register_sender(sender);
    return;
  }
  Item it;
  if (!sg_slcan_decode(buf, len, &it.frame)) {
    ++stats_.malformed;
    note("malformed from " + (sender.empty() ? std::string("(unbound)") : sender) + ": \"" + printable(buf, n) + "\"");
    return;
  }
  register_sender(sender);
  ++stats_.received;
  it.line.assign(buf, len);
  it.line += '\r';
  it.corrupted = false;
  it.sender = sender;
  const double u_drop = uniform(), u_corrupt = uniform(), u_reorder = uniform();
  const uint64_t k = rng_();
  const std::string text(buf, len);
  if (u_drop < faults_.drop) {
    ++stats_.dropped;
    note("drop " + text);
    return;
  }
  if (u_corrupt < faults_.corrupt) {
    it.line[k % len] = '?';
    it.corrupted = true;
    ++stats_.corrupted;
    note("corrupt " + text + " -> " + it.line.substr(0, len));
  }
  it.due_us = now_us + static_cast<int64_t>(faults_.delay_ms) * 1000;
  if (faults_.delay_ms > 0) ++stats_.delayed;
  if (u_reorder < faults_.reorder && !held_) {
    note("hold " + text);
    held_ = Held{std::move(it), 0};
    held_->deadline_us = held_->item.due_us + static_cast<int64_t>(opt_.reorder_hold_ms) * 1000;
    return;
  }
  enqueue(std::move(it), now_us);
}

void CanHub::enqueue(Item item, int64_t /*now_us*/) {
  const int64_t due = item.due_us;
  queue_.push_back(std::move(item));
  if (held_) {
    Item h = std::move(held_->item);
    held_.reset();
    h.due_us = std::max(h.due_us, due);
    ++stats_.reordered;
    note("reorder " + h.line.substr(0, h.line.size() - 1) + " after " + queue_.back().line.substr(0, queue_.back().line.size() - 1));
    queue_.push_back(std::move(h));
  }
}

void CanHub::release_due(int64_t now_us) {
  while (!queue_.empty() && queue_.front().due_us <= now_us) {
    Item it = std::move(queue_.front());
    queue_.pop_front();
    forward(it);
  }
  if (held_ && held_->deadline_us <= now_us) {
    Item it = std::move(held_->item);
    held_.reset();
    note("release held " + it.line.substr(0, it.line.size() - 1) + " (no successor within " + std::to_string(opt_.reorder_hold_ms) + " ms)");
    forward(it);
  }
}

int CanHub::deliver(const std::string& path, const std::string& line) {
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::memcpy(a.sun_path, path.c_str(), std::min(path.size() + 1, sizeof a.sun_path - 1));
  const ssize_t r = ::sendto(fd_, line.data(), line.size(), MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&a), sizeof a);
  if (r == static_cast<ssize_t>(line.size())) return 1;
  if (r < 0 && (errno == EAGAIN || errno == ENOBUFS || errno == EINTR)) return 0;
  note("leave " + path + " (" + std::strerror(errno) + ")");
  return -1;
}

void CanHub::flush_backlogs() {
  for (size_t i = 0; i < clients_.size();) {
    Client& c = clients_[i];
    int r = 1;
    while (!c.backlog.empty() && (r = deliver(c.path, c.backlog.front())) == 1) {
      c.backlog.pop_front();
      ++stats_.deliveries;
    }
    if (r < 0) {
      ++stats_.left;
      clients_.erase(clients_.begin() + static_cast<long>(i));
    } else {
      ++i;
    }
  }
}

void CanHub::forward(const Item& it) {
  ++stats_.forwarded;
  for (size_t i = 0; i < clients_.size();) {
    Client& c = clients_[i];
    if (c.path == it.sender) { ++i; continue; }
    const int r = c.backlog.empty() ? deliver(c.path, it.line) : 0;
    if (r == 1) {
      ++stats_.deliveries;
    } else if (r == 0) {
      if (c.backlog.size() < kBacklogFrames) c.backlog.push_back(it.line);
      else ++stats_.queue_full;
    } else {
      ++stats_.left;
      clients_.erase(clients_.begin() + static_cast<long>(i));
      continue;
    }
    ++i;
  }
  if (log_ && !it.corrupted) log_->write(make_log_record(can_log_now_us(), opt_.name, it.frame));
}

void CanHub::handle_control(const std::string& cmd_in, const std::string& sender, const sockaddr_un& from, socklen_t fromlen) {
  ++stats_.control;
  std::string cmd = cmd_in;
  while (!cmd.empty() && (cmd.back() == '\n' || cmd.back() == '\r' || cmd.back() == ' ')) cmd.pop_back();
  std::istringstream in(cmd);
  std::string verb;
  in >> verb;
  std::string answer;
  if (verb == "bye") {
    for (size_t i = 0; i < clients_.size(); ++i)
      if (clients_[i].path == sender) {
        clients_.erase(clients_.begin() + static_cast<long>(i));
        ++stats_.left;
        note("leave " + sender + " (bye)");
        break;
      }
    return;
  } else if (verb == "stats") {
    HubStats s = stats_;
    s.clients = clients_.size();
    s.pending = queue_.size() + (held_ ? 1u : 0u);
    for (const auto& c : clients_) s.backlog += c.backlog.size();
    answer = "ok " + format_hub_stats(s);
  } else if (verb == "faults") {
    answer = "ok " + format_hub_faults(faults_);
  } else if (verb == "set") {
    HubFaults f = faults_;
    std::string kv, why;
    bool ok = true, any = false;
    while (ok && in >> kv) { any = true; ok = apply_hub_setting(kv, f, &why); }
    if (!any) { ok = false; why = "set needs KEY=VALUE (drop, corrupt, reorder, delay_ms)"; }
    if (ok) {
      faults_ = f;
      note("set " + format_hub_faults(f));
      answer = "ok " + format_hub_faults(f);
    } else {
      answer = "error " + why;
    }
  } else {
    answer = "error unknown command '" + verb + "' (stats, faults, set KEY=VALUE.., bye)";
  }
  if (!sender.empty())
    (void)::sendto(fd_, answer.data(), answer.size(), MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&from), fromlen);
}

}  // namespace softgrasp
