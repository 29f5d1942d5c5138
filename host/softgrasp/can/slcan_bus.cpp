// SLCAN backend (see slcan_bus.hpp).
#include "softgrasp/can/slcan_bus.hpp"

#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>

#include "softgrasp/common/error.hpp"
#include "softgrasp/serial/serial_port.hpp"
#include "softgrasp_fw/hand_protocol.h"
#include "softgrasp_fw/slcan.h"

namespace softgrasp {

namespace {

using Clock = std::chrono::steady_clock;

int ms_left(Clock::time_point deadline) {
  const auto d = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
  return d > 0 ? static_cast<int>(d) : 0;
}

constexpr size_t kMaxLine = 40;  // longest legal line: T + 8 + 1 + 16 + 4 (timestamp) = 30
constexpr int kAnswerTimeoutMs = 500;

class SlcanBus final : public CanBus {
 public:
  SlcanBus(std::unique_ptr<SerialPort> port, std::string url) : port_(std::move(port)), url_(std::move(url)) {}
  ~SlcanBus() override {
    static const uint8_t kClose[] = {'C', '\r'};
    (void)port_->write(kClose, sizeof kClose, 50);
  }

  // C, S<code>, O; throws InputError on refusal or silence.
  void init(long bitrate_bps) {
    port_->flush_input();
    // Two bare CRs end whatever half command the adapter may hold; C closes it if it was open.
    // Their answers (CR or BEL) do not matter.
    static const uint8_t kReset[] = {'\r', '\r', 'C', '\r'};
    if (port_->write(kReset, sizeof kReset, kAnswerTimeoutMs) != static_cast<long>(sizeof kReset))
      throw InputError(url_, "cannot write to the adapter on " + port_->name());
    drain_answers(100);
    port_->flush_input();
    const int code = slcan_bitrate_code(bitrate_bps);
    command("S" + std::to_string(code), "set the bit rate to " + std::to_string(bitrate_bps) + " bit/s");
    command("O", "open the CAN channel");
  }

  CanStatus send(const CanFrame& f, int timeout_ms) override {
    char line[SG_SLCAN_MAX_LINE];
    const size_t n = sg_slcan_encode(&f, line, sizeof line);
    if (n == 0) return CanStatus::kMalformed;
    const long w = port_->write(reinterpret_cast<const uint8_t*>(line), n, timeout_ms);
    if (w < 0) return CanStatus::kDown;
    if (w < static_cast<long>(n)) { ++stats_.tx_timeouts; return CanStatus::kTimeout; }
    ++stats_.tx_frames;
    return CanStatus::kOk;
  }

  CanStatus receive(CanFrame& f, int timeout_ms) override {
    const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
    for (;;) {
      Event e = next_event(f);
      if (e == Event::kFrame) { ++stats_.rx_frames; return CanStatus::kOk; }
      if (e == Event::kBad) return CanStatus::kMalformed;
      if (e == Event::kNone) {
        const int left = ms_left(deadline);
        const int r = fill(left);
        if (r < 0) return CanStatus::kDown;
        if (r == 0 && left <= 0) return CanStatus::kTimeout;
      }
      // kAck / kError: consumed, keep looking
    }
  }

  // The serial descriptor: readable when new bytes arrive. Lines already buffered here are not
  // signalled by it, so callers drain with receive(f, 0) after each wake-up.
  int poll_fd() const override { return port_->fd(); }
  const std::string& url() const override { return url_; }
  CanBusStats stats() const override { return stats_; }

 private:
  enum class Event { kNone, kFrame, kAck, kError, kBad };

  // Reads what is available: waits up to timeout_ms for the first byte, then takes what follows
  // without waiting long. Returns bytes read, or -1 when the port failed.
  int fill(int timeout_ms) {
    uint8_t buf[256];
    long n = port_->read(buf, 1, timeout_ms);
    if (n < 0) return -1;
    if (n == 0) return 0;
    long more = port_->read(buf + 1, sizeof buf - 1, 0);  // 0: take what is waiting, do not wait
    if (more < 0) return -1;
    n += more;
    rx_.append(reinterpret_cast<const char*>(buf), static_cast<size_t>(n));
    return static_cast<int>(n);
  }

  // Takes one event from the buffered bytes.
  Event next_event(CanFrame& f) {
    for (;;) {
      if (rx_.empty()) return Event::kNone;
      if (rx_[0] == '\a') {
        rx_.erase(0, 1);
        ++stats_.adapter_errors;
        return Event::kError;
      }
      size_t end = 0;
      while (end < rx_.size() && rx_[end] != '\r' && rx_[end] != '\n' && rx_[end] != '\a') ++end;
      if (end == rx_.size()) {
        if (rx_.size() > kMaxLine) {  // no terminator in sight: drop it as one malformed line
          rx_.clear();
          ++stats_.rx_malformed;
          return Event::kBad;
        }
        return Event::kNone;
      }
      const std::string line = rx_.substr(0, end);
      rx_.erase(0, rx_[end] == '\a' ? end : end + 1);
      if (line.empty() || line == "z" || line == "Z") return Event::kAck;
      if (line[0] == 't') {
        if (decode(line, f)) return Event::kFrame;
        ++stats_.rx_malformed;
        return Event::kBad;
      }
      if (line[0] == 'T' || line[0] == 'r' || line[0] == 'R') {
        ++stats_.rx_unsupported;
        return Event::kBad;
      }
      ++stats_.rx_malformed;
      return Event::kBad;
    }
  }

