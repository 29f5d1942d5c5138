#pragma once
// One 6-axis force/torque sensor as the DEVICE on CAN, ATI NETCANOEM style
// (ATI's NETCANOEM CAN interface; opcodes SG_FT_OP_* from the
// firmware's softgrasp_fw/ft_sensor.h, the one list of them). 11-bit ID = (base << 4) | opcode,
// payloads big-endian. Requests and answers (request DLC -> answer frames):
//   0x0 DATA        DLC 0 -> ID|0 DLC 8: status u16, SG0, SG2, SG4;  ID|1 DLC 6: SG1, SG3, SG5
//   0x2 CAL_ROW     DLC 1 (axis 0..5) -> ID|2, ID|3, ID|4, DLC 8: row `axis` of M, 2 float32 each
//   0x5 SERIAL      DLC 0 -> ID|5 DLC 8: 8 ASCII bytes
//   0x6 SELECT_CAL  DLC 1 (0..15) -> ID|6 DLC 2: the index selected, a 0 byte (an acknowledge
//                   whose DLC differs from the request's, so no device mistakes it for one)
//   0x7 COUNTS      DLC 0 -> ID|7 DLC 8: counts-per-force u32, counts-per-torque u32
//   0x8 UNITS       DLC 0 -> ID|8 DLC 2: force unit 2 (N), torque unit 3 (N m)
//   0x9 DIAG_ADC    DLC 1 (channel 0..7) -> ID|9 DLC 3: channel, reading u16 (a fixed healthy
//                   mid-scale value per channel; the model has no analog front end)
//   0xC RESET       DLC 0 -> no answer; status cleared, then the watchdog bit (0) reported once
//                   in the next data answer (read-to-clear), as a sensor that rebooted does
//   0xD SET_BASE    DLC 1 (0..0x7F) -> no answer; the sensor answers on the new base at once
//   0xE SET_BAUD    DLC 1 (0, 1, 3, 7) -> no answer; stored (the sim bus has no bit timing)
//   0xF VERSION     DLC 0 -> ID|F DLC 4: major, minor, build u16
// A request with any other DLC, an out-of-range argument, or a frame this sensor itself sends
// (answers use DLCs no request has) gets no answer. Silent mode answers nothing.
//
// Gauges from the true wrench w_S (sensor frame, Fx Fy Fz [N] Tx Ty Tz [N m]):
//   SG = sat_int16( round( M^-1 [F cpf; T cpt] ) + bias + round(N(0, noise^2)) )
// so that the consumer's  w = M SG / (cpf | cpt)  returns w_S + M (bias + noise + rounding)/cpu.
// M is reported as float32 and the device inverts exactly the float32 values it reports.
// Saturation at the int16 range: the protocol defines no "gauge saturated" status bit (bits 1-7
// are ADC/DAC, ground, supply, calibration, EEPROM faults), so by default the counts clip
// silently; FtSensorParams::saturation_status makes the device OR a chosen word into the status
// of a saturated sample (e.g. bit 1 | bit 15, "ADC check out of range", which the firmware
// treats as a fault and discards).
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

extern "C" {
#include "softgrasp_fw/ft_sensor.h"
#include "softgrasp_fw/hand_protocol.h"
}

