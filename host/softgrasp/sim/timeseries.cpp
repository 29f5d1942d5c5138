#include "softgrasp/sim/timeseries.hpp"

#include <charconv>
#include <cstdio>

namespace softgrasp {

std::vector<std::string> timeseries_columns(const SimModel& m, const SimData& d) {
  std::vector<std::string> c = {"t_s",        "object_x_m",  "object_y_m",  "object_z_m",  "object_qw",
                                "object_qx",  "object_qy",   "object_qz",   "object_vx_m_s", "object_vy_m_s",
                                "object_vz_m_s", "object_wx_rad_s", "object_wy_rad_s", "object_wz_rad_s"};
  for (const FingerModel& f : m.hand.fingers)
    for (const JointModel& j : f.joints) {
      const char* u = j.type == JointType::kRevolute ? "rad" : "m";
      c.push_back(f.name + "_" + j.name + "_q_" + u);
      c.push_back(f.name + "_" + j.name + "_qd_" + u + "_s");
    }
  for (size_t i = 0; i < m.hand.fingers.size(); ++i) {
    const std::string p = "contact" + std::to_string(i) + "_";
    for (const char* s : {"penetration_m", "fn_N", "ft_N", "fx_N", "fy_N", "fz_N", "torsion_Nm", "slipping", "slip_m"})
      c.push_back(p + s);
  }
  for (const std::string& s : d.controller->channel_names()) c.push_back(s);
  c.push_back("energy_J");
  c.push_back("max_penetration_m");
  c.push_back("slip_events");
  return c;
}

std::vector<double> timeseries_row(const SimModel& m, SimData& d) {
  evaluate(m, d);
  const double E = total_energy(m, d, true);
  const RigidBodyState o = object_state(m, d);
  std::vector<double> r = {d.t_s,        o.p_W_m.x(),  o.p_W_m.y(),     o.p_W_m.z(),     o.q_WB.w(),
                           o.q_WB.x(),   o.q_WB.y(),   o.q_WB.z(),      o.v_W_m_s.x(),   o.v_W_m_s.y(),
                           o.v_W_m_s.z(), o.w_W_rad_s.x(), o.w_W_rad_s.y(), o.w_W_rad_s.z()};
  for (size_t i = 0; i < m.hand.fingers.size(); ++i) {
    const Eigen::VectorXd q = finger_q(m, d, static_cast<int>(i)), qd = finger_qd(m, d, static_cast<int>(i));
    for (int j = 0; j < q.size(); ++j) {
      r.push_back(q[j]);
      r.push_back(qd[j]);
    }
  }
  for (size_t i = 0; i < m.hand.fingers.size(); ++i) {
    const ContactEval& c = d.contacts[i];
    r.push_back(c.delta_n_m);
    r.push_back(c.fn_N);
    r.push_back(c.ft_tip_W_N.norm());
    r.push_back(c.f_obj_W_N.x());
    r.push_back(c.f_obj_W_N.y());
    r.push_back(c.f_obj_W_N.z());
    r.push_back(c.torsion_Nm);
    r.push_back(c.slipping ? 1.0 : 0.0);
    r.push_back(slip_distance_m(m, d, static_cast<int>(i)));
  }
  for (double v : d.ctl_out.channels) r.push_back(v);
  r.push_back(E);
  r.push_back(d.diag.max_penetration_m);
  r.push_back(static_cast<double>(d.diag.slip_events));
  return r;
}

std::string csv_header(const std::vector<std::string>& columns) {
  std::string s;
  for (size_t i = 0; i < columns.size(); ++i) s += (i ? "," : "") + columns[i];
  return s + "\n";
}

std::string csv_row(const std::vector<double>& row) {
  std::string s;
  s.reserve(16 * row.size());
  char buf[32];
  for (size_t i = 0; i < row.size(); ++i) {
    // std::to_chars with a precision is printf's %.9g (C++17 [charconv.to.chars]), without its
    // locale and format parsing: a third of the CSV's cost.
    const auto r = std::to_chars(buf, buf + sizeof buf, row[i], std::chars_format::general, 9);
    if (i) s += ',';
    s.append(buf, r.ptr);
  }
  return s + "\n";
}

}  // namespace softgrasp