  // A t-line, optionally with the 4-hex-digit timestamp adapters append after Z1.
  static bool decode(const std::string& line, CanFrame& f) {
    if (sg_slcan_decode(line.data(), line.size(), &f)) return true;
    if (line.size() >= 9 && line[4] >= '0' && line[4] <= '8' && line.size() == 9u + 2u * static_cast<size_t>(line[4] - '0'))
      return sg_slcan_decode(line.data(), line.size() - 4, &f);
    return false;
  }

  // Reads answers for up to timeout_ms and discards them.
  void drain_answers(int timeout_ms) {
    const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
    while (ms_left(deadline) > 0 && fill(ms_left(deadline)) > 0) {}
    rx_.clear();
  }

  // Sends "<cmd>\r" and waits for CR (ok) or BEL (refused); frames in between are discarded.
  void command(const std::string& cmd, const std::string& what) {
    const std::string line = cmd + "\r";
    if (port_->write(reinterpret_cast<const uint8_t*>(line.data()), line.size(), kAnswerTimeoutMs) != static_cast<long>(line.size()))
      throw InputError(url_, "cannot write to the adapter on " + port_->name());
    const auto deadline = Clock::now() + std::chrono::milliseconds(kAnswerTimeoutMs);
    for (;;) {
      CanFrame f;
      const Event e = next_event(f);
      if (e == Event::kAck) return;
      if (e == Event::kError)
        throw InputError(url_, "the SLCAN adapter refused '" + cmd + "' (BEL) when asked to " + what +
                                   ": check the bit rate (S0..S8 = 10k..1M) and that no other program holds the adapter");
      if (e == Event::kNone) {
        const int left = ms_left(deadline);
        if (left <= 0 || fill(left) < 0)
          throw InputError(url_, "no answer from an SLCAN adapter on " + port_->name() + " to '" + cmd + "' within " +
                                     std::to_string(kAnswerTimeoutMs) + " ms: is it an SLCAN (Lawicel) adapter, e.g. a CANable with slcan firmware?");
      }
    }
  }

  std::unique_ptr<SerialPort> port_;
  std::string url_;
  std::string rx_;
  CanBusStats stats_;
};

}  // namespace

double slcan_nominal_rx_bps() {
  double bps = 0;
  sg_nominal_traffic(
      [](uint32_t dlc, uint32_t frames_per_s, bool from_host, void* ctx) {
        const double chars = from_host ? 2.0 : 6.0 + 2.0 * dlc;  // "z\r", or "tIIIL" + data + "\r"
        *static_cast<double*>(ctx) += frames_per_s * chars * 10.0;
      },
      &bps);
  return bps;
}

std::string slcan_capacity_warning(const SerialPortInfo& port, long baud) {
  if (port.transport == "usb" || port.usb_vid >= 0) return "";
  const double need = slcan_nominal_rx_bps(), have = static_cast<double>(baud);
  if (have >= need) return "";
  char b[400];
  std::snprintf(b, sizeof b,
                "%s is not a USB adapter: its serial line at %ld bit/s (8N1) carries %.0f %% of the %.0f kbit/s of SLCAN text "
                "the hand's nominal traffic needs, so frames will be lost; use a USB SLCAN adapter (CANable) or SocketCAN",
                port.name.c_str(), baud, 100.0 * have / need, need / 1e3);
  return b;
}

int slcan_bitrate_code(long bitrate_bps) {
  static const long kRates[] = {10000, 20000, 50000, 100000, 125000, 250000, 500000, 800000, 1000000};
  for (int i = 0; i < 9; ++i)
    if (kRates[i] == bitrate_bps) return i;
  return -1;
}

std::unique_ptr<CanBus> open_slcan_bus(std::unique_ptr<SerialPort> port, long bitrate_bps, const std::string& url) {
  if (slcan_bitrate_code(bitrate_bps) < 0) throw InputError(url, "bit rate " + std::to_string(bitrate_bps) + " has no SLCAN S-code");
  auto bus = std::make_unique<SlcanBus>(std::move(port), url);
  bus->init(bitrate_bps);
  return bus;
}

std::unique_ptr<CanBus> open_slcan_bus(const std::string& device, long bitrate_bps, const std::string& url) {
  SerialSettings s;
  s.baud = 115200;  // nominal on USB CDC adapters; a UART-attached adapter at 115200 8N1 is the common default
  std::unique_ptr<SerialPort> port;
  try {
    port = open_serial_port(device, s);
  } catch (const InputError& e) {
    throw InputError(url, e.what());
  }
  return open_slcan_bus(std::move(port), bitrate_bps, url);
}

}  // namespace softgrasp