namespace softgrasp::plant {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

struct FtSensorParams {
  uint8_t base_id = 1;                 ///< 0..0x7F
  /// Calibration matrix (gauge counts -> force/torque counts), reported as float32.
  /// Default (default_ft_params): diag(5000 x3, 120 x3) (I + X), X a fixed cross-talk pattern
  /// with |x| <= 0.07, row sums <= 0.18 (cond(I + X) = 1.14); see ft_sensor_device.cpp.
  Matrix6d M = Matrix6d::Identity();
  uint32_t counts_per_force = 1000000;  ///< counts per N
  uint32_t counts_per_torque = 1000000; ///< counts per N m
  std::array<double, 6> bias_counts{};  ///< constant gauge offsets [counts]
  double noise_counts = 0;              ///< std dev of the Gaussian gauge noise [counts]
  uint64_t seed = 1;
  std::string serial = "FT25-001";      ///< 8 ASCII bytes (padded with NUL / truncated)
  uint8_t version_major = 1, version_minor = 0;
  uint16_t version_build = 1;
  uint16_t saturation_status = 0;       ///< ORed into the status of a sample with a clipped gauge
};

/// The Nano25-like default: +-125 N and +-3 N m on the diagonal each map to 25 000 gauge
/// counts (76 % of int16, leaving room for cross-talk, bias and noise): cpf / 5000 = 200
/// counts/N, cpt / 120 = 8333 counts/(N m); resolution (one count) 5 mN and 0.12 mN m;
/// bias +-(40..300) counts, noise 2 counts (~10 mN), both seeded/fixed. Quantisation (each gauge
/// rounded by <= 0.5 count): |w_r - w_true_r| <= 0.5 sum_c |M_rc| / cpu_r = 2.95 mN / 70.8 uN m.
FtSensorParams default_ft_params(uint8_t base_id, uint64_t seed = 1);

struct FtSensorCounters {
  uint64_t frames_seen = 0;    ///< frames in this sensor's ID range
  uint64_t requests = 0;       ///< requests answered or executed
  uint64_t data_requests = 0;
  uint64_t ignored = 0;        ///< wrong DLC / bad argument / own answers / silent
  uint64_t resets = 0;
  uint64_t saturated_samples = 0;
};

class FtSensorDevice {
 public:
  explicit FtSensorDevice(const FtSensorParams& p);

  /// The true wrench now, sensor frame: Fx Fy Fz [N], Tx Ty Tz [N m].
  void set_wrench(const Vector6d& w_S) { wrench_S_ = w_S; }
  const Vector6d& wrench() const { return wrench_S_; }

  /// One frame heard on the bus. Appends the answer frames (0..3) to `out`; returns how many.
  /// Returns 0 for frames outside this sensor's ID range.
  int on_frame(const sg_can_frame_t& f, std::vector<sg_can_frame_t>& out);

  /// A new sample of the gauges for the current wrench (noise drawn; as answered to 0x0).
  /// *saturated is set when any gauge clipped.
  std::array<int16_t, 6> sample_gauges(bool* saturated = nullptr);
  /// The gauge values without noise or rounding (M^-1 [F cpf; T cpt] + bias).
  Vector6d ideal_gauges() const;

  /// Status bits reported in every data answer (e.g. SG_FT_STATUS_CAN_ERROR | ANY_ERROR for a
  /// fault test); a reset (0xC) clears them.
  void set_status_bits(uint16_t bits) { status_ = bits; }
  uint16_t status_bits() const { return status_; }
  /// Silent: the sensor answers nothing (a dead node).
  void set_silent(bool s) { silent_ = s; }
  bool silent() const { return silent_; }

  uint8_t base_id() const { return base_; }
  uint8_t selected_calibration() const { return cal_index_; }
  uint8_t baud_divisor() const { return baud_div_; }
  const FtSensorParams& params() const { return p_; }
  /// The matrix as reported (float32 values).
  const Eigen::Matrix<float, 6, 6>& reported_matrix() const { return M_f_; }
  const FtSensorCounters& counters() const { return counters_; }

 private:
  FtSensorParams p_;
  Eigen::Matrix<float, 6, 6> M_f_;
  Matrix6d M_inv_;  ///< inverse of the float32 matrix, in double
  Vector6d wrench_S_ = Vector6d::Zero();
  uint8_t base_;
  uint8_t cal_index_ = 0, baud_div_ = 1;
  uint16_t status_ = 0;
  bool watchdog_pending_ = false;
  bool silent_ = false;
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_{0.0, 1.0};
  FtSensorCounters counters_;
};

}  // namespace softgrasp::plant
