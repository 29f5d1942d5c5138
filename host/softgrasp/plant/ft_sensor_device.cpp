// Device side of the NETCANOEM-style F/T sensor; protocol and gauge model in ft_sensor_device.hpp.
#include "softgrasp/plant/ft_sensor_device.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace softgrasp::plant {

namespace {

constexpr uint8_t kMaxBaseId = 0x7F;        // 11-bit ID = base << 4 | op
constexpr uint8_t kAxes = 6;
constexpr uint8_t kCalibrations = 16;       // NETCANOEM: select calibration 0-15
constexpr uint8_t kDiagChannels = 8;
constexpr uint16_t kDiagMidScale = 0x8000;  // a healthy mid-scale ADC reading (16-bit)
constexpr uint8_t kDlcData = 8, kDlcDataB = 6, kDlcRow = 8, kDlcSerial = 8, kDlcCounts = 8;
constexpr uint8_t kDlcUnits = 2, kDlcSelectAck = 2, kDlcDiag = 3, kDlcVersion = 4;

// Nano25-like default scaling (see default_ft_params in the header).
constexpr double kForceDiag = 5000.0;       // force counts per gauge count
constexpr double kTorqueDiag = 120.0;       // torque counts per gauge count
constexpr uint32_t kCountsPerForce = 1000000u;
constexpr uint32_t kCountsPerTorque = 1000000u;
constexpr double kNoiseCounts = 2.0;

// Cross-talk of the default sensor: a fixed, diagonally dominant pattern (row sums of |x| <=
// 0.18), the kind of coupling a strain-gauge flexure has between neighbouring gauges.
constexpr double kCrossTalk[6][6] = {
    {0.00, 0.03, -0.05, 0.02, 0.06, -0.01},
    {-0.04, 0.00, 0.02, -0.07, 0.01, 0.03},
    {0.05, -0.02, 0.00, 0.01, -0.03, 0.04},
    {0.01, 0.06, -0.02, 0.00, 0.05, -0.03},
    {-0.06, 0.01, 0.04, 0.02, 0.00, 0.05},
    {0.02, -0.03, 0.01, -0.04, 0.03, 0.00}};
constexpr double kBiasCounts[6] = {120, -85, 300, -40, 65, -210};

void put_be16(uint8_t* p, uint16_t v) {
  p[0] = (uint8_t)(v >> 8);
  p[1] = (uint8_t)v;
}
void put_be32(uint8_t* p, uint32_t v) {
  p[0] = (uint8_t)(v >> 24);
  p[1] = (uint8_t)(v >> 16);
  p[2] = (uint8_t)(v >> 8);
  p[3] = (uint8_t)v;
}
void put_be_float(uint8_t* p, float f) {
  uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  put_be32(p, u);
}

sg_can_frame_t frame(uint8_t base, uint8_t op, uint8_t dlc) {
  sg_can_frame_t f;
  std::memset(&f, 0, sizeof f);
  f.id = sg_ft_id(base, op);
  f.dlc = dlc;
  return f;
}

}  // namespace

FtSensorParams default_ft_params(uint8_t base_id, uint64_t seed) {
  FtSensorParams p;
  p.base_id = base_id;
  for (int r = 0; r < 6; ++r) {
    const double s = r < 3 ? kForceDiag : kTorqueDiag;
    for (int c = 0; c < 6; ++c) p.M(r, c) = s * ((r == c ? 1.0 : 0.0) + kCrossTalk[r][c]);
  }
  p.counts_per_force = kCountsPerForce;
  p.counts_per_torque = kCountsPerTorque;
  for (int i = 0; i < 6; ++i) p.bias_counts[i] = kBiasCounts[i];
  p.noise_counts = kNoiseCounts;
  p.seed = seed;
  p.serial = "FT25-00" + std::to_string(base_id % 10);
  return p;
}

FtSensorDevice::FtSensorDevice(const FtSensorParams& p) : p_(p), base_(p.base_id), rng_(p.seed) {
  if (p.base_id > kMaxBaseId) throw std::invalid_argument("FtSensorDevice: base_id must be 0..0x7F");
  if (p.counts_per_force == 0 || p.counts_per_torque == 0)
    throw std::invalid_argument("FtSensorDevice: counts per force/torque must be > 0");
  M_f_ = p.M.cast<float>();
  const Matrix6d Mr = M_f_.cast<double>();
  Eigen::FullPivLU<Matrix6d> lu(Mr);
  if (!lu.isInvertible() || !M_f_.allFinite())
    throw std::invalid_argument("FtSensorDevice: the calibration matrix must be finite and invertible");
  M_inv_ = lu.inverse();
  if (p.noise_counts < 0) throw std::invalid_argument("FtSensorDevice: noise_counts must be >= 0");
}

Vector6d FtSensorDevice::ideal_gauges() const {
  Vector6d scaled;
  for (int i = 0; i < 3; ++i) scaled[i] = wrench_S_[i] * (double)p_.counts_per_force;
  for (int i = 3; i < 6; ++i) scaled[i] = wrench_S_[i] * (double)p_.counts_per_torque;
  Vector6d g = M_inv_ * scaled;
  for (int i = 0; i < 6; ++i) g[i] += p_.bias_counts[i];
  return g;
}

std::array<int16_t, 6> FtSensorDevice::sample_gauges(bool* saturated) {
  const Vector6d g = ideal_gauges();
  std::array<int16_t, 6> out{};
  bool sat = false;
  constexpr double lo = std::numeric_limits<int16_t>::min(), hi = std::numeric_limits<int16_t>::max();
  for (int i = 0; i < 6; ++i) {
    double v = g[i];
    if (p_.noise_counts > 0) v += p_.noise_counts * noise_(rng_);
    v = std::round(v);
    if (!(v >= lo)) { v = lo; sat = true; }  // also catches NaN from a non-finite wrench
    if (v > hi) { v = hi; sat = true; }
    out[i] = (int16_t)v;
  }
  if (saturated) *saturated = sat;
  return out;
}

