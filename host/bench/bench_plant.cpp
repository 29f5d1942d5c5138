// Benchmark of the simulated plant (host/softgrasp/plant/plant.hpp): the cost of 1 ms of plant
// time as softgrasp-plant spends it -- the three servo buses' traffic of one firmware tick (sync
// write of goal/speed/limit + one read, as dynamixel.c sends them), an F/T request every 4 ms
// per sensor (250 Hz), and the simulator stepped 1 ms with the servo models as its controller --
// while the fingers close on the apple held by the fixture and press it (contact, servos at their
// torque limits). Baseline measured in the same run: the bare simulator on the same hand and
// object, its joints driven by a joint-space PD of the servos' stiffness (no devices), stepped
// 1 ms at a time over the same motion. Prints medians and p99 [us], the real-time factor
// (1 ms / median) and the ratio to the baseline.
// Usage: bench_plant [SIMULATED_SECONDS]   (default 3)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "softgrasp/plant/plant.hpp"

using namespace softgrasp;
using namespace softgrasp::plant;

namespace {

const char* kPlan = R"({"format": "softgrasp-plan/1",
 "input": {"object": {"preset": "apple"}, "fingertip": {"preset": "dragon_skin_30"},
           "contacts": [{"surface": [0.0, 0.0]}, {"surface": [0.0, 2.0944]}, {"surface": [0.0, 4.1888]}],
           "loads": [{"wrench": [0, 0, -2.26, 0, 0, 0]}]}})";

double now_us() {
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const size_t r = static_cast<size_t>(std::max(1.0, std::ceil(p / 100.0 * static_cast<double>(v.size()))));
  return v[std::min(r, v.size()) - 1];
}

// Goal: flex1 and flex2 curled in by 0.6 rad from home (the apple stops them first), torque
// limit 25 % of stall: the fingers close and press.
constexpr double kCurl_rad = 0.6;
constexpr uint16_t kLimit = 256;

}  // namespace

