// Tests for plant/ft_sensor_device: answer frames compared byte for byte with frames written out
// by hand from the NETCANOEM-style protocol (IDs base << 4 | op, big-endian int16 gauges, float32
// calibration rows, u32 counts, units 2/3), requests with a wrong DLC / bad argument / another
// base / the device's own answers left unanswered, reset (status cleared, watchdog reported
// once), base and baud changes, silence; the gauge model: a known wrench through the matrix and
// counts read over CAN reproduces itself within the quantisation bound derived from M, the
// Nano25 range fits int16 with margin, saturation, bias and seeded noise statistics; and the
// firmware's own F/T driver (ft_sensor.c) against the device end to end, including its reset
// on the CAN-error bit.
#include "sg_test.hpp"

#include <cstring>

#include "softgrasp/plant/ft_sensor_device.hpp"

using namespace softgrasp::plant;
using Frames = std::vector<sg_can_frame_t>;

namespace {

sg_can_frame_t req(uint16_t id, std::vector<uint8_t> data = {}) {
  sg_can_frame_t f;
  std::memset(&f, 0, sizeof f);
  f.id = id;
  f.dlc = (uint8_t)data.size();
  std::copy(data.begin(), data.end(), f.data);
  return f;
}

Frames ask(FtSensorDevice& d, const sg_can_frame_t& f) {
  Frames out;
  const int n = d.on_frame(f, out);
  assert_int_equal(n, (int)out.size());
  return out;
}

void assert_frame(const sg_can_frame_t& f, uint16_t id, std::vector<uint8_t> data) {
  assert_int_equal(f.id, id);
  assert_int_equal(f.dlc, data.size());
  for (size_t i = 0; i < data.size(); ++i)
    if (f.data[i] != data[i]) fail_msg("frame 0x%03X byte %zu: got 0x%02X, want 0x%02X", id, i, f.data[i], data[i]);
}

int16_t be16s(const uint8_t* p) { return (int16_t)(uint16_t)((p[0] << 8) | p[1]); }
uint32_t be32(const uint8_t* p) { return ((uint32_t)p[0] << 24) | ((uint32_t)p[1] << 16) | ((uint32_t)p[2] << 8) | p[3]; }
float be_float(const uint8_t* p) {
  const uint32_t u = be32(p);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

// A plain sensor for the byte tests: diagonal M (5000 for forces, 120 for torques), 1e6 counts
// per unit, no bias, no noise -> gauges = 200 counts/N and 8333.3 counts/(N m).
FtSensorParams plain(uint8_t base) {
  FtSensorParams p;
  p.base_id = base;
  p.M = Matrix6d::Zero();
  for (int i = 0; i < 6; ++i) p.M(i, i) = i < 3 ? 5000.0 : 120.0;
  p.counts_per_force = 1000000;
  p.counts_per_torque = 1000000;
  p.serial = "FT25-003";
  return p;
}

struct Calibration {
  Matrix6d M;
  uint32_t cpf = 0, cpt = 0;
};

// What a consumer learns over CAN: the six rows (0x2), the counts (0x7).
Calibration read_calibration(FtSensorDevice& d) {
  Calibration c;
  const uint16_t base = (uint16_t)(d.base_id() << 4);
  for (uint8_t r = 0; r < 6; ++r) {
    const Frames f = ask(d, req(base | SG_FT_OP_CAL_ROW, {r}));
    assert_int_equal(f.size(), 3);
    for (int k = 0; k < 3; ++k) {
      assert_int_equal(f[k].id, base | (SG_FT_OP_CAL_ROW + k));
      c.M(r, 2 * k) = be_float(f[k].data);
      c.M(r, 2 * k + 1) = be_float(f[k].data + 4);
    }
  }
  const Frames f = ask(d, req(base | SG_FT_OP_COUNTS));
  c.cpf = be32(f.at(0).data);
  c.cpt = be32(f.at(0).data + 4);
  return c;
}

// One data request over CAN: status and SG0..SG5 decoded from the two frames.
std::array<int16_t, 6> read_gauges(FtSensorDevice& d, uint16_t* status = nullptr) {
  const uint16_t base = (uint16_t)(d.base_id() << 4);
  const Frames f = ask(d, req(base | SG_FT_OP_DATA_A));
  assert_int_equal(f.size(), 2);
  assert_int_equal(f[0].dlc, 8);
  assert_int_equal(f[1].dlc, 6);
  if (status) *status = (uint16_t)((f[0].data[0] << 8) | f[0].data[1]);
  return {be16s(f[0].data + 2), be16s(f[1].data), be16s(f[0].data + 4),
          be16s(f[1].data + 2), be16s(f[0].data + 6), be16s(f[1].data + 4)};
}

Vector6d wrench_from(const Calibration& c, const std::array<int16_t, 6>& sg) {
  Vector6d s;
  for (int i = 0; i < 6; ++i) s[i] = sg[i];
  Vector6d w = c.M * s;
  w.head<3>() /= (double)c.cpf;
  w.tail<3>() /= (double)c.cpt;
  return w;
}

// |w_r - w_true_r| <= 0.5 sum_c |M_rc| / cpu_r: each gauge is rounded by at most half a count.
Vector6d quantisation_bound(const Calibration& c) {
  Vector6d b;
  for (int r = 0; r < 6; ++r) b[r] = 0.5 * c.M.row(r).cwiseAbs().sum() / (double)(r < 3 ? c.cpf : c.cpt);
  return b;
}

}  // namespace

static void data_answer_by_hand(void** /*state*/) {
  FtSensorDevice d(plain(3));
  Vector6d w;
  w << 1.0, -2.0, 0.5, 0.01, 0.0, -0.03;
  d.set_wrench(w);
  // SG = 200 F, 8333.3 T: 200, -400, 100, 83.3 -> 83, 0, -250
  const Frames f = ask(d, req(0x30));
  assert_int_equal(f.size(), 2);
  // 0x30: status 0000, SG0 = 200 (00 C8), SG2 = 100 (00 64), SG4 = 0
  assert_frame(f[0], 0x30, {0x00, 0x00, 0x00, 0xC8, 0x00, 0x64, 0x00, 0x00});
  // 0x31: SG1 = -400 (FE 70), SG3 = 83 (00 53), SG5 = -250 (FF 06)
  assert_frame(f[1], 0x31, {0xFE, 0x70, 0x00, 0x53, 0xFF, 0x06});
  d.set_status_bits(SG_FT_STATUS_CAN_ERROR | SG_FT_STATUS_ANY_ERROR);
  assert_frame(ask(d, req(0x30)).at(0), 0x30, {0xC0, 0x00, 0x00, 0xC8, 0x00, 0x64, 0x00, 0x00});
  assert_int_equal(d.counters().data_requests, 2);
}

static void calibration_counts_units_serial_version_by_hand(void** /*state*/) {
  FtSensorParams p = plain(3);
  p.M(0, 1) = 150.0;
  FtSensorDevice d(p);
  const Frames row0 = ask(d, req(0x32, {0}));
  assert_int_equal(row0.size(), 3);
  // 5000.0f = 0x459C4000, 150.0f = 0x43160000
  assert_frame(row0[0], 0x32, {0x45, 0x9C, 0x40, 0x00, 0x43, 0x16, 0x00, 0x00});
  assert_frame(row0[1], 0x33, {0, 0, 0, 0, 0, 0, 0, 0});
  assert_frame(row0[2], 0x34, {0, 0, 0, 0, 0, 0, 0, 0});
  // row 5: M55 = 120.0f = 0x42F00000 in the second float of the third frame
  assert_frame(ask(d, req(0x32, {5})).at(2), 0x34, {0, 0, 0, 0, 0x42, 0xF0, 0x00, 0x00});
  // counts: 1 000 000 = 0x000F4240 twice
  assert_frame(ask(d, req(0x37)).at(0), 0x37, {0x00, 0x0F, 0x42, 0x40, 0x00, 0x0F, 0x42, 0x40});
  assert_frame(ask(d, req(0x38)).at(0), 0x38, {2, 3});
  assert_frame(ask(d, req(0x35)).at(0), 0x35, {'F', 'T', '2', '5', '-', '0', '0', '3'});
  assert_frame(ask(d, req(0x3F)).at(0), 0x3F, {1, 0, 0x00, 0x01});
  assert_frame(ask(d, req(0x39, {2})).at(0), 0x39, {2, 0x80, 0x00});
  assert_frame(ask(d, req(0x36, {5})).at(0), 0x36, {5, 0});
  assert_int_equal(d.selected_calibration(), 5);
  assert_int_equal(ask(d, req(0x36, {16})).size(), 0);   // 0..15 only
  assert_int_equal(d.selected_calibration(), 5);
}

static void wrong_dlc_bad_argument_other_base_and_own_answers_get_nothing(void** /*state*/) {
  FtSensorDevice d(plain(3));
  assert_int_equal(ask(d, req(0x30, {0})).size(), 0);                  // data with DLC 1
  assert_int_equal(ask(d, req(0x30, {0, 0, 0, 0, 0, 0, 0, 0})).size(), 0);  // our own answer
  assert_int_equal(ask(d, req(0x31, {0, 0, 0, 0, 0, 0})).size(), 0);
  assert_int_equal(ask(d, req(0x32)).size(), 0);                       // row without the axis
  assert_int_equal(ask(d, req(0x32, {6})).size(), 0);                  // axis 0..5
  assert_int_equal(ask(d, req(0x32, {0, 0, 0, 0, 0, 0, 0, 0})).size(), 0);  // our own row answer
  assert_int_equal(ask(d, req(0x33, {0})).size(), 0);
  assert_int_equal(ask(d, req(0x37, {0, 0, 0, 0, 0, 0, 0, 0})).size(), 0);
  assert_int_equal(ask(d, req(0x38, {2, 3})).size(), 0);
  assert_int_equal(ask(d, req(0x3A)).size(), 0);
  const uint64_t seen = d.counters().frames_seen;
  assert_int_equal(ask(d, req(0x40)).size(), 0);                       // base 4
  assert_int_equal(ask(d, req(0x100, {1, 2, 3, 4, 5, 6, 7, 8})).size(), 0);  // the hand's COMMAND
  assert_int_equal(d.counters().frames_seen, seen);
  assert_int_equal(d.counters().requests, 0);
  d.set_silent(true);
  assert_int_equal(ask(d, req(0x30)).size(), 0);
  assert_int_equal(ask(d, req(0x37)).size(), 0);
  d.set_silent(false);
  assert_int_equal(ask(d, req(0x30)).size(), 2);
}

static void reset_clears_status_and_reports_the_watchdog_once(void** /*state*/) {
  FtSensorDevice d(plain(3));
  d.set_status_bits(SG_FT_STATUS_CAN_ERROR | SG_FT_STATUS_ANY_ERROR);
  uint16_t st = 0;
  read_gauges(d, &st);
  assert_int_equal(st, 0xC000);
  assert_int_equal(ask(d, req(0x3C, {1})).size(), 0);   // wrong DLC: not a reset
  read_gauges(d, &st);
  assert_int_equal(st, 0xC000);
  assert_int_equal(ask(d, req(0x3C)).size(), 0);        // reset: no answer
  assert_int_equal(d.counters().resets, 1);
  read_gauges(d, &st);
  assert_int_equal(st, SG_FT_STATUS_WATCHDOG);
  read_gauges(d, &st);
  assert_int_equal(st, 0);
}

static void base_id_and_baud(void** /*state*/) {
  FtSensorDevice d(plain(3));
  assert_int_equal(ask(d, req(0x3D, {0x80})).size(), 0);
  assert_int_equal(d.base_id(), 3);                    // 0..0x7F only
  assert_int_equal(ask(d, req(0x3D, {0x05})).size(), 0);
  assert_int_equal(d.base_id(), 5);
  assert_int_equal(ask(d, req(0x30)).size(), 0);
  const Frames f = ask(d, req(0x50));
  assert_int_equal(f.size(), 2);
  assert_int_equal(f[0].id, 0x50);
  assert_int_equal(f[1].id, 0x51);
  assert_int_equal(d.baud_divisor(), 1);
  ask(d, req(0x5E, {2}));                              // not one of 0, 1, 3, 7
  assert_int_equal(d.baud_divisor(), 1);
  ask(d, req(0x5E, {3}));                              // 500 k
  assert_int_equal(d.baud_divisor(), 3);
}

static void known_wrench_round_trips_within_the_quantisation_bound(void** /*state*/) {
  FtSensorParams p = default_ft_params(2);
  p.noise_counts = 0;
  p.bias_counts = {};
  FtSensorDevice d(p);
  const Calibration c = read_calibration(d);
  assert_int_equal(c.cpf, 1000000u);
  assert_int_equal(c.cpt, 1000000u);
  // the matrix has cross-talk (off-diagonal entries) and is well conditioned
  Matrix6d X = c.M;
  for (int i = 0; i < 6; ++i) X.row(i) /= c.M(i, i);
  assert_true((X - Matrix6d::Identity()).cwiseAbs().maxCoeff() > 0.05);
  Eigen::JacobiSVD<Matrix6d> svd(X);
  const double cond = svd.singularValues()(0) / svd.singularValues()(5);
  SG_ASSERT_TRUE_MSG(cond < 1.2, "cond(I + X) = %g", cond);
  const Vector6d bound = quantisation_bound(c);
  // the documented bound (row sums of |x| <= 0.18): 0.5 x 5000 x 1.18 / 1e6 = 2.95 mN,
  // 0.5 x 120 x 1.18 / 1e6 = 70.8 uN m
  for (int r = 0; r < 3; ++r) SG_ASSERT_TRUE_MSG(bound[r] <= 2.95e-3 * (1 + 1e-6), "row %d bound %g", r, bound[r]);
  for (int r = 3; r < 6; ++r) SG_ASSERT_TRUE_MSG(bound[r] <= 7.08e-5 * (1 + 1e-6), "row %d bound %g", r, bound[r]);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uf(-60.0, 60.0), ut(-1.5, 1.5);
  std::vector<Vector6d> cases;
  for (int k = 0; k < 6; ++k) {  // each axis at its full range, both signs
    Vector6d w = Vector6d::Zero();
    w[k] = k < 3 ? 125.0 : 3.0;
    cases.push_back(w);
    cases.push_back(-w);
  }
  for (int k = 0; k < 40; ++k) {
    Vector6d w;
    w << uf(rng), uf(rng), uf(rng), ut(rng), ut(rng), ut(rng);
    cases.push_back(w);
  }
  for (const Vector6d& w : cases) {
    d.set_wrench(w);
    uint16_t st = 1;
    const auto sg = read_gauges(d, &st);
    assert_int_equal(st, 0);
    const Vector6d got = wrench_from(c, sg);
    for (int r = 0; r < 6; ++r) SG_ASSERT_NEAR(got[r], w[r], bound[r] + 1e-9);
  }
  assert_int_equal(d.counters().saturated_samples, 0);
}

static void nano25_range_fits_int16_with_margin_and_saturation_clips(void** /*state*/) {
  FtSensorParams p = default_ft_params(2);
  p.noise_counts = 0;
  FtSensorDevice d(p);
  for (int k = 0; k < 6; ++k) {
    for (double sgn : {1.0, -1.0}) {
      Vector6d w = Vector6d::Zero();
      w[k] = sgn * (k < 3 ? 125.0 : 3.0);
      d.set_wrench(w);
      // 25 000 counts on the diagonal; with cross-talk and bias still below 90 % of int16
      SG_ASSERT_TRUE_MSG(d.ideal_gauges().cwiseAbs().maxCoeff() < 0.9 * 32767, "axis %d: %g", k,
                         d.ideal_gauges().cwiseAbs().maxCoeff());
    }
  }
  Vector6d w = Vector6d::Zero();
  w[0] = 250.0;  // twice the range: ~50 000 counts
  d.set_wrench(w);
  uint16_t st = 1;
  auto sg = read_gauges(d, &st);
  assert_int_equal(sg[0], 32767);
  assert_int_equal(st, 0);  // the protocol defines no saturation bit: clipped silently by default
  assert_int_equal(d.counters().saturated_samples, 1);
  w[0] = -250.0;
  d.set_wrench(w);
  sg = read_gauges(d, &st);
  assert_int_equal(sg[0], -32768);
  FtSensorParams q = p;
  q.saturation_status = (1u << 1) | SG_FT_STATUS_ANY_ERROR;
  FtSensorDevice e(q);
  e.set_wrench(w);
  read_gauges(e, &st);
  assert_int_equal(st, 0x8002);
}

static void bias_and_seeded_noise(void** /*state*/) {
  const FtSensorParams p = default_ft_params(2, 42);
  SG_ASSERT_NEAR(p.noise_counts, 2.0, 0);
  FtSensorDevice d(p);
  const int n = 4000;
  std::array<double, 6> sum{}, sum2{};
  for (int k = 0; k < n; ++k) {
    const auto g = d.sample_gauges();
    for (int i = 0; i < 6; ++i) { sum[i] += g[i]; sum2[i] += (double)g[i] * g[i]; }
  }
  for (int i = 0; i < 6; ++i) {
    const double mean = sum[i] / n, var = sum2[i] / n - mean * mean;
    // mean: the bias within 5 sigma/sqrt(n) = 0.16; std: sqrt(2^2 + 1/12) (noise + rounding)
    SG_ASSERT_NEAR(mean, p.bias_counts[i], 5 * 2.0 / std::sqrt((double)n));
    SG_ASSERT_NEAR(std::sqrt(var), std::sqrt(4.0 + 1.0 / 12), 0.12);
  }
  FtSensorDevice a(p), b(p), c(default_ft_params(2, 43));
  bool differ = false;
  for (int k = 0; k < 20; ++k) {
    const auto ga = a.sample_gauges(), gb = b.sample_gauges(), gc = c.sample_gauges();
    assert_true(ga == gb);
    differ = differ || ga != gc;
  }
  assert_true(differ);
}

static void bad_parameters_are_refused(void** /*state*/) {
  FtSensorParams p = plain(3);
  p.M(2, 2) = 0;  // singular
  bool threw = false;
  try { FtSensorDevice d(p); } catch (const std::invalid_argument&) { threw = true; }
  assert_true(threw);
  p = plain(0x80);
  threw = false;
  try { FtSensorDevice d(p); } catch (const std::invalid_argument&) { threw = true; }
  assert_true(threw);
  p = plain(3);
  p.counts_per_torque = 0;
  threw = false;
  try { FtSensorDevice d(p); } catch (const std::invalid_argument&) { threw = true; }
  assert_true(threw);
}

#ifdef SOFTGRASP_WITH_FIRMWARE_CORE
namespace {
struct FwLoop {
  sg_ft_cfg_t cfg{2, 5, 20, 20, 16};
  sg_ft_t ft{};
  uint32_t now = 1000;
  std::vector<Vector6d> samples;
  void step(FtSensorDevice& d) {
    sg_can_frame_t rq;
    if (sg_ft_poll(&ft, &cfg, now, &rq)) {
      Frames out;
      d.on_frame(rq, out);
      for (const auto& f : out) sg_ft_on_frame(&ft, &cfg, &f, now);
    }
    if (ft.fresh) {
      Vector6d w;
      for (int i = 0; i < 6; ++i) w[i] = ft.wrench_S[i];
      samples.push_back(w);
      ft.fresh = false;
    }
    now++;
  }
};
}  // namespace

// The firmware's driver (ft_sensor.c: start-up reads, tare, decode) and the device agree.
static void firmware_driver_reads_the_wrench_back(void** /*state*/) {
  FtSensorDevice d(default_ft_params(2, 7));
  FwLoop fw;
  sg_ft_init(&fw.ft, fw.now);
  for (int i = 0; i < 200 && !sg_ft_ready(&fw.ft); ++i) fw.step(d);  // zero wrench while taring
  assert_true(sg_ft_ready(&fw.ft));
  assert_int_equal(fw.ft.faults, 0);
  Vector6d w;
  w << 3.0, -1.0, 8.0, 0.05, -0.02, 0.01;
  d.set_wrench(w);
  fw.samples.clear();
  const int n = 64;
  for (int i = 0; i < 10 * n && (int)fw.samples.size() < n; ++i) fw.step(d);
  assert_int_equal(fw.samples.size(), n);
  Vector6d mean = Vector6d::Zero();
  for (const auto& s : fw.samples) mean += s / n;
  // tolerance per axis: two roundings (tare, sample), 5 sigma of the noise through M averaged
  // over the 16 tare samples and the n samples, and float32 arithmetic in the firmware
  const Calibration c = read_calibration(d);
  const Vector6d q = quantisation_bound(c);
  for (int r = 0; r < 6; ++r) {
    const double cpu = r < 3 ? c.cpf : c.cpt;
    const double sigma = 2.0 * c.M.row(r).norm() / cpu;
    const double tol = 2 * q[r] + 5 * sigma * (1 / std::sqrt(16.0) + 1 / std::sqrt((double)n)) + 1e-5 * (1 + std::fabs(w[r]));
    SG_ASSERT_NEAR(mean[r], w[r], tol);
  }
  // the CAN-error bit: the firmware resets the sensor (0xC), re-reads and carries on
  d.set_status_bits(SG_FT_STATUS_CAN_ERROR | SG_FT_STATUS_ANY_ERROR);
  for (int i = 0; i < 5; ++i) fw.step(d);
  assert_int_equal(d.counters().resets, 1);
  assert_int_equal(fw.ft.n_resets, 1);
  for (int i = 0; i < 200 && !sg_ft_ready(&fw.ft); ++i) fw.step(d);
  assert_true(sg_ft_ready(&fw.ft));
  fw.samples.clear();
  for (int i = 0; i < 500 && fw.samples.size() < 8; ++i) fw.step(d);  // incl. the watchdog re-read
  assert_int_equal(fw.samples.size(), 8);
  for (int r = 0; r < 6; ++r) {
    const double cpu = r < 3 ? c.cpf : c.cpt;
    SG_ASSERT_NEAR(fw.samples.back()[r], w[r], 2 * q[r] + 6 * 2.0 * c.M.row(r).norm() / cpu + 1e-5 * (1 + std::fabs(w[r])));
  }
  assert_int_equal(d.status_bits(), 0);
}
#endif

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(data_answer_by_hand),
      cmocka_unit_test(calibration_counts_units_serial_version_by_hand),
      cmocka_unit_test(wrong_dlc_bad_argument_other_base_and_own_answers_get_nothing),
      cmocka_unit_test(reset_clears_status_and_reports_the_watchdog_once),
      cmocka_unit_test(base_id_and_baud),
      cmocka_unit_test(known_wrench_round_trips_within_the_quantisation_bound),
      cmocka_unit_test(nano25_range_fits_int16_with_margin_and_saturation_clips),
      cmocka_unit_test(bias_and_seeded_noise),
      cmocka_unit_test(bad_parameters_are_refused),
#ifdef SOFTGRASP_WITH_FIRMWARE_CORE
      cmocka_unit_test(firmware_driver_reads_the_wrench_back),
#endif
  };
  return cmocka_run_group_tests_name("plant/ft_sensor_device", tests, nullptr, nullptr);
}