int FtSensorDevice::on_frame(const sg_can_frame_t& f, std::vector<sg_can_frame_t>& out) {
  if (f.id > 0x7FFu || (f.id >> 4) != base_) return 0;
  counters_.frames_seen++;
  if (silent_) { counters_.ignored++; return 0; }
  const uint8_t op = (uint8_t)(f.id & 0xFu);
  const uint8_t* d = f.data;
  const size_t before = out.size();
  auto ignore = [&]() { counters_.ignored++; return 0; };
  switch (op) {
    case SG_FT_OP_DATA_A: {
      if (f.dlc != 0) return ignore();  // also our own DLC 8 answer seen on the bus
      counters_.data_requests++;
      bool sat = false;
      const std::array<int16_t, 6> g = sample_gauges(&sat);
      uint16_t status = status_;
      if (watchdog_pending_) { status |= SG_FT_STATUS_WATCHDOG; watchdog_pending_ = false; }
      if (sat) { status |= p_.saturation_status; counters_.saturated_samples++; }
      sg_can_frame_t a = frame(base_, SG_FT_OP_DATA_A, kDlcData);
      put_be16(a.data, status);
      put_be16(a.data + 2, (uint16_t)g[0]);
      put_be16(a.data + 4, (uint16_t)g[2]);
      put_be16(a.data + 6, (uint16_t)g[4]);
      sg_can_frame_t b = frame(base_, SG_FT_OP_DATA_B, kDlcDataB);
      put_be16(b.data, (uint16_t)g[1]);
      put_be16(b.data + 2, (uint16_t)g[3]);
      put_be16(b.data + 4, (uint16_t)g[5]);
      out.push_back(a);
      out.push_back(b);
      break;
    }
    case SG_FT_OP_CAL_ROW: {
      if (f.dlc != 1 || d[0] >= kAxes) return ignore();
      const int r = d[0];
      for (uint8_t k = 0; k < 3; ++k) {
        sg_can_frame_t a = frame(base_, (uint8_t)(SG_FT_OP_CAL_ROW + k), kDlcRow);
        put_be_float(a.data, M_f_(r, 2 * k));
        put_be_float(a.data + 4, M_f_(r, 2 * k + 1));
        out.push_back(a);
      }
      break;
    }
    case SG_FT_OP_SERIAL: {
      if (f.dlc != 0) return ignore();
      sg_can_frame_t a = frame(base_, SG_FT_OP_SERIAL, kDlcSerial);
      for (size_t i = 0; i < kDlcSerial && i < p_.serial.size(); ++i) a.data[i] = (uint8_t)p_.serial[i];
      out.push_back(a);
      break;
    }
    case SG_FT_OP_SELECT_CAL: {
      if (f.dlc != 1 || d[0] >= kCalibrations) return ignore();
      cal_index_ = d[0];
      sg_can_frame_t a = frame(base_, SG_FT_OP_SELECT_CAL, kDlcSelectAck);
      a.data[0] = cal_index_;
      out.push_back(a);
      break;
    }
    case SG_FT_OP_COUNTS: {
      if (f.dlc != 0) return ignore();
      sg_can_frame_t a = frame(base_, SG_FT_OP_COUNTS, kDlcCounts);
      put_be32(a.data, p_.counts_per_force);
      put_be32(a.data + 4, p_.counts_per_torque);
      out.push_back(a);
      break;
    }
    case SG_FT_OP_UNITS: {
      if (f.dlc != 0) return ignore();
      sg_can_frame_t a = frame(base_, SG_FT_OP_UNITS, kDlcUnits);
      a.data[0] = SG_FT_UNIT_FORCE_N;
      a.data[1] = SG_FT_UNIT_TORQUE_NM;
      out.push_back(a);
      break;
    }
    case SG_FT_OP_DIAG_ADC: {
      if (f.dlc != 1 || d[0] >= kDiagChannels) return ignore();
      sg_can_frame_t a = frame(base_, SG_FT_OP_DIAG_ADC, kDlcDiag);
      a.data[0] = d[0];
      put_be16(a.data + 1, kDiagMidScale);
      out.push_back(a);
      break;
    }
    case SG_FT_OP_RESET:
      if (f.dlc != 0) return ignore();
      status_ = 0;
      watchdog_pending_ = true;  // the rebooted sensor reports its (watchdog) reset once
      counters_.resets++;
      break;
    case SG_FT_OP_SET_BASE:
      if (f.dlc != 1 || d[0] > kMaxBaseId) return ignore();
      base_ = d[0];
      break;
    case SG_FT_OP_SET_BAUD:
      // NETCANOEM: divisor 0 = 2 M, 1 = 1 M, 3 = 500 k, 7 = 250 k
      if (f.dlc != 1 || (d[0] != 0 && d[0] != 1 && d[0] != 3 && d[0] != 7)) return ignore();
      baud_div_ = d[0];
      break;
    case SG_FT_OP_VERSION: {
      if (f.dlc != 0) return ignore();
      sg_can_frame_t a = frame(base_, SG_FT_OP_VERSION, kDlcVersion);
      a.data[0] = p_.version_major;
      a.data[1] = p_.version_minor;
      put_be16(a.data + 2, p_.version_build);
      out.push_back(a);
      break;
    }
    default:
      return ignore();  // 0x1, 0x3, 0x4 are answers only; 0xA, 0xB unused
  }
  counters_.requests++;
  return (int)(out.size() - before);
}

}  // namespace softgrasp::plant
