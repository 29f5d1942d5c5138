// End to end with the REAL firmware: build/bin/softgrasp_fw_posix (the portable core as a Linux
// process, its three servo buses on ptys) + the simulated CAN bus (the hub in-process, as
// tests/host/can/test_sim_bus_firmware.cpp) + build/bin/softgrasp-plant on those ptys and that
// bus (LCM: memq://, nothing leaves the process). The test is the host: it speaks CAN with the
// firmware through hand_protocol.h's pack/unpack functions.
//  1. After about a second the firmware's STATUS says all three fingers ready (F/T sensors
//     initialised and tared, servos answering) with no fault bit; its telemetry reads the plant's
//     joint angles (home posture) and a tared, near-zero fingertip force.
//  2. SP_POINT / SP_DIR / COMMAND (APPROACH, then GRASP) with a point 40 mm inward of each
//     fingertip: the firmware enters each mode (STATUS), and the plant's true fingertips (its
//     report) end near the GRASP aim p_HC + delta n, far closer than they started; the plant's
//     joint angles and the firmware's telemetry agree.
// Every process the test starts it stops.
#include "sg_test.hpp"

#include <sched.h>

#include "host/can/can_test_support.hpp"
#include "plant_test_support.hpp"
#include "softgrasp/sim/chain_dynamics.hpp"
#include "softgrasp/sim/hand_presets.hpp"

using namespace softgrasp;
using cantest::Child;
using cantest::HubThread;
using cantest::TempDir;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct HostView {
  sg_msg_status_t last_status{};
  bool have_status = false;
  uint16_t faults_seen = 0;          // OR of every STATUS's fault bits
  std::vector<int> modes_entered;    // modes of host-request transitions
  sg_msg_tlm_joints_t tlm[3]{};
  bool have_tlm[3] = {false, false, false};
  float f_H[3][3]{}, fn[3]{};
  bool have_force[3] = {false, false, false};
};

void drain(CanBus& host, HostView& v, int timeout_ms) {
  // Sleeps in poll() between frames: under SCHED_FIFO a loop that spins would starve the
  // firmware and the plant (and trip the kernel's RT throttling).
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  for (;;) {
    CanFrame f{};
    const CanStatus s = host.receive(f, 0);
    if (s != CanStatus::kOk) {
      const auto left = std::chrono::duration_cast<std::chrono::microseconds>(end - std::chrono::steady_clock::now()).count();
      if (left <= 0) break;
      pollfd p{host.poll_fd(), POLLIN, 0};
      poll(&p, 1, static_cast<int>((left + 999) / 1000));
      continue;
    }
    sg_msg_status_t st{};
    sg_msg_tlm_joints_t tj{};
    float fh[3], fn;
    int i;
    if (sg_unpack_status(&f, &st)) {
      v.last_status = st;
      v.have_status = true;
      v.faults_seen |= st.faults;
      if (st.reason == SG_REASON_HOST_REQUEST) v.modes_entered.push_back(st.mode);
    } else if ((i = sg_unpack_tlm_joints(&f, &tj)) >= 0) {
      v.tlm[i] = tj;
      v.have_tlm[i] = true;
    } else if ((i = sg_unpack_tlm_force(&f, fh, &fn)) >= 0) {
      for (int k = 0; k < 3; ++k) v.f_H[i][k] = fh[k];
      v.fn[i] = fn;
      v.have_force[i] = true;
    }
  }
}

// SCHED_FIFO at a middle priority for pid (0: this process); false without the privilege.
bool set_fifo(pid_t pid) {
  sched_param sp{};
  sp.sched_priority = 20;
  return sched_setscheduler(pid, SCHED_FIFO, &sp) == 0;
}

void send(CanBus& host, const CanFrame& f) {
  assert_int_equal(static_cast<int>(host.send(f, 100)), static_cast<int>(CanStatus::kOk));
}

}  // namespace

