#include "softgrasp/sim/integrator.hpp"

#include <algorithm>
#include <cmath>

namespace softgrasp {

const char* to_string(IntegrateStatus s) {
  switch (s) {
    case IntegrateStatus::kOk: return "ok";
    case IntegrateStatus::kStepTooSmall: return "step size below the minimum (stiffness or a discontinuity)";
    case IntegrateStatus::kNonFinite: return "non-finite state";
    case IntegrateStatus::kMaxSteps: return "step limit reached";
  }
  return "?";
}

void IntegratorWorkspace::resize(Eigen::Index n) {
  if (y_stage.size() == n) return;
  for (auto& v : k) v.resize(n);
  y_stage.resize(n);
  y_new.resize(n);
  err.resize(n);
  fsal_valid = false;
}

namespace {

// Dormand-Prince 5(4) tableau (Hairer-Norsett-Wanner, Table II.5.2).
constexpr double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
constexpr double a21 = 1.0 / 5;
constexpr double a31 = 3.0 / 40, a32 = 9.0 / 40;
constexpr double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561, a54 = -212.0 / 729;
constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247, a64 = 49.0 / 176,
                 a65 = -5103.0 / 18656;
constexpr double b1 = 35.0 / 384, b3 = 500.0 / 1113, b4 = 125.0 / 192, b5 = -2187.0 / 6784, b6 = 11.0 / 84;
constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920, e5 = -17253.0 / 339200,
                 e6 = 22.0 / 525, e7 = -1.0 / 40;

IntegrateStatus rk4(OdeSystem& sys, double& t, Eigen::VectorXd& y, double t_end, const IntegratorSettings& s,
                    IntegratorWorkspace& ws, IntegratorStats& st) {
  auto& k = ws.k;
  while (t < t_end) {
    if (st.accepted >= s.max_steps) return IntegrateStatus::kMaxSteps;
    double h = std::min(s.fixed_dt_s, t_end - t);
    // Absorb a remainder below 1e-9 of the step into this one (float round-off of t).
    if (t_end - (t + h) < 1e-9 * s.fixed_dt_s) h = t_end - t;
    sys.rhs(t, y, k[0]);
    ws.y_stage = y + 0.5 * h * k[0];
    sys.rhs(t + 0.5 * h, ws.y_stage, k[1]);
    ws.y_stage = y + 0.5 * h * k[1];
    sys.rhs(t + 0.5 * h, ws.y_stage, k[2]);
    ws.y_stage = y + h * k[2];
    sys.rhs(t + h, ws.y_stage, k[3]);
    ws.y_new = y + (h / 6.0) * (k[0] + 2.0 * k[1] + 2.0 * k[2] + k[3]);
    st.rhs_evals += 4;
    if (!ws.y_new.allFinite()) return IntegrateStatus::kNonFinite;
    y.swap(ws.y_new);
    t = (h == t_end - t) ? t_end : t + h;
    ++st.accepted;
    st.h_last_s = h;
    sys.post_step(t, y);
  }
  return IntegrateStatus::kOk;
}

}  // namespace

IntegrateStatus integrate(OdeSystem& sys, double& t, Eigen::VectorXd& y, double t_end, const IntegratorSettings& s,
                          IntegratorWorkspace& ws, IntegratorStats& st) {
  const Eigen::Index n = y.size();
  ws.resize(n);
  if (s.method == IntegratorMethod::kRk4Fixed) {
    ws.fsal_valid = false;
    return rk4(sys, t, y, t_end, s, ws, st);
  }
  auto& k = ws.k;
  if (!(ws.h > 0.0)) ws.h = s.h_init_s;
  double h = std::min(ws.h, s.h_max_s);
  while (t < t_end) {
    if (st.accepted >= s.max_steps) return IntegrateStatus::kMaxSteps;
    bool last = false;
    if (t + h >= t_end || t_end - (t + h) < 1e-3 * h) {
      h = t_end - t;
      last = true;
    }
    if (!ws.fsal_valid) {
      sys.rhs(t, y, k[0]);
      ++st.rhs_evals;
      ws.fsal_valid = true;
    }
    ws.y_stage = y + h * a21 * k[0];
    sys.rhs(t + c2 * h, ws.y_stage, k[1]);
    ws.y_stage = y + h * (a31 * k[0] + a32 * k[1]);
    sys.rhs(t + c3 * h, ws.y_stage, k[2]);
    ws.y_stage = y + h * (a41 * k[0] + a42 * k[1] + a43 * k[2]);
    sys.rhs(t + c4 * h, ws.y_stage, k[3]);
    ws.y_stage = y + h * (a51 * k[0] + a52 * k[1] + a53 * k[2] + a54 * k[3]);
    sys.rhs(t + c5 * h, ws.y_stage, k[4]);
    ws.y_stage = y + h * (a61 * k[0] + a62 * k[1] + a63 * k[2] + a64 * k[3] + a65 * k[4]);
    sys.rhs(t + h, ws.y_stage, k[5]);
    ws.y_new = y + h * (b1 * k[0] + b3 * k[2] + b4 * k[3] + b5 * k[4] + b6 * k[5]);
    sys.rhs(t + h, ws.y_new, k[6]);
    st.rhs_evals += 6;
    ws.err = h * (e1 * k[0] + e3 * k[2] + e4 * k[3] + e5 * k[4] + e6 * k[5] + e7 * k[6]);
    // RMS of the scaled error (Hairer-Norsett-Wanner II.4, eq. 4.11).
    double sum = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double atol = s.atol.size() == n ? s.atol[i] : 1e-9;
      const double sc = atol + s.rtol * std::max(std::fabs(y[i]), std::fabs(ws.y_new[i]));
      const double r = ws.err[i] / sc;
      sum += r * r;
    }
    const double err = std::sqrt(sum / static_cast<double>(n));
    if (!std::isfinite(err)) {
      // A stage left the domain (e.g. a huge penetration): retry much smaller.
      ++st.rejected;
      h *= 0.1;
      if (h < s.h_min_s) return IntegrateStatus::kNonFinite;
      continue;
    }
    if (err <= 1.0) {
      t = last ? t_end : t + h;
      y.swap(ws.y_new);
      std::swap(k[0], k[6]);  // FSAL
      ++st.accepted;
      st.h_last_s = h;
      if (st.h_min_used_s == 0.0 || h < st.h_min_used_s) st.h_min_used_s = h;
      if (sys.post_step(t, y)) ws.fsal_valid = false;
      const double fac = err > 0.0 ? std::min(5.0, std::max(0.2, 0.9 * std::pow(err, -0.2))) : 5.0;
      if (!last) ws.h = std::min(s.h_max_s, h * fac);
      h = std::min(s.h_max_s, last ? ws.h : h * fac);
    } else {
      ++st.rejected;
      h *= std::max(0.2, 0.9 * std::pow(err, -0.2));
      if (h < s.h_min_s) return IntegrateStatus::kStepTooSmall;
    }
  }
  return IntegrateStatus::kOk;
}

}  // namespace softgrasp
