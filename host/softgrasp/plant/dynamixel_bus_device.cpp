// Device side of one Dynamixel Protocol 1.0 bus; rules in dynamixel_bus_device.hpp.
#include "softgrasp/plant/dynamixel_bus_device.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace softgrasp::plant {

namespace {
constexpr uint8_t kMaxId = 253;        // e-manual: IDs 0..253 (254 = broadcast)
constexpr uint8_t kMinLen = 2;         // LEN = params + 2 (Protocol 1.0)
constexpr uint8_t kReturnPingOnly = 0; // status return level values (e-manual, addr 16)
constexpr uint8_t kReturnRead = 1;

uint8_t checksum(uint8_t id, uint8_t len, uint8_t instr_or_err, const uint8_t* p, size_t n) {
  unsigned s = (unsigned)id + len + instr_or_err;
  for (size_t i = 0; i < n; ++i) s += p[i];
  return (uint8_t)(~s & 0xFFu);
}

// Does a servo at this status return level answer this instruction?
bool answers(uint8_t level, uint8_t instr) {
  if (instr == SG_DXL_INST_PING) return true;
  if (level == kReturnPingOnly) return false;
  if (level == kReturnRead) return instr == SG_DXL_INST_READ;
  return true;
}
}  // namespace

std::vector<uint8_t> dxl_status_packet(uint8_t id, uint8_t err, const uint8_t* params, size_t n) {
  std::vector<uint8_t> b;
  b.reserve(n + 6);
  const uint8_t len = (uint8_t)(n + kMinLen);
  b.push_back(SG_DXL_HEADER);
  b.push_back(SG_DXL_HEADER);
  b.push_back(id);
  b.push_back(len);
  b.push_back(err);
  b.insert(b.end(), params, params + n);
  b.push_back(checksum(id, len, err, params, n));
  return b;
}

DynamixelBusDevice::DynamixelBusDevice(double baud_bps) : baud_bps_(baud_bps) {
  if (!(baud_bps > 0)) throw std::invalid_argument("DynamixelBusDevice: baud rate must be > 0 bit/s");
  params_.reserve(256);
}

Ax12Servo& DynamixelBusDevice::add_servo(uint8_t id, const Ax12Params& params) {
  if (id > kMaxId)
    throw std::invalid_argument("DynamixelBusDevice: servo ID " + std::to_string(id) + " out of 0..253");
  if (servo(id))
    throw std::invalid_argument("DynamixelBusDevice: servo ID " + std::to_string(id) + " already on this bus");
  servos_.push_back(std::make_unique<Ax12Servo>(id, params));
  return *servos_.back();
}

Ax12Servo* DynamixelBusDevice::servo(uint8_t id) {
  for (auto& s : servos_)
    if (s->id() == id) return s.get();
  return nullptr;
}

const Ax12Servo* DynamixelBusDevice::servo(uint8_t id) const {
  for (const auto& s : servos_)
    if (s->id() == id) return s.get();
  return nullptr;
}

void DynamixelBusDevice::reset_parser() {
  st_ = St::kHdr1;
  params_.clear();
}

void DynamixelBusDevice::feed(const uint8_t* bytes, size_t n, double now_s) {
  counters_.bytes += n;
  for (size_t i = 0; i < n; ++i) {
    const uint8_t b = bytes[i];
    switch (st_) {
      case St::kHdr1:
        if (b == SG_DXL_HEADER) st_ = St::kHdr2;
        else counters_.skipped_bytes++;
        break;
      case St::kHdr2:
        if (b == SG_DXL_HEADER) st_ = St::kId;
        else { counters_.skipped_bytes += 2; st_ = St::kHdr1; }
        break;
      case St::kId:
        if (b == SG_DXL_HEADER) { counters_.skipped_bytes++; break; }  // FF FF FF ...: still a header
        id_ = b;
        st_ = St::kLen;
        break;
      case St::kLen:
        if (b < kMinLen) {
          counters_.bad_length++;
          counters_.bad_packets++;
          reset_parser();
          break;
        }
        len_ = b;
        st_ = St::kInstr;
        break;
      case St::kInstr:
        instr_ = b;
        sum_ = (uint8_t)(id_ + len_ + instr_);
        params_.clear();
        st_ = len_ == kMinLen ? St::kChk : St::kParams;
        break;
      case St::kParams:
        params_.push_back(b);
        sum_ = (uint8_t)(sum_ + b);
        if (params_.size() + kMinLen == len_) st_ = St::kChk;
        break;
      case St::kChk: {
        st_ = St::kHdr1;
        if (b != (uint8_t)(~sum_ & 0xFFu)) {
          counters_.bad_checksum++;
          counters_.bad_packets++;
          on_bad_checksum(id_, instr_, now_s);
        } else {
          counters_.packets++;
          on_packet(id_, instr_, params_.data(), params_.size(), now_s);
        }
        params_.clear();
        break;
      }
    }
  }
}