int main(int argc, char** argv) {
  const double T = argc > 1 ? std::max(0.5, std::atof(argv[1])) : 3.0;
  PlantOptions opt;
  const PlantModel probe_m = make_plant_model(nlohmann::json::parse(kPlan), opt);
  PlantData probe = make_plant_data(probe_m);
  // The apple at the height of the home fingertips, on the palm axis.
  opt.object_p_H_m = Eigen::Vector3d(0, 0, tip_position_H(probe_m, probe, 0).z());
  const PlantModel m = make_plant_model(nlohmann::json::parse(kPlan), opt);
  PlantData d = make_plant_data(m);

  // Start-up as the firmware does it: return delay 0, torque on, per servo.
  for (int f = 0; f < kFingers; ++f)
    for (int j = 0; j < kJoints; ++j) {
      uint8_t pkt[16];
      const uint8_t rd[2] = {SG_AX_ADDR_RETURN_DELAY, 0}, te[2] = {SG_AX_ADDR_TORQUE_ENABLE, 1};
      size_t n = sg_dxl_build(pkt, sizeof pkt, m.servo_id[f][j], SG_DXL_INST_WRITE, rd, 2);
      plant_servo_bytes(m, d, f, pkt, n, 0, 0, 0);
      n = sg_dxl_build(pkt, sizeof pkt, m.servo_id[f][j], SG_DXL_INST_WRITE, te, 2);
      plant_servo_bytes(m, d, f, pkt, n, 0, 0, 0);
    }
  std::vector<Eigen::VectorXd> q_ref;
  uint8_t sync[3][64];
  size_t sync_n[3];
  for (int f = 0; f < kFingers; ++f) {
    Eigen::VectorXd q(3);
    uint8_t data[18];
    for (int j = 0; j < kJoints; ++j) {
      q[j] = m.sim.hand.fingers[f].joints[j].q_home + (j == 0 ? 0.0 : kCurl_rad);
      const uint16_t g = static_cast<uint16_t>(std::lround(servo_units_of(m.joint_map[f][j], q[j])));
      data[6 * j + 0] = static_cast<uint8_t>(g);
      data[6 * j + 1] = static_cast<uint8_t>(g >> 8);
      data[6 * j + 2] = data[6 * j + 3] = 0;
      data[6 * j + 4] = static_cast<uint8_t>(kLimit);
      data[6 * j + 5] = static_cast<uint8_t>(kLimit >> 8);
    }
    q_ref.push_back(q);
    sync_n[f] = sg_dxl_build_sync_write(sync[f], sizeof sync[f], SG_AX_ADDR_GOAL_POSITION, 6, m.servo_id[f].data(), data, 3);
  }

  // The plant, 1 ms at a time.
  const int steps = static_cast<int>(T * 1000.0);
  std::vector<double> plant_us, bare_us;
  std::vector<CanFrame> out;
  uint8_t rd[16];
  for (int k = 0; k < steps; ++k) {
    const double t = 1e-3 * k;
    const double a = now_us();
    for (int f = 0; f < kFingers; ++f) {
      uint8_t buf[96];
      std::copy(sync[f], sync[f] + sync_n[f], buf);
      const size_t nr = sg_dxl_build_read(rd, sizeof rd, m.servo_id[f][k % 3], SG_AX_ADDR_PRESENT_POSITION, 6);
      std::copy(rd, rd + nr, buf + sync_n[f]);
      plant_servo_bytes(m, d, f, buf, sync_n[f] + nr, t, 0, static_cast<int64_t>(t * 1e6));
    }
    if (k % 4 < 3) {
      CanFrame req{};
      req.id = sg_ft_id(m.ft[k % 4].base_id, SG_FT_OP_DATA_A);
      out.clear();
      plant_can_frame(m, d, req, 0, static_cast<int64_t>(t * 1e6), out);
    }
    plant_step_to(m, d, t + 1e-3);
    plant_us.push_back(now_us() - a);
  }
  softgrasp::plant_state_t s;
  fill_plant_state(m, d, s, 0);

  // Baseline: the bare simulator, same model, joint PD with the servo's stiffness and back-EMF
  // damping (k_s = stall / (slope rad/unit) = 9.2 N m/rad, c = stall / w_no_load = 0.24 N m s/rad).
  const double ks = m.servo.stall_torque_Nm / (32.0 * static_cast<double>(SG_AX_RAD_PER_UNIT));
  const double c = m.servo.stall_torque_Nm / m.servo.no_load_speed_rad_s;
  std::vector<Eigen::VectorXd> kp(3, Eigen::VectorXd::Constant(3, ks)), kd(3, Eigen::VectorXd::Constant(3, c));
  SimData bare = make_sim_data(m.sim, std::make_shared<JointPdController>(q_ref, kp, kd));
  bare.settings = d.sim.settings;
  bare.ws = IntegratorWorkspace{};
  {
    std::vector<Eigen::VectorXd> q0, qd0;
    for (const auto& f : m.sim.hand.fingers) {
      Eigen::VectorXd q(3);
      for (int j = 0; j < 3; ++j) q[j] = f.joints[j].q_home;
      q0.push_back(q);
      qd0.push_back(Eigen::VectorXd::Zero(3));
    }
    set_state(m.sim, bare, m.object_start, q0, qd0);
  }
  auto rig = std::make_shared<RigWrench>(*d.rig);
  bare.object_wrench = rig;
  for (int k = 0; k < steps; ++k) {
    const double a = now_us();
    advance_to(m.sim, bare, 1e-3 * (k + 1));
    bare_us.push_back(now_us() - a);
  }

  const double pm = percentile(plant_us, 50), pp = percentile(plant_us, 99), bm = percentile(bare_us, 50),
               bp = percentile(bare_us, 99);
  double fmax = 0;
  for (int f = 0; f < 3; ++f) fmax = std::max(fmax, s.normal_force_N[f]);
  std::printf("bench_plant: %.1f s simulated in 1 ms steps, fingers closing on the apple (largest contact force at the end %.2f N)\n",
              T, fmax);
  std::printf("  plant (servo buses + F/T + simulator): 1 ms costs median %.1f us, p99 %.1f us -> real-time factor %.0fx\n", pm,
              pp, 1000.0 / pm);
  std::printf("  bare simulator (joint PD, same model):  1 ms costs median %.1f us, p99 %.1f us -> real-time factor %.0fx\n", bm,
              bp, 1000.0 / bm);
  std::printf("  plant / bare simulator: %.2f (median)\n", pm / bm);
  std::printf("  integrator: plant %ld accepted, %ld rejected steps; bare %ld accepted, %ld rejected\n", d.sim.stats.accepted,
              d.sim.stats.rejected, bare.stats.accepted, bare.stats.rejected);
  return 0;
}