static void firmware_drives_the_plant(void** /*state*/) {
  for (const std::string& b : {planttest::kFirmwareBin, planttest::kPlantBin})
    if (access(b.c_str(), X_OK) != 0) fail_msg("%s not built", b.c_str());
  // The chain is real time (1 ms ticks, a 1 ms servo reply bound, 20 ms sensor silence bound)
  // on a machine shared with compilers: run it, as a HIL bench would, under SCHED_FIFO (root
  // here; the test's own threads -- the hub -- inherit it). Without the privilege it runs as is.
  const bool rt = set_fifo(0);
  TempDir d;
  HubOptions o;
  o.name = "hil";
  o.dir = d.path;
  HubThread hub(o);
  auto host = open_can_bus("sim:" + d.path + "/hil");
  assert_true(hub.wait_clients(1));

  Child fw;
  fw.start({planttest::kFirmwareBin, "--can", d.path + "/fw.sock", hub.hub->path(), "--ptys"});
  std::string line, pty[3];
  bool fw_ready = false;
  while (!fw_ready && fw.read_line(line, 5000)) {
    if (line.rfind("servo", 0) == 0 && line.size() > 7) pty[line[5] - '0'] = line.substr(7);
    fw_ready = line == "softgrasp_fw_posix ready";
  }
  assert_true(fw_ready);
  if (rt) set_fifo(fw.pid);
  for (const auto& p : pty) assert_false(p.empty());

  const std::string plan = d.path + "/plan.json", report = d.path + "/plant.json";
  std::ofstream(plan) << planttest::kApplePlan;
  Child plant;
  // The object well above the fingers' reach: no contact, the fingers move freely.
  plant.start({planttest::kPlantBin, "--servo", pty[0], pty[1], pty[2], "--can", "sim:" + d.path + "/hil", "--plan", plan,
               "--object-position", "0", "0", "0.5", "--lcm-url", "memq://", "--report", report, "--quiet"},
              true);
  if (rt) set_fifo(plant.pid);
  assert_true(plant.read_line(line, 10000));
  assert_string_equal(line.c_str(), "softgrasp-plant ready");

  // 1. Ready, no faults, the plant's home posture in the telemetry. The firmware booted before
  //    the plant opened its lines: its sensors were silent and its servos timed out until then,
  //    and those sticky faults are cleared once (COMMAND IDLE + CLEAR_FAULTS, as a host does
  //    after power-up); from then on none may appear.
  HostView v;
  uint8_t hb = 0, seq = 0;
  for (int i = 0; i < 12; ++i) {  // 1.2 s, a HOST_HB every 100 ms
    CanFrame f{};
    sg_pack_host_hb(hb++, &f);
    send(*host, f);
    if (i == 4) {
      const sg_msg_command_t c{SG_MODE_IDLE, 7, seq++, SG_CMD_FLAG_CLEAR_FAULTS, SG_FAULT_ALL_, SG_HOLD_FORCE};
      sg_pack_command(&c, &f);
      send(*host, f);
      drain(*host, v, 20);
      v.faults_seen = 0;
    }
    drain(*host, v, 100);
  }
  assert_true(v.have_status);
  SG_ASSERT_TRUE_MSG(v.last_status.ready == 7, "ready bits 0x%x (want 0x7: sensors and servos of 3 fingers)", v.last_status.ready);
  SG_ASSERT_TRUE_MSG(v.faults_seen == 0, "fault bits 0x%x", v.faults_seen);
  const HandModel hand = hand_preset("three_finger_3j");
  for (int f = 0; f < 3; ++f) {
    assert_true(v.have_tlm[f] && v.have_force[f]);
    assert_true((v.tlm[f].flags & SG_TLM_FLAG_SENSOR_OK) && (v.tlm[f].flags & SG_TLM_FLAG_SERVOS_OK));
    // The firmware's angle of the plant's home posture, within one servo unit (+ the telemetry's 1e-4 rad).
    for (int j = 0; j < 3; ++j) SG_ASSERT_NEAR(v.tlm[f].q_rad[j], hand.fingers[f].joints[j].q_home, 0.0052 + 1e-4);
    // Tared sensor, no contact: the force is the noise (2 counts ~ 10 mN per gauge) and rounding.
    for (int k = 0; k < 3; ++k) SG_ASSERT_NEAR(v.f_H[f][k], 0.0, 0.05);
  }

  // 2. Setpoints 40 mm inward (toward the palm axis, horizontal) of each home fingertip.
  Eigen::Vector3d p_HC[3], n[3], home_tip[3];
  for (int f = 0; f < 3; ++f) {
    FingerData fd = make_finger_data(hand.fingers[f]);
    Eigen::VectorXd q(3);
    for (int j = 0; j < 3; ++j) q[j] = hand.fingers[f].joints[j].q_home;
    forward_kinematics(hand.fingers[f], fd, q);
    home_tip[f] = fd.p_world_tip_m;
    const double phi = 2.0 * kPi / 3.0 * f;
    n[f] = -Eigen::Vector3d(std::cos(phi), std::sin(phi), 0.0);
    p_HC[f] = home_tip[f] + 0.040 * n[f];
  }
  const float pen_m = 0.002f;
  auto command_phase = [&](uint8_t mode, int ticks_10ms) {
    for (int t = 0; t < ticks_10ms; ++t) {
      CanFrame fr{};
      for (uint8_t f = 0; f < 3; ++f) {
        sg_msg_sp_point_t sp{};
        for (int k = 0; k < 3; ++k) sp.p_HC_m[k] = static_cast<float>(p_HC[f][k]);
        sp.target_is_force = false;
        sp.target = pen_m;
        sg_pack_sp_point(f, &sp, &fr);
        send(*host, fr);
        sg_msg_sp_dir_t sd{};
        for (int k = 0; k < 3; ++k) sd.n_H[k] = static_cast<float>(n[f][k]);
        sd.force_limit_N = 5.0f;
        sg_pack_sp_dir(f, &sd, &fr);
        send(*host, fr);
      }
      const sg_msg_command_t c{mode, 7, seq++, 0, 0, SG_HOLD_FORCE};
      sg_pack_command(&c, &fr);
      send(*host, fr);
      if (t % 10 == 0) {
        sg_pack_host_hb(hb++, &fr);
        send(*host, fr);
      }
      drain(*host, v, 10);
    }
  };
  command_phase(SG_MODE_APPROACH, 100);
  command_phase(SG_MODE_GRASP, 150);
  assert_int_equal(plant.stop(SIGTERM, 3000), 0);
  const nlohmann::json r = nlohmann::json::parse(std::ifstream(report));
  // The plant's own timing (its loop, the firmware's as it sees it) says which side was late
  // when a timing fault shows up.
  const std::string timing = "plant " + r["realtime"]["lag_us"].dump() + ", firmware sync-write period " +
                             r["timing"]["loop_period_us"]["all"].dump();
  if (getenv("SG_DEBUG")) fprintf(stderr, "%s\n", timing.c_str());
  // A stall of the machine itself (the plant's own loop late by more than the 20 ms sensor
  // silence bound: a hypervisor stopping a vCPU, measured up to 109 ms in CI) trips the timing
  // faults whatever the chain does; such a run cannot test it and is counted as skipped, as
  // the HIL re-runs one (hil/scenario.hpp, failed_through_timing). Any other fault fails.
  constexpr unsigned kTimingFaults = SG_FAULT_FT_SILENT | SG_FAULT_SERVO_TIMEOUT | SG_FAULT_SERVO_COMM | SG_FAULT_LOOP_OVERRUN;
  const double plant_lag_max_us = r["realtime"]["lag_us"].value("max", 0.0);
  if (v.faults_seen != 0 && (v.faults_seen & ~kTimingFaults) == 0 && plant_lag_max_us > 20000.0) {
    printf("SKIPPED: the machine stalled %.0f ms during the commands (the plant's own loop, beyond the 20 ms sensor bound): "
           "timing faults 0x%x say nothing about the chain (%s)\n",
           plant_lag_max_us / 1e3, v.faults_seen, timing.c_str());
    skip();  // the children die with this process (PR_SET_PDEATHSIG)
  }
  SG_ASSERT_TRUE_MSG(v.faults_seen == 0, "fault bits 0x%x during the commands (%s)", v.faults_seen, timing.c_str());
  assert_int_equal(v.last_status.mode, SG_MODE_GRASP);
  assert_true(std::find(v.modes_entered.begin(), v.modes_entered.end(), SG_MODE_APPROACH) != v.modes_entered.end());
  assert_true(std::find(v.modes_entered.begin(), v.modes_entered.end(), SG_MODE_GRASP) != v.modes_entered.end());
  for (int f = 0; f < 3; ++f) {
    const Eigen::Vector3d tip(r["fingertips_H_m"][f][0].get<double>(), r["fingertips_H_m"][f][1].get<double>(),
                              r["fingertips_H_m"][f][2].get<double>());
    // GRASP without contact aims the tip centre at p_HC + delta n (A.9, pd_control.h).
    const Eigen::Vector3d aim = p_HC[f] + pen_m * n[f];
    const double before = (home_tip[f] - aim).norm(), after = (tip - aim).norm();
    SG_ASSERT_TRUE_MSG(after < 0.25 * before, "finger %d: %.1f mm from its aim, started %.1f mm away", f, 1e3 * after, 1e3 * before);
    // The plant's true angles and the firmware's view of them (servo units, 50 Hz telemetry).
    for (int j = 0; j < 3; ++j) SG_ASSERT_NEAR(r["q_rad"][f][j].get<double>(), v.tlm[f].q_rad[j], 0.02);
  }
  assert_int_equal(r["counters"]["servo_bad_packets"].get<int>(), 0);
  assert_true(r["counters"]["ft_data_requests"].get<int>() > 1000);  // 3 sensors x 250 Hz x ~3.7 s = 2800, less start-up
  assert_true(r["timing"]["loop_period_us"]["all"]["count"].get<int>() > 1000);
  fw.stop(SIGKILL);
  hub.stop();
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(firmware_drives_the_plant),
  };
  return cmocka_run_group_tests_name("plant/plant_firmware", tests, nullptr, nullptr);
}
