#include "softgrasp/comm/log_csv.hpp"

#include <sys/stat.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>

#include <lcm/lcm-cpp.hpp>

#include "softgrasp/bridge_status_t.hpp"
#include "softgrasp/comm/channels.hpp"
#include "softgrasp/comm/lcm_util.hpp"
#include "softgrasp/common/error.hpp"
#include "softgrasp/fingertip_wrench_t.hpp"
#include "softgrasp/grasp_plan_t.hpp"
#include "softgrasp/hand_command_t.hpp"
#include "softgrasp/hand_setpoints_t.hpp"
#include "softgrasp/hand_state_t.hpp"
#include "softgrasp/hand_status_t.hpp"
#include "softgrasp/io/plot.hpp"
#include "softgrasp/load_test_event_t.hpp"

namespace softgrasp::comm {
namespace {

// One CSV row under construction: names and formatted values side by side.
struct Row {
  std::vector<std::string> names, values;
  void num(const std::string& n, double v) {
    char b[40];
    if (std::isnan(v)) std::snprintf(b, sizeof b, "nan");
    else if (std::isinf(v)) std::snprintf(b, sizeof b, v > 0 ? "inf" : "-inf");
    else std::snprintf(b, sizeof b, "%.12g", v);
    names.push_back(n);
    values.push_back(b);
  }
  void integer(const std::string& n, int64_t v) {
    names.push_back(n);
    values.push_back(std::to_string(v));
  }
  void text(const std::string& n, const std::string& v) {
    std::string q = "\"";
    for (char c : v) q += c == '"' ? std::string("\"\"") : std::string(1, c == '\n' ? ' ' : c);
    names.push_back(n);
    values.push_back(q + "\"");
  }
  template <typename T>
  void arr(const std::string& n, const T* v, int len) {
    for (int i = 0; i < len; ++i) num(n + "_" + std::to_string(i), static_cast<double>(v[i]));
  }
  template <typename T>
  void arr2(const std::string& n, const T (*v)[3], int rows) {
    for (int i = 0; i < rows; ++i) arr(n + "_" + std::to_string(i), v[i], 3);
  }
  void boolean_arr(const std::string& n, const int8_t* v, int len) {
    for (int i = 0; i < len; ++i) integer(n + "_" + std::to_string(i), v[i] ? 1 : 0);
  }
};

using Rows = std::vector<Row>;

void fields(const hand_state_t& m, Rows& out) {
  Row r;
  r.integer("utime", m.utime);
  r.integer("mode", m.mode);
  r.integer("faults", m.faults);
  r.integer("fingers_valid", m.fingers_valid);
  r.arr2("q_rad", m.q_rad, 3);
  r.arr2("p_tip_m", m.p_tip_m, 3);
  r.boolean_arr("in_contact", m.in_contact, 3);
  r.arr("contact_step", m.contact_step, 3);
  r.boolean_arr("sensor_ok", m.sensor_ok, 3);
  r.boolean_arr("servos_ok", m.servos_ok, 3);
  out.push_back(r);
}

void fields(const fingertip_wrench_t& m, Rows& out) {
  Row r;
  r.integer("utime", m.utime);
  r.integer("fingers_valid", m.fingers_valid);
  r.arr2("force_N", m.force_N, 3);
  r.arr2("torque_Nm", m.torque_Nm, 3);
  r.arr("normal_force_N", m.normal_force_N, 3);
  out.push_back(r);
}

void fields(const hand_status_t& m, Rows& out) {
  Row r;
  r.integer("utime", m.utime);
  r.integer("mode", m.mode);
  r.integer("prev_mode", m.prev_mode);
  r.integer("reason", m.reason);
  r.integer("counter", m.counter);
  r.integer("faults", m.faults);
  r.integer("fault_fingers", m.fault_fingers);
  r.integer("ready", m.ready);
  r.integer("missed_transitions", m.missed_transitions);
  r.text("text", m.text);
  out.push_back(r);
}

void fields(const hand_command_t& m, Rows& out) {
  Row r;
  r.integer("utime", m.utime);
  r.integer("seq", m.seq);
  r.integer("mode", m.mode);
  r.integer("finger_mask", m.finger_mask);
  r.integer("clear_faults", m.clear_faults ? 1 : 0);
  r.integer("clear_mask", m.clear_mask);
  r.integer("tare", m.tare ? 1 : 0);
  r.arr("force_limit_N", m.force_limit_N, 3);
  r.integer("send_gains", m.send_gains ? 1 : 0);
  r.arr("kp_grasp_N_per_m", m.kp_grasp_N_per_m, 3);
  r.arr("kd_grasp_Ns_per_m", m.kd_grasp_Ns_per_m, 3);
  r.arr("kp_pos_N_per_m", m.kp_pos_N_per_m, 3);
  r.arr("kd_pos_Ns_per_m", m.kd_pos_Ns_per_m, 3);
  r.integer("tlm_period_ms", m.tlm_period_ms);
  r.integer("status_period_ms", m.status_period_ms);
  out.push_back(r);
}

void fields(const hand_setpoints_t& m, Rows& out) {
  Row r;
  r.integer("utime", m.utime);
  r.integer("seq", m.seq);
  r.integer("finger_mask", m.finger_mask);
  for (int f = 0; f < 3; ++f) {
    const std::string s = std::to_string(f);
    r.arr("p_HC_m_" + s, m.finger[f].p_HC_m, 3);
    r.arr("n_H_" + s, m.finger[f].n_H, 3);
    r.integer("target_is_force_" + s, m.finger[f].target_is_force ? 1 : 0);
    r.num("target_" + s, m.finger[f].target);
  }
  out.push_back(r);
}

void fields(const grasp_plan_t& m, Rows& out) {
  for (int i = 0; i < m.num_contacts; ++i) {
    const plan_contact_t& c = m.contacts[static_cast<size_t>(i)];
    Row r;
    r.integer("utime", m.utime);
    r.text("source", m.source);
    r.text("criterion", m.criterion);
    r.integer("feasible", m.feasible ? 1 : 0);
    r.num("quality", m.quality);
    r.num("margin", m.margin);
    r.integer("num_contacts", m.num_contacts);
    r.integer("contact", i);
    r.arr("point_m", c.point_m, 3);
    r.arr("push_dir", c.push_dir, 3);
    r.arr("surface_rad", c.surface_rad, 2);
    r.num("mu", c.mu);
    r.integer("soft", c.soft ? 1 : 0);
    r.num("planned_normal_force_N", c.planned_normal_force_N);
    r.num("normal_force_limit_N", c.normal_force_limit_N);
    r.num("penetration_setpoint_m", c.penetration_setpoint_m);
    out.push_back(r);
  }
}

void fields(const bridge_status_t& m, Rows& out) {
  Row r;
  r.integer("utime", m.utime);
  r.text("can_url", m.can_url);
  r.text("can_state", m.can_state);
  r.integer("hand_alive", m.hand_alive ? 1 : 0);
  r.integer("hand_silent_us", m.hand_silent_us);
  r.integer("host_active", m.host_active ? 1 : 0);
  r.integer("can_rx_frames", m.can_rx_frames);
  r.integer("can_tx_frames", m.can_tx_frames);
  r.integer("can_tx_failures", m.can_tx_failures);
  r.integer("can_malformed", m.can_malformed);
  r.integer("can_unknown_id", m.can_unknown_id);
  r.integer("lcm_malformed", m.lcm_malformed);
  r.integer("can_reopens", m.can_reopens);
  r.text("last_error", m.last_error);
  out.push_back(r);
}

void fields(const load_test_event_t& m, Rows& out) {
  Row r;
  r.integer("utime", m.utime);
  r.text("test_id", m.test_id);
  r.integer("step", m.step);
  r.text("kind", m.kind);
  r.arr("wrench", m.wrench, 6);
  r.arr("displacement_m", m.displacement_m, 3);
  r.num("rotation_rad", m.rotation_rad);
  r.integer("held", m.held ? 1 : 0);
  r.text("note", m.note);
  out.push_back(r);
}

struct Decoder {
  const char* name;
  int64_t hash;
  std::function<DecodeStatus(const void*, size_t, Rows&)> decode;
};

template <typename T>
Decoder decoder(const char* name) {
  return {name, T::getHash(), [](const void* d, size_t n, Rows& out) {
            T m;
            const DecodeStatus st = decode_checked(d, n, m);
            if (st == DecodeStatus::kOk) fields(m, out);
            return st;
          }};
}

const std::vector<Decoder>& decoders() {
  static const std::vector<Decoder> table = {
      decoder<grasp_plan_t>("grasp_plan_t"),         decoder<hand_setpoints_t>("hand_setpoints_t"),
      decoder<hand_command_t>("hand_command_t"),     decoder<hand_state_t>("hand_state_t"),
      decoder<fingertip_wrench_t>("fingertip_wrench_t"), decoder<hand_status_t>("hand_status_t"),
      decoder<bridge_status_t>("bridge_status_t"),   decoder<load_test_event_t>("load_test_event_t")};
  return table;
}

std::string file_name_of(const std::string& channel) {
  std::string s;
  for (char c : channel) s += (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.') ? c : '_';
  if (s.empty() || s[0] == '.') s = "_" + s;
  return s + ".csv";
}

struct ChannelText {
  const Decoder* dec = nullptr;
  std::vector<std::string> header;
  std::string text;
  int64_t rows = 0;
  bool reported_mix = false;
};

void write_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw InputError("--out", "cannot write '" + path + "': " + std::strerror(errno));
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  if (std::fclose(f) != 0 || !ok || std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw InputError("--out", "cannot write '" + path + "'");
  }
}

}  // namespace

std::vector<std::pair<std::string, int64_t>> known_types() {
  std::vector<std::pair<std::string, int64_t>> v;
  for (const Decoder& d : decoders()) v.emplace_back(d.name, d.hash);
  return v;
}

LogCsvResult log_to_csv(const std::string& log_path, const std::string& out_dir) {
  struct stat sb{};
  if (stat(log_path.c_str(), &sb) != 0 || !S_ISREG(sb.st_mode))
    throw InputError("", "cannot read '" + log_path + "' (no such file)");
  lcm::LogFile log(log_path, "r");
  if (!log.good()) throw InputError("", "cannot open '" + log_path + "' as an LCM log");
  LogCsvResult res;
  std::map<std::string, ChannelText> chans;
  int64_t t_first = -1;
  while (const lcm::LogEvent* ev = log.readNextEvent()) {
    ++res.events;
    if (t_first < 0) t_first = ev->timestamp;
    const int64_t fp = fingerprint_of(ev->data, static_cast<size_t>(ev->datalen));
    const Decoder* dec = nullptr;
    for (const Decoder& d : decoders())
      if (d.hash == fp) dec = &d;
    if (!dec) {
      if (res.unknown_type++ < 8) res.notes.push_back("event " + std::to_string(res.events) + " on " + ev->channel + ": not a softgrasp type (skipped)");
      continue;
    }
    ChannelText& ct = chans[ev->channel];
    if (ct.dec && ct.dec != dec) {
      ++res.malformed;
      if (!ct.reported_mix) {
        ct.reported_mix = true;
        res.notes.push_back("channel " + ev->channel + " carries " + ct.dec->name + " and also " + dec->name + " (the latter skipped)");
      }
      continue;
    }
    Rows rows;
    const DecodeStatus st = dec->decode(ev->data, static_cast<size_t>(ev->datalen), rows);
    if (st != DecodeStatus::kOk) {
      if (res.malformed++ < 8)
        res.notes.push_back("event " + std::to_string(res.events) + " on " + ev->channel + " (" + dec->name + "): " + to_string(st) + " (skipped)");
      continue;
    }
    const double t_s = static_cast<double>(ev->timestamp - t_first) / 1e6;
    for (Row& r : rows) {
      if (!ct.dec) {
        ct.dec = dec;
        ct.header = r.names;
        ct.text = "t_s";
        for (const std::string& n : r.names) ct.text += "," + n;
        ct.text += "\n";
      }
      char b[32];
      std::snprintf(b, sizeof b, "%.6f", t_s);
      ct.text += b;
      for (const std::string& v : r.values) ct.text += "," + v;
      ct.text += "\n";
      ++ct.rows;
    }
  }
  if (res.events == 0) throw InputError("", "'" + log_path + "' holds no LCM events (not an LCM log, or empty)");
  if (mkdir(out_dir.c_str(), 0777) != 0 && errno != EEXIST)
    throw InputError("--out", "cannot create directory '" + out_dir + "': " + std::strerror(errno));
  for (auto& [name, ct] : chans) {
    if (!ct.dec) continue;
    const std::string path = out_dir + "/" + file_name_of(name);
    write_atomically(path, ct.text);
    res.channels[name] = LogCsvChannel{ct.dec->name, path, ct.rows};
  }
  return res;
}

std::vector<std::string> plot_log_csv(const LogCsvResult& r, const std::string& out_dir) {
  std::vector<std::string> out;
  const LogCsvChannel* wrench = nullptr;
  const LogCsvChannel* state = nullptr;
  for (const auto& [name, c] : r.channels) {
    if (c.type == "fingertip_wrench_t" && (!wrench || name == channels::kWrench)) wrench = &c;
    if (c.type == "hand_state_t" && (!state || name == channels::kHandState)) state = &c;
  }
  if (!wrench && !state)
    throw InputError("--plot", "the log holds no fingertip_wrench_t or hand_state_t channel: nothing to plot");
  if (wrench) {
    PlotSpec s;
    s.title = "fingertip forces (" + wrench->file + ")";
    s.x_label = "log time (s)";
    s.panels.push_back({"measured normal force per finger", "force (N)", {"normal_force_N_*"}, {}});
    for (int f = 0; f < 3; ++f)
      s.panels.push_back({"finger " + std::to_string(f) + " force, hand frame (x y z)", "force (N)",
                          {"force_N_" + std::to_string(f) + "_*"}, {}});
    const std::string png = out_dir + "/forces.png";
    plot_csv(wrench->file, png, s);
    out.push_back(png);
  }
  if (state) {
    PlotSpec s;
    s.title = "joint states (" + state->file + ")";
    s.x_label = "log time (s)";
    for (int f = 0; f < 3; ++f)
      s.panels.push_back({"finger " + std::to_string(f) + " joint angles", "angle (rad)", {"q_rad_" + std::to_string(f) + "_*"}, {}});
    s.panels.push_back({"hand mode (0 IDLE 1 APPROACH 2 GRASP 3 HOLD 4 RELEASE)", "mode", {"mode"}, {}});
    const std::string png = out_dir + "/joints.png";
    plot_csv(state->file, png, s);
    out.push_back(png);
  }
  return out;
}

}  // namespace softgrasp::comm
