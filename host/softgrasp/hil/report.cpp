#include "softgrasp/hil/report.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <stdexcept>

#include <lcm/lcm-cpp.hpp>

#include "softgrasp/comm/channels.hpp"
#include "softgrasp/comm/hand_text.hpp"
#include "softgrasp/comm/lcm_util.hpp"
#include "softgrasp/common/strfmt.hpp"
#include "softgrasp/hand_status_t.hpp"
#include "softgrasp/io/plot.hpp"
#include "softgrasp/load_test_event_t.hpp"
extern "C" {
#include "softgrasp_fw/hand_protocol.h"
#include "softgrasp/io/build_info.hpp"
}

namespace softgrasp::hil {
namespace {

nlohmann::json finite_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

void write_text_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp." + std::to_string(getpid());
  {
    std::ofstream o(tmp, std::ios::binary | std::ios::trunc);
    if (!o) throw std::runtime_error("cannot write " + tmp);
    o << text;
    o.flush();
    if (!o) throw std::runtime_error("cannot write " + tmp);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot rename " + tmp + " to " + path);
  }
}

void write_timeseries_csv(const std::string& path, size_t n, const std::function<TimeseriesRow(size_t)>& row) {
  std::string s = "t_s,mode,faults,load_N,contacts";
  for (const char* w : {"planned_N_", "commanded_N_", "measured_N_", "true_N_"})
    for (int f = 0; f < 3; ++f) s += std::string(",") + w + std::to_string(f);
  s += ",disp_x_m,disp_y_m,disp_z_m,rotation_rad\n";
  char b[128];
  for (size_t i = 0; i < n; ++i) {
    const TimeseriesRow r = row(i);
    std::snprintf(b, sizeof b, "%.4f,%d,%u,%.5g,%d", r.t_s, r.mode, r.faults, r.load_N, r.contacts);
    s += b;
    for (const double* a : {r.planned_N, r.commanded_N, r.measured_N, r.true_N})
      for (int f = 0; f < 3; ++f) {
        std::snprintf(b, sizeof b, ",%.6g", a[f]);
        s += b;
      }
    std::snprintf(b, sizeof b, ",%.6g,%.6g,%.6g,%.6g\n", r.disp_m[0], r.disp_m[1], r.disp_m[2], r.rotation_rad);
    s += b;
  }
  write_text_atomically(path, s);
}

std::vector<std::string> write_scenario_plots(const std::string& csv, const std::string& dir, const std::string& title, int k) {
  std::vector<std::string> out;
  PlotSpec forces;
  forces.title = title + ": normal force per finger";
  forces.x_label = "time (s)";
  for (int f = 0; f < k; ++f) {
    const std::string s = std::to_string(f);
    forces.panels.push_back({"finger " + s + ": planned, commanded, F/T-measured, true (plant)", "normal force (N)",
                             {"planned_N_" + s, "commanded_N_" + s, "measured_N_" + s, "true_N_" + s}, {}});
  }
  plot_csv(csv, dir + "/forces.png", forces);
  out.push_back(dir + "/forces.png");
  PlotSpec obj;
  obj.title = title + ": object";
  obj.x_label = "time (s)";
  obj.panels.push_back({"displacement from the reference pose (hand frame)", "displacement (m)", {"disp_*_m"}, {}});
  obj.panels.push_back({"rotation from the reference pose", "rotation (rad)", {"rotation_rad"}, {}});
  plot_csv(csv, dir + "/object.png", obj);
  out.push_back(dir + "/object.png");
  PlotSpec tl;
  tl.title = title + ": timeline";
  tl.x_label = "time (s)";
  tl.panels.push_back({"hand mode (" + comm::mode_legend() + ")", "mode", {"mode"}, {}});
  tl.panels.push_back({"fault bits (SG_FAULT_*)", "fault word", {"faults"}, {}});
  tl.panels.push_back({"applied load", "load force magnitude (N)", {"load_N"}, {}});
  tl.panels.push_back({"fingertips in contact", "contacts", {"contacts"}, {}});
  plot_csv(csv, dir + "/timeline.png", tl);
  out.push_back(dir + "/timeline.png");
  return out;
}

void read_lcm_log_counts(const std::string& path, Observation& obs) {
  obs.log_read = false;
  obs.events_logged = 0;
  obs.transitions_logged = 0;
  obs.log_faults = 0;
  if (access(path.c_str(), R_OK) != 0) return;
  lcm::LogFile log(path, "r");
  if (!log.good()) return;
  std::set<int> counters;
  int last_counter = -1;
  for (const lcm::LogEvent* ev = log.readNextEvent(); ev; ev = log.readNextEvent()) {
    if (ev->channel == channels::kLoadTest) {
      load_test_event_t e;
      if (comm::decode_checked(ev->data, static_cast<size_t>(ev->datalen), e) == comm::DecodeStatus::kOk) ++obs.events_logged;
    } else if (ev->channel == channels::kHandStatus) {
      hand_status_t m;
      if (comm::decode_checked(ev->data, static_cast<size_t>(ev->datalen), m) != comm::DecodeStatus::kOk) continue;
      if (m.reason != SG_REASON_PERIODIC && m.counter != last_counter) ++obs.transitions_logged;
      obs.log_faults |= static_cast<uint32_t>(m.faults);
      last_counter = m.counter;
    }
  }
  obs.log_read = true;
}

nlohmann::json scenario_json(const ScenarioResult& r) {
  const Observation& o = r.obs;
  nlohmann::json j;
  j["name"] = r.spec.name;
  j["fault"] = r.spec.fault;
  j["expected"] = r.spec.expected;
  j["passed"] = r.verdict.passed;
  j["outcome"] = r.verdict.outcome;
  j["seconds"] = r.seconds;
  if (!r.error.empty()) j["error"] = r.error;
  nlohmann::json checks = nlohmann::json::array();
  for (const Check& c : r.verdict.checks) checks.push_back({{"what", c.what}, {"ok", c.ok}, {"detail", c.detail}});
  j["checks"] = checks;
  nlohmann::json cs = nlohmann::json::array();
  for (int f = 0; f < o.k; ++f)
    cs.push_back({{"finger", f},
                  {"planned_normal_force_N", o.planned_fn_N[f]},
                  {"commanded_normal_force_N", o.commanded_fn_N[f]},
                  {"measured_normal_force_N", o.have_hold_means ? nlohmann::json(o.hold_fn_meas_N[f]) : nlohmann::json(nullptr)},
                  {"true_normal_force_N", o.have_hold_means ? nlohmann::json(o.hold_fn_true_N[f]) : nlohmann::json(nullptr)},
                  {"peak_measured_normal_force_N", o.peak_fn_meas_N[f]},
                  {"peak_true_normal_force_N", o.peak_fn_true_N[f]},
                  {"peak_true_normal_force_loads_N", o.load_peak_fn_true_N[f]},
                  {"planned_peak_normal_force_N", o.planned_peak_fn_N[f]},
                  {"planned_peak_predicted", o.planned_peak_predicted},
                  {"normal_force_limit_N", o.limit_fn_N[f]},
                  {"peak_pressure_Pa", o.peak_pressure_Pa[f]},
                  {"damage_pressure_Pa", finite_or_null(o.damage_pressure_Pa)}});
  j["contacts"] = cs;
  j["object"] = {{"max_displacement_m", o.max_displacement_m}, {"max_rotation_rad", o.max_rotation_rad}};
  nlohmann::json loads = nlohmann::json::array();
  for (const LoadStep& l : o.loads) {
    nlohmann::json lj = {{"step", l.step}, {"label", l.label}, {"held", l.held}, {"slipped", l.slipped}, {"dropped", l.dropped},
                         {"displacement_m", l.displacement_m}, {"rotation_rad", l.rotation_rad}};
    lj["wrench_object_frame"] = std::vector<double>(l.w_O.data(), l.w_O.data() + 6);
    lj["wrench_hand_frame"] = std::vector<double>(l.w_H.data(), l.w_H.data() + 6);
    lj["true_normal_force_N"] = std::vector<double>(l.fn_true_N, l.fn_true_N + o.k);
    lj["measured_normal_force_N"] = std::vector<double>(l.fn_meas_N, l.fn_meas_N + o.k);
    loads.push_back(lj);
  }
  j["loads"] = loads;
  nlohmann::json tr = nlohmann::json::array();
  for (const StatusEvent& e : o.transitions)
    tr.push_back({{"t_s", e.t_s}, {"mode", comm::mode_name(e.mode)}, {"from", comm::mode_name(e.prev_mode)}, {"reason", e.inferred ? std::string("unknown: frame lost, inferred from the next status") : comm::reason_name(e.reason)},
                  {"faults", comm::fault_names(e.faults)}, {"fault_fingers", e.fault_fingers}, {"counter", e.counter}, {"inferred", e.inferred}});
  j["transitions"] = tr;
  j["faults_seen"] = comm::fault_names(o.faults_seen);
  j["run"] = {{"exit", o.run_exit}, {"message", o.run_message}};
  const Timing& t = o.timing;
  nlohmann::json tj;
  if (t.have_latency) tj["latency_us"] = {{"median", t.latency_median_us}, {"p99", t.latency_p99_us}, {"samples", t.latency_samples}};
  if (t.have_loop) tj["loop_period_us"] = {{"median", t.loop_period_median_us}, {"jitter_p99_p1", t.loop_jitter_us}, {"max", t.loop_max_us}};
  if (t.have_bus) tj["bus_load_percent"] = {{"mean", t.bus_load_mean_pct}, {"max", t.bus_load_max_pct}};
  if (o.bus_load_hub_mean_pct >= 0) tj["bus_load_hub_log_percent"] = {{"mean", o.bus_load_hub_mean_pct}, {"max", o.bus_load_hub_max_pct}};
  j["timing"] = tj.is_null() ? nlohmann::json::object() : tj;
  if (r.spec.kind == ScenarioKind::kSetpointsStop)
    j["failsafe_ms"] = {{"hold_after_last_command", o.stale_hold_after_ms}, {"release_after_last_command", o.stale_release_after_ms}};
  if (r.spec.kind == ScenarioKind::kCanDrop) j["hub"] = {{"received", o.hub_received}, {"dropped", o.hub_dropped}};
  if (r.spec.kind == ScenarioKind::kBridgeKilled)
    j["after_restart"] = {{"mode", o.mode_after_restart >= 0 ? comm::mode_name(o.mode_after_restart) : "-"}, {"faults", comm::fault_names(o.faults_after_restart)}};
  j["log"] = {{"events_published", o.events_published}, {"events_logged", o.events_logged}, {"transitions_logged", o.transitions_logged}};
  j["files"] = r.files;
  if (!r.plant_report.is_null()) j["plant_report"] = r.plant_report;
  return j;
}

void write_scenario_json(const ScenarioResult& r) { write_text_atomically(r.dir + "/scenario.json", scenario_json(r).dump(2) + "\n"); }

nlohmann::json hil_report_json(const std::vector<ScenarioResult>& results, const HilPlan& plan, const std::string& target) {
  nlohmann::json j;
  j["format"] = kHilFormat;
  j["softgrasp"] = build_info_json();
  j["target"] = target;
  j["plan"] = plan.path;
  const Eigen::Quaterniond& q = plan.placement.R_HO;
  j["placement"] = {{"object_position_m", {plan.placement.p_HO_m.x(), plan.placement.p_HO_m.y(), plan.placement.p_HO_m.z()}},
                    {"object_quat_wxyz", {q.w(), q.x(), q.y(), q.z()}},
                    {"finger_of_contact", plan.placement.finger_of_contact},
                    {"azimuth_error_rad", plan.placement.azimuth_error_rad}};
  nlohmann::json s = nlohmann::json::array();
  int pass = 0;
  for (const ScenarioResult& r : results) {
    nlohmann::json sj = scenario_json(r);
    sj.erase("plant_report");  // in each scenario's own scenario.json
    s.push_back(sj);
    pass += r.verdict.passed ? 1 : 0;
  }
  j["scenarios"] = s;
  j["passed"] = pass;
  j["failed"] = static_cast<int>(results.size()) - pass;
  return j;
}

std::string hil_summary(const ScenarioResult& r) {
  const Observation& o = r.obs;
  std::string s = "scenario " + r.spec.name + ": " + (r.verdict.passed ? "PASS" : "FAIL") + " (" + r.verdict.outcome + ")" + strfmt(", %.1f s\n", r.seconds);
  // planned peak: the plan's predicted largest normal force (peak_normal_force_N) or, when it
  // predicts none, its setpoint (marked *); true peak: under the loads (from the mark) and over
  // the whole run (with the closing impact).
  s += "  finger  planned [N]  commanded [N]  F/T [N]  true [N]  planned peak [N]  true peak loads [N]  true peak run [N]  limit [N]"
       "  peak p0 [kPa]  damage [kPa]\n";
  for (int f = 0; f < o.k; ++f) {
    char b[320];
    std::snprintf(b, sizeof b, "  %-6d  %11.3f  %13.3f  %7.3f  %8.3f  %15.3f%s  %19.3f  %17.3f  %9.2f  %13.1f  %12.1f\n", f, o.planned_fn_N[f],
                  o.commanded_fn_N[f], o.have_hold_means ? o.hold_fn_meas_N[f] : NAN, o.have_hold_means ? o.hold_fn_true_N[f] : NAN,
                  o.planned_peak_fn_N[f], o.planned_peak_predicted ? " " : "*", o.load_peak_fn_true_N[f], o.peak_fn_true_N[f], o.limit_fn_N[f],
                  o.peak_pressure_Pa[f] / 1e3, o.damage_pressure_Pa / 1e3);
    s += b;
  }
  if (!o.planned_peak_predicted) s += "  (* the plan predicts no peaks: its setpoint)\n";
  int held = 0;
  for (const LoadStep& l : o.loads) held += l.held ? 1 : 0;
  s += "  loads held " + std::to_string(held) + "/" + std::to_string(o.loads.size()) + strfmt("; object max displacement %.2f mm", o.max_displacement_m * 1e3) +
       strfmt(", rotation %.4f rad\n", o.max_rotation_rad);
  const Timing& t = o.timing;
  s += "  latency ";
  s += t.have_latency ? strfmt("median %.0f us", t.latency_median_us) + strfmt(", p99 %.0f us", t.latency_p99_us) : std::string("-");
  s += "; loop ";
  s += t.have_loop ? strfmt("period %.0f us", t.loop_period_median_us) + strfmt(", jitter (p99-p1) %.0f us", t.loop_jitter_us) + strfmt(", max %.0f us", t.loop_max_us)
                   : std::string("-");
  s += "; bus load ";
  s += t.have_bus ? strfmt("%.1f %% mean", t.bus_load_mean_pct) + strfmt(", %.1f %% max", t.bus_load_max_pct) : std::string("-");
  if (o.bus_load_hub_mean_pct >= 0) s += strfmt(" (hub log %.1f %%)", o.bus_load_hub_mean_pct);
  s += "\n";
  return s;
}

std::string hil_report_table(const std::vector<ScenarioResult>& results) {
  std::string s;
  int pass = 0;
  for (const ScenarioResult& r : results) {
    s += hil_summary(r);
    for (const Check& c : r.verdict.checks) s += std::string("    ") + (c.ok ? "ok   " : "FAIL ") + c.what + (c.detail.empty() ? "" : ": " + c.detail) + "\n";
    s += "  files: " + r.dir + "/{hil.lcmlog, can.log, timeseries.csv, forces.png, object.png, timeline.png, scenario.json}\n\n";
    pass += r.verdict.passed ? 1 : 0;
  }
  s += "hil: " + std::to_string(pass) + " passed, " + std::to_string(static_cast<int>(results.size()) - pass) + " failed\n";
  return s;
}

}  // namespace softgrasp::hil