void DynamixelBusDevice::reply(Ax12Servo& s, uint8_t id, uint8_t instr, uint8_t err, const uint8_t* params, size_t n,
                               double now_s) {
  // Level and delay as the table holds them after the instruction executed (a write of the
  // return delay is already in force for its own status packet); the status carries the ID
  // the instruction addressed (a write of a new ID or a factory reset answers the master under
  // the ID it used).
  if (!answers(s.status_return_level(), instr)) return;
  TimedReply r;
  r.send_at_s = now_s + s.return_delay_s();
  r.id = id;
  r.bytes = dxl_status_packet(id, (uint8_t)(s.status_error() | err), params, n);
  queue_.push_back(std::move(r));
  counters_.replies++;
}

void DynamixelBusDevice::on_bad_checksum(uint8_t id, uint8_t instr, double now_s) {
  if (id == SG_DXL_BROADCAST_ID) return;  // broadcast: never a status packet
  Ax12Servo* s = servo(id);
  if (!s) return;
  reply(*s, id, instr, SG_DXL_ERR_CHECKSUM, nullptr, 0, now_s);
}

void DynamixelBusDevice::on_packet(uint8_t id, uint8_t instr, const uint8_t* p, size_t n, double now_s) {
  if (instr == SG_DXL_INST_SYNC_WRITE) {
    counters_.sync_writes++;
    // params: addr, L, then [id, data(L)] per servo; a malformed one is dropped (no reply).
    if (id != SG_DXL_BROADCAST_ID || n < 2 || p[1] == 0 || (n - 2) % ((size_t)p[1] + 1) != 0) {
      counters_.instruction_errors++;
      return;
    }
    SyncWriteEvent ev;
    ev.t_s = now_s;
    ev.addr = p[0];
    ev.len = p[1];
    for (size_t k = 2; k < n; k += (size_t)ev.len + 1) {
      ev.ids.push_back(p[k]);
      if (Ax12Servo* s = servo(p[k])) s->write(ev.addr, p + k + 1, ev.len);
    }
    if (sync_keep_ > 0) {
      if (sync_times_.size() >= sync_keep_) sync_times_.erase(sync_times_.begin(), sync_times_.begin() + (long)(sync_times_.size() - sync_keep_ + 1));
      sync_times_.push_back(now_s);
    }
    if (sync_hook_) sync_hook_(ev);
    return;
  }

  std::vector<Ax12Servo*> targets;
  const bool broadcast = id == SG_DXL_BROADCAST_ID;
  if (broadcast) {
    for (auto& s : servos_) targets.push_back(s.get());
  } else if (Ax12Servo* s = servo(id)) {
    targets.push_back(s);
  } else {
    counters_.not_for_us++;
  }

  switch (instr) {
    case SG_DXL_INST_PING: counters_.pings++; break;
    case SG_DXL_INST_READ: counters_.reads++; break;
    case SG_DXL_INST_WRITE: counters_.writes++; break;
    case SG_DXL_INST_REG_WRITE: counters_.reg_writes++; break;
    case SG_DXL_INST_ACTION: counters_.actions++; break;
    case SG_DXL_INST_RESET: counters_.resets++; break;
    default: break;
  }

  for (Ax12Servo* s : targets) {
    uint8_t err = 0;
    uint8_t out[kAxTableSize];
    size_t n_out = 0;
    switch (instr) {
      case SG_DXL_INST_PING:
        if (n != 0) err = SG_DXL_ERR_INSTRUCTION;
        break;
      case SG_DXL_INST_READ:
        if (n != 2) { err = SG_DXL_ERR_INSTRUCTION; break; }
        err = s->read(p[0], p[1], out);
        if (!err) n_out = p[1];
        break;
      case SG_DXL_INST_WRITE:
        if (n < 2) { err = SG_DXL_ERR_INSTRUCTION; break; }
        err = s->write(p[0], p + 1, n - 1);
        break;
      case SG_DXL_INST_REG_WRITE:
        if (n < 2) { err = SG_DXL_ERR_INSTRUCTION; break; }
        err = s->reg_write(p[0], p + 1, n - 1);
        break;
      case SG_DXL_INST_ACTION:
        if (n != 0) { err = SG_DXL_ERR_INSTRUCTION; break; }
        // A broadcast ACTION is the usual one; a servo with nothing registered just ignores it.
        if (broadcast && s->byte(kAxAddrRegistered) == 0) break;
        err = s->action();
        break;
      case SG_DXL_INST_RESET:
        if (n != 0) { err = SG_DXL_ERR_INSTRUCTION; break; }
        s->factory_reset();
        break;
      default:
        err = SG_DXL_ERR_INSTRUCTION;  // e-manual: undefined instruction
        break;
    }
    if (err & SG_DXL_ERR_INSTRUCTION) counters_.instruction_errors++;
    if (!broadcast) reply(*s, id, instr, err, out, n_out, now_s);
  }
}

std::vector<TimedReply> DynamixelBusDevice::take_replies() {
  std::vector<TimedReply> out;
  out.swap(queue_);
  return out;
}

std::vector<TimedReply> DynamixelBusDevice::take_due_replies(double now_s) {
  std::vector<TimedReply> due, keep;
  for (auto& r : queue_) (r.send_at_s <= now_s ? due : keep).push_back(std::move(r));
  queue_.swap(keep);
  return due;
}

}  // namespace softgrasp::plant
