// The hub of a simulated CAN bus (sim_bus.hpp): binds DIR/NAME.hub and behaves like the wire.
// Every node it hears from (an empty datagram, or its first valid frame) is registered; each
// frame is forwarded to every other registered node (no echo to the sender, as on CAN); a node
// that has gone (its socket path refuses) is dropped from the list. The kernel queues only
// net.unix.max_dgram_qlen (often 10) datagrams per socket, far fewer than a SocketCAN socket
// buffers, so frames a node's queue cannot take yet wait in a per-node backlog (in order, retried
// every millisecond); only when that backlog holds kBacklogFrames does the node miss frames
// (counted as queue_full): one slow node never stalls the bus.
//
// Faults, for tests of everything above the bus, drawn from one seeded generator
// (std::mt19937_64 seeded with `seed`) so a run is repeatable. For every valid frame received
// the hub draws, in this order, u_drop, u_corrupt, u_reorder (each (g() >> 11) * 2^-53, uniform
// in [0, 1)) and one raw 64-bit word k, whatever the settings, then:
//   drop     u_drop < drop: the frame is lost for every node.
//   corrupt  u_corrupt < corrupt: character k mod L of the L-character SLCAN line (CR excluded)
//            is replaced by '?', so every receiver gets a line it must reject as malformed
//            (a real controller would discard it on the CRC; here the receiver's rejection is
//            what is under test). Corrupted frames are not in the candump log.
//   delay    every frame is held delay_ms before it goes out (order kept).
//   reorder  u_reorder < reorder and no frame is being held: the frame is held back and goes out
//            right after the next frame (counted as reordered then); a held frame with no
//            successor within reorder_hold_ms after its due time goes out alone.
// Every forwarded, uncorrupted frame is written to the candump log (interface name = bus name),
// every fault, join, leave and malformed datagram to the faults file as one text line.
//
// Control datagrams (text, first byte '!'; sim_hub_control() sends them), answered to the
// sender in one line:
//   !stats                       -> "ok received=.. forwarded=.. ..." (format_hub_stats)
//   !faults                      -> "ok drop=.. corrupt=.. reorder=.. delay_ms=.."
//   !set KEY=VALUE [KEY=VALUE..] -> new settings (keys drop, corrupt, reorder: probability
//                                   0..1; delay_ms: 0..10000) or "error ..."
//   !bye                         -> (no answer) the sender leaves the bus
#pragma once

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <sys/socket.h>
#include <sys/un.h>

#include "softgrasp/can/can_bus.hpp"
#include "softgrasp/can/can_log.hpp"

namespace softgrasp {

struct HubFaults {
  double drop = 0.0;     // probability
  double corrupt = 0.0;  // probability
  double reorder = 0.0;  // probability
  int delay_ms = 0;      // [ms]
};

struct HubOptions {
  std::string name;                // bus name
  std::string dir;                 // "" = sim_bus_default_dir()
  HubFaults faults;
  uint64_t seed = 1;
  std::string log_path;            // candump log of forwarded frames, "" = none
  std::string faults_path;         // "" = log_path with ".log" replaced by ".faults" (none without a log)
  int reorder_hold_ms = 200;       // [ms]
};

struct HubStats {
  uint64_t received = 0;    // valid frames from nodes
  uint64_t forwarded = 0;   // frames sent on to the other nodes (including corrupted ones)
  uint64_t deliveries = 0;  // datagrams delivered (frames x receivers)
  uint64_t dropped = 0;
  uint64_t corrupted = 0;
  uint64_t delayed = 0;
  uint64_t reordered = 0;
  uint64_t malformed = 0;   // datagrams that were neither a frame, an announce nor a control
  uint64_t control = 0;     // control datagrams handled
  uint64_t queue_full = 0;  // deliveries lost because a node's backlog was full
  uint64_t joined = 0;
  uint64_t left = 0;
  uint64_t clients = 0;     // registered now
  uint64_t pending = 0;     // frames delayed or held, not yet forwarded
  uint64_t backlog = 0;     // deliveries waiting for room in a node's socket queue
};

// "received=.. forwarded=.. deliveries=.. dropped=.. corrupted=.. delayed=.. reordered=..
//  malformed=.. control=.. queue_full=.. joined=.. left=.. clients=.. pending=.."
std::string format_hub_stats(const HubStats& s);
std::string format_hub_faults(const HubFaults& f);
// Applies one KEY=VALUE; false with the reason in *why.
bool apply_hub_setting(const std::string& kv, HubFaults& f, std::string* why);

class CanHub {
 public:
  static constexpr size_t kBacklogFrames = 4096;  // per node
  // Binds the hub socket (refusing when a live hub already owns it) and opens the logs;
  // throws InputError naming the bus, path or option.
  explicit CanHub(const HubOptions& o);
  ~CanHub();
  CanHub(const CanHub&) = delete;
  CanHub& operator=(const CanHub&) = delete;

  // Waits up to timeout_ms for datagrams, handles every waiting one and forwards the frames that
  // are due. Never throws; thread-safe against the accessors below.
  void poll_once(int timeout_ms);
  // poll_once until stop becomes true (checked at least every 50 ms).
  void run(const std::atomic<bool>& stop);

  HubStats stats() const;
  HubFaults faults() const;
  void set_faults(const HubFaults& f);
  const std::string& path() const { return path_; }
  const std::string& name() const { return opt_.name; }

 private:
  struct Item {
    std::string line;  // SLCAN line including CR (possibly corrupted)
    CanFrame frame;
    bool corrupted;
    std::string sender;
    int64_t due_us;    // steady clock
  };
  struct Held {
    Item item;
    int64_t deadline_us;
  };

  void handle_datagram(const char* buf, size_t n, const sockaddr_un& from, socklen_t fromlen, int64_t now_us);
  void handle_control(const std::string& cmd, const std::string& sender, const sockaddr_un& from, socklen_t fromlen);
  void register_sender(const std::string& sender);
  void enqueue(Item item, int64_t now_us);
  void release_due(int64_t now_us);
  void forward(const Item& item);
  // Sends what waits in the nodes' backlogs; drops nodes that have gone.
  void flush_backlogs();
  // 1 delivered, 0 queue full, -1 node gone.
  int deliver(const std::string& path, const std::string& line);
  int next_due_ms(int64_t now_us) const;
  void note(const std::string& text);
  double uniform();

  HubOptions opt_;
  std::string path_;
  int fd_ = -1;
  mutable std::mutex mu_;
  HubFaults faults_;
  HubStats stats_;
  std::mt19937_64 rng_;
  struct Client {
    std::string path;
    std::deque<std::string> backlog;
  };
  std::vector<Client> clients_;
  std::deque<Item> queue_;
  std::optional<Held> held_;
  std::unique_ptr<CandumpWriter> log_;
  std::FILE* notes_ = nullptr;
};

}  // namespace softgrasp
