#include "softgrasp/comm/log_csv.hpp"

#include <sys/stat.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>

#include <lcm/lcm-cpp.hpp>

#include "softgrasp/comm/channels.hpp"
#include "softgrasp/comm/hand_text.hpp"
#include "softgrasp/comm/lcm_log_reader.hpp"
#include "softgrasp/comm/lcm_util.hpp"
#include "softgrasp/common/error.hpp"
#include "softgrasp/io/plot.hpp"
#include "lcm_csv_includes.inc"

namespace softgrasp::comm {
namespace {

// One CSV row under construction: names and formatted values side by side.
struct Row {
  std::vector<std::string> names, values;
  void num(const std::string& n, double v) {
    char b[40];
    if (std::isnan(v)) std::snprintf(b, sizeof b, "nan");
    else if (std::isinf(v)) std::snprintf(b, sizeof b, v > 0 ? "inf" : "-inf");
    else std::snprintf(b, sizeof b, "%.17g", v);  // every bit of the double (floats widen exactly)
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
};

using Rows = std::vector<Row>;

// fields(const T&, Rows&) for every message type, generated from lcm_types/*.lcm by
// tools/lcm_csv_gen.py (the flattening rules are in log_csv.hpp).
#include "lcm_csv_fields.inc"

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
  static const std::vector<Decoder> table = {SOFTGRASP_LCM_CSV_DECODERS};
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
  int64_t t_first_us = -1;  // the channel's first decoded event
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

LogCsvResult log_to_csv(const std::string& log_path, const std::string& out_dir, const LogCsvOptions& opt) {
  struct stat sb{};
  if (stat(log_path.c_str(), &sb) != 0 || !S_ISREG(sb.st_mode))
    throw InputError("", "cannot read '" + log_path + "' (no such file)");
  LcmLogReader log(log_path);
  LogCsvResult res;
  std::map<std::string, ChannelText> chans;
  int64_t t_first = -1;
  LogEvent event;
  const LogEvent* ev = &event;
  while (log.next(event)) {
    ++res.events;
    if (t_first < 0) t_first = ev->timestamp_us;
    const int64_t fp = fingerprint_of(ev->data, ev->size);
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
    const DecodeStatus st = dec->decode(ev->data, ev->size, rows);
    if (st != DecodeStatus::kOk) {
      if (res.malformed++ < 8)
        res.notes.push_back("event " + std::to_string(res.events) + " on " + ev->channel + " (" + dec->name + "): " + to_string(st) + " (skipped)");
      continue;
    }
    if (ct.t_first_us < 0) ct.t_first_us = ev->timestamp_us;
    const int64_t origin_us = opt.origin == LogCsvOptions::Origin::kChannel ? ct.t_first_us
                              : opt.origin == LogCsvOptions::Origin::kLog   ? t_first
                                                                            : opt.t0_us;
    const double t_s = static_cast<double>(ev->timestamp_us - origin_us) / 1e6;
    for (Row& r : rows) {
      if (!ct.dec) {
        ct.dec = dec;
        ct.header = r.names;
        ct.text = "t_s";
        for (const std::string& n : r.names) ct.text += "," + n;
        ct.text += "\n";
      }
      char b[32];
      std::snprintf(b, sizeof b, "%.17g", t_s);
      ct.text += b;
      for (const std::string& v : r.values) ct.text += "," + v;
      ct.text += "\n";
      ++ct.rows;
    }
  }
  for (const LogGap& g : log.gaps()) {
    res.skipped_bytes += static_cast<int64_t>(g.to - g.from);
    ++res.skipped_regions;
    if (g.events_lost > 0) res.events_lost += g.events_lost;
    if (res.skipped_regions <= 8)
      res.notes.push_back("bytes " + std::to_string(g.from) + ".." + std::to_string(g.to) + " skipped (" + std::to_string(g.to - g.from) +
                          " bytes" + (g.events_lost >= 0 ? ", " + std::to_string(g.events_lost) + " events lost by their numbers" : std::string()) +
                          "): " + g.why);
  }
  if (res.skipped_regions > 8) res.notes.push_back(std::to_string(res.skipped_regions - 8) + " more skipped regions");
  res.truncation = log.truncation();
  if (!res.truncation.empty()) res.notes.push_back("truncated: " + res.truncation);
  if (res.events == 0)
    throw InputError("", "'" + log_path + "' holds no LCM events (not an LCM log, or empty" +
                             (log.gaps().empty() ? std::string() : ": " + log.gaps().front().why) + ")");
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

std::vector<std::string> plot_log_csv(const LogCsvResult& r, const std::string& out_dir, const std::string& format) {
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
    // A finger whose force did not arrive in a cycle is a gap, not a drop to 0 N (issue 18).
    for (int f = 0; f < 3; ++f)
      s.masks.push_back({{"normal_force_N_" + std::to_string(f), "force_N_" + std::to_string(f) + "_*"}, "fingers_valid", f});
    const std::string png = out_dir + "/forces." + format;
    plot_csv(wrench->file, png, s);
    out.push_back(png);
  }
  if (state) {
    PlotSpec s;
    s.title = "joint states (" + state->file + ")";
    s.x_label = "log time (s)";
    for (int f = 0; f < 3; ++f)
      s.panels.push_back({"finger " + std::to_string(f) + " joint angles", "angle (rad)", {"q_rad_" + std::to_string(f) + "_*"}, {}});
    s.panels.push_back({"hand mode (" + mode_legend() + ")", "mode", {"mode"}, {}});
    for (int f = 0; f < 3; ++f) s.masks.push_back({{"q_rad_" + std::to_string(f) + "_*"}, "fingers_valid", f});
    const std::string png = out_dir + "/joints." + format;
    plot_csv(state->file, png, s);
    out.push_back(png);
  }
  return out;
}

}  // namespace softgrasp::comm
