// hand_protocol_dbc OUT.dbc: the host <-> hand CAN protocol as a DBC file (Vector's CAN database
// format, read by cantools, SavvyCAN, Kvaser and Vector tools), generated at build time from
// core/include/softgrasp_fw/hand_protocol.h, the protocol's one source of truth:
//   - IDs, DLCs and scales are the header's macros (SG_ID_*, SG_DLC_*, SG_SCALE_*), the mode
//     and reason names its enums' values;
//   - every signal's position and width is found by packing a probe with the header's own
//     sg_pack_* function (the field set to all ones in raw units, the rest zero) and reading
//     which bits changed; a signal whose bits are not one contiguous run of the width the table
//     below gives fails the generation, and with it the build.
// So moving or resizing a field in the header moves it in the DBC, and a field the table
// describes wrongly stops the build. Little-endian (Intel, @1) throughout, as the header says.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "softgrasp_fw/hand_protocol.h"

namespace {

struct Signal {
  std::string name;
  int bits;
  bool is_signed;
  double scale;
  std::string unit;
  std::string mux = "";  // "M": multiplexor; "m0", "m1": multiplexed by it
  std::string comment = "";
};

struct Message {
  std::string name;
  uint16_t id;
  uint8_t dlc;
  bool from_host;
  std::vector<Signal> signals;
  // Packs a frame whose signal j holds all ones in its raw units (j < 0: everything zero).
  std::function<void(int j, sg_can_frame_t* f)> probe;
};

sg_can_frame_t zero_frame() {
  sg_can_frame_t f;
  std::memset(&f, 0, sizeof f);
  return f;
}

// All-ones raw value of a field of `bits` bits, in engineering units for the pack function.
float ones(const Signal& s) {
  if (s.is_signed) return -1.0f * static_cast<float>(s.scale);
  return static_cast<float>((1u << s.bits) - 1u) * static_cast<float>(s.scale);
}

std::vector<Message> messages() {
  std::vector<Message> v;
  auto u8 = [](const char* n) { return Signal{n, 8, false, 1.0, ""}; };
  v.push_back({"COMMAND", SG_ID_COMMAND, SG_DLC_COMMAND, true,
               {u8("mode"), u8("finger_mask"), u8("seq"), u8("flags"), {"clear_mask", 16, false, 1.0, ""}, u8("hold_mode")},
               [](int j, sg_can_frame_t* f) {
                 sg_msg_command_t m{};
                 if (j == 0) m.mode = 0xFF;
                 if (j == 1) m.finger_mask = 0xFF;
                 if (j == 2) m.seq = 0xFF;
                 if (j == 3) m.flags = 0xFF;
                 if (j == 4) m.clear_mask = 0xFFFF;
                 if (j == 5) m.hold_mode = 0xFF;
                 sg_pack_command(&m, f);
               }});
  v.push_back({"HOST_HB", SG_ID_HOST_HB, SG_DLC_HOST_HB, true, {u8("counter")},
               [](int j, sg_can_frame_t* f) { sg_pack_host_hb(j == 0 ? 0xFF : 0, f); }});
  v.push_back({"TLM_CFG", SG_ID_TLM_CFG, SG_DLC_TLM_CFG, true,
               {{"tlm_period_ms", 16, false, 1.0, "ms"}, {"status_period_ms", 16, false, 1.0, "ms"}},
               [](int j, sg_can_frame_t* f) {
                 sg_msg_tlm_cfg_t m{};
                 if (j == 0) m.tlm_period_ms = 0xFFFF;
                 if (j == 1) m.status_period_ms = 0xFFFF;
                 sg_pack_tlm_cfg(&m, f);
               }});
  for (uint8_t fi = 0; fi < SG_NUM_FINGERS; ++fi) {
    const std::string s = "_" + std::to_string(fi);
    Message sp{"SP_POINT" + s, static_cast<uint16_t>(SG_ID_SP_POINT + fi), SG_DLC_SP_POINT, true,
               {{"p_HC_x_m", 16, true, SG_SCALE_POS_M, "m"},
                {"p_HC_y_m", 16, true, SG_SCALE_POS_M, "m"},
                {"p_HC_z_m", 16, true, SG_SCALE_POS_M, "m"},
                {"target_is_force", 1, false, 1.0, "", "M", "1: the target is a normal force, 0: a penetration"},
                {"target_penetration_m", 15, false, SG_SCALE_PEN_M, "m", "m0"},
                {"target_force_N", 15, false, SG_SCALE_FORCE_TARGET_N, "N", "m1"}},
               nullptr};
    sp.probe = [fi, sig = sp.signals](int j, sg_can_frame_t* f) {
      sg_msg_sp_point_t m{};
      if (j >= 0 && j < 3) m.p_HC_m[j] = ones(sig[static_cast<size_t>(j)]);
      if (j == 3) m.target_is_force = true;
      if (j == 4) m.target = ones(sig[4]);
      if (j == 5) m.target_is_force = true, m.target = ones(sig[5]);
      sg_pack_sp_point(fi, &m, f);
    };
    v.push_back(sp);
    Message dir{"SP_DIR" + s, static_cast<uint16_t>(SG_ID_SP_DIR + fi), SG_DLC_SP_DIR, true,
                {{"n_H_x", 16, true, SG_SCALE_DIR, ""},
                 {"n_H_y", 16, true, SG_SCALE_DIR, ""},
                 {"n_H_z", 16, true, SG_SCALE_DIR, ""},
                 {"force_limit_N", 16, false, SG_SCALE_FORCE_LIMIT_N, "N"}},
                nullptr};
    dir.probe = [fi, sig = dir.signals](int j, sg_can_frame_t* f) {
      sg_msg_sp_dir_t m{};
      if (j >= 0 && j < 3) m.n_H[j] = ones(sig[static_cast<size_t>(j)]);
      if (j == 3) m.force_limit_N = ones(sig[3]);
      sg_pack_sp_dir(fi, &m, f);
    };
    v.push_back(dir);
    Message g{"GAINS" + s, static_cast<uint16_t>(SG_ID_GAINS + fi), SG_DLC_GAINS, true,
              {{"kp_grasp_N_per_m", 16, false, SG_SCALE_KP, "N/m"},
               {"kd_grasp_Ns_per_m", 16, false, SG_SCALE_KD, "N.s/m"},
               {"kp_pos_N_per_m", 16, false, SG_SCALE_KP, "N/m"},
               {"kd_pos_Ns_per_m", 16, false, SG_SCALE_KD, "N.s/m"}},
              nullptr};
    g.probe = [fi, sig = g.signals](int j, sg_can_frame_t* f) {
      sg_msg_gains_t m{};
      if (j == 0) m.kp_grasp_N_per_m = ones(sig[0]);
      if (j == 1) m.kd_grasp_Ns_per_m = ones(sig[1]);
      if (j == 2) m.kp_pos_N_per_m = ones(sig[2]);
      if (j == 3) m.kd_pos_Ns_per_m = ones(sig[3]);
      sg_pack_gains(fi, &m, f);
    };
    v.push_back(g);
  }
  v.push_back({"STATUS", SG_ID_STATUS, SG_DLC_STATUS, false,
               {u8("mode"), u8("prev_mode"), u8("reason"), u8("counter"), {"faults", 16, false, 1.0, ""}, u8("fault_fingers"),
                u8("ready")},
               [](int j, sg_can_frame_t* f) {
                 sg_msg_status_t m{};
                 uint8_t* b[] = {&m.mode, &m.prev_mode, &m.reason, &m.counter};
                 if (j >= 0 && j < 4) *b[j] = 0xFF;
                 if (j == 4) m.faults = 0xFFFF;
                 if (j == 5) m.fault_fingers = 0xFF;
                 if (j == 6) m.ready = 0xFF;
                 sg_pack_status(&m, f);
               }});
  v.push_back({"HAND_HB", SG_ID_HAND_HB, SG_DLC_HAND_HB, false, {u8("counter"), u8("mode"), {"faults", 16, false, 1.0, ""}},
               [](int j, sg_can_frame_t* f) {
                 sg_pack_hand_hb(j == 0 ? 0xFF : 0, j == 1 ? 0xFF : 0, j == 2 ? 0xFFFF : 0, f);
               }});
  for (uint8_t fi = 0; fi < SG_NUM_FINGERS; ++fi) {
    const std::string s = "_" + std::to_string(fi);
    Message jt{"TLM_JOINTS" + s, static_cast<uint16_t>(SG_ID_TLM_JOINTS + fi), SG_DLC_TLM_JOINTS, false,
               {{"q0_rad", 16, true, SG_SCALE_Q_RAD, "rad"},
                {"q1_rad", 16, true, SG_SCALE_Q_RAD, "rad"},
                {"q2_rad", 16, true, SG_SCALE_Q_RAD, "rad"},
                {"in_contact", 1, false, 1.0, ""},
                {"sensor_ok", 1, false, 1.0, ""},
                {"servos_ok", 1, false, 1.0, ""},
                {"hold_locked", 1, false, 1.0, ""},
                {"contact_step", 8, false, 1.0 / 255.0, ""}},
               nullptr};
    jt.probe = [fi, sig = jt.signals](int j, sg_can_frame_t* f) {
      sg_msg_tlm_joints_t m{};
      if (j >= 0 && j < 3) m.q_rad[j] = ones(sig[static_cast<size_t>(j)]);
      const uint8_t bits[] = {SG_TLM_FLAG_CONTACT, SG_TLM_FLAG_SENSOR_OK, SG_TLM_FLAG_SERVOS_OK, SG_TLM_FLAG_LOCKED};
      if (j >= 3 && j < 7) m.flags = bits[j - 3];
      if (j == 7) m.contact_step = 1.0f;
      sg_pack_tlm_joints(fi, &m, f);
    };
    v.push_back(jt);
    Message fo{"TLM_FORCE" + s, static_cast<uint16_t>(SG_ID_TLM_FORCE + fi), SG_DLC_TLM_FORCE, false,
               {{"force_x_N", 16, true, SG_SCALE_TLM_FORCE_N, "N"},
                {"force_y_N", 16, true, SG_SCALE_TLM_FORCE_N, "N"},
                {"force_z_N", 16, true, SG_SCALE_TLM_FORCE_N, "N"},
                {"normal_force_N", 16, true, SG_SCALE_TLM_FORCE_N, "N", "", "Fn = -n . f, positive when pushing"}},
               nullptr};
    fo.probe = [fi, sig = fo.signals](int j, sg_can_frame_t* f) {
      float v3[3] = {0, 0, 0};
      if (j >= 0 && j < 3) v3[j] = ones(sig[static_cast<size_t>(j)]);
      sg_pack_tlm_force(fi, v3, j == 3 ? ones(sig[3]) : 0.0f, f);
    };
    v.push_back(fo);
    Message tq{"TLM_TORQUE" + s, static_cast<uint16_t>(SG_ID_TLM_TORQUE + fi), SG_DLC_TLM_TORQUE, false,
               {{"torque_x_Nm", 16, true, SG_SCALE_TLM_TORQUE_NM, "N.m"},
                {"torque_y_Nm", 16, true, SG_SCALE_TLM_TORQUE_NM, "N.m"},
                {"torque_z_Nm", 16, true, SG_SCALE_TLM_TORQUE_NM, "N.m"}},
               nullptr};
    tq.probe = [fi, sig = tq.signals](int j, sg_can_frame_t* f) {
      float v3[3] = {0, 0, 0};
      if (j >= 0 && j < 3) v3[j] = ones(sig[static_cast<size_t>(j)]);
      sg_pack_tlm_torque(fi, v3, f);
    };
    v.push_back(tq);
  }
  return v;
}

// The start bit (LSB, Intel numbering) of the bits that differ between frames a and b; -1 when
// they are not one run of `bits` bits.
int changed_run(const sg_can_frame_t& a, const sg_can_frame_t& b, int bits) {
  int first = -1, count = 0, last = -2;
  for (int i = 0; i < 64; ++i) {
    const bool diff = ((a.data[i / 8] ^ b.data[i / 8]) >> (i % 8)) & 1;
    if (!diff) continue;
    if (first < 0) first = i;
    else if (i != last + 1) return -1;
    last = i;
    ++count;
  }
  return count == bits ? first : -1;
}

std::string num(double x) {
  char b[40];
  std::snprintf(b, sizeof b, "%.9g", x);
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: hand_protocol_dbc OUT.dbc\n");
    return 2;
  }
  std::string out =
      "VERSION \"softgrasp hand protocol\"\n\nNS_ :\n\tCM_\n\tVAL_\n\nBS_:\n\nBU_: HOST HAND\n\n";
  std::string comments, values;
  for (const Message& m : messages()) {
    sg_can_frame_t base = zero_frame();
    m.probe(-1, &base);
    if (base.id != m.id || base.dlc != m.dlc) {
      std::fprintf(stderr, "hand_protocol_dbc: %s: packing gives id 0x%X dlc %u, the table 0x%X dlc %u\n", m.name.c_str(), base.id,
                   base.dlc, m.id, m.dlc);
      return 1;
    }
    out += "BO_ " + std::to_string(m.id) + " " + m.name + ": " + std::to_string(m.dlc) + (m.from_host ? " HOST\n" : " HAND\n");
    for (size_t j = 0; j < m.signals.size(); ++j) {
      const Signal& s = m.signals[j];
      sg_can_frame_t f = zero_frame();
      m.probe(static_cast<int>(j), &f);
      // a multiplexed signal's probe also sets its multiplexor: compare with the multiplexor's
      sg_can_frame_t ref = base;
      if (s.mux == "m1") {
        for (size_t k = 0; k < m.signals.size(); ++k)
          if (m.signals[k].mux == "M") m.probe(static_cast<int>(k), &ref);
      }
      const int start = changed_run(ref, f, s.bits);
      if (start < 0 || start + s.bits > 8 * m.dlc) {
        std::fprintf(stderr, "hand_protocol_dbc: %s.%s: the packed bits are not one run of %d bits inside the %u bytes: "
                     "hand_protocol.h and this table disagree\n", m.name.c_str(), s.name.c_str(), s.bits, m.dlc);
        return 1;
      }
      const double lo = s.is_signed ? -std::ldexp(1.0, s.bits - 1) * s.scale : 0.0;
      const double hi = (s.is_signed ? std::ldexp(1.0, s.bits - 1) - 1 : std::ldexp(1.0, s.bits) - 1) * s.scale;
      out += " SG_ " + s.name + (s.mux.empty() ? "" : " " + s.mux) + " : " + std::to_string(start) + "|" + std::to_string(s.bits) +
             "@1" + (s.is_signed ? "-" : "+") + " (" + num(s.scale) + ",0) [" + num(lo) + "|" + num(hi) + "] \"" + s.unit + "\" " +
             (m.from_host ? "HAND" : "HOST") + "\n";
      if (!s.comment.empty())
        comments += "CM_ SG_ " + std::to_string(m.id) + " " + s.name + " \"" + s.comment + "\";\n";
      // The value tables from the protocol's lists (hand_protocol.h: SG_MODE_LIST, SG_REASON_LIST).
      auto pair = [](int number, const char* name) { return std::to_string(number) + " \"" + name + "\" "; };
      if (s.name == "mode" || s.name == "prev_mode") {
#define SG_DBC_VALUE_(name, number, text) + pair(number, #name)
        values += "VAL_ " + std::to_string(m.id) + " " + s.name + " " SG_MODE_LIST(SG_DBC_VALUE_) + ";\n";
      }
      if (s.name == "reason") values += "VAL_ " + std::to_string(m.id) + " reason " SG_REASON_LIST(SG_DBC_VALUE_) + ";\n";
#undef SG_DBC_VALUE_
    }
    out += "\n";
  }
  out += "CM_ \"Generated from firmware/core/include/softgrasp_fw/hand_protocol.h by firmware/tools/hand_protocol_dbc.cpp: do not edit.\";\n";
  out += comments + values;
  const std::string tmp = std::string(argv[1]) + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f || std::fwrite(out.data(), 1, out.size(), f) != out.size() || std::fclose(f) != 0 || std::rename(tmp.c_str(), argv[1]) != 0) {
    std::fprintf(stderr, "hand_protocol_dbc: cannot write %s\n", argv[1]);
    return 1;
  }
  return 0;
}
