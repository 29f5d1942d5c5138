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
  for (Eigen::VectorXd* v : {&y_stage, &y_new, &err, &f_new, &y_interp, &dense_e}) v->resize(n);
  fsal_valid = false;
  g_valid = false;
}

void hermite_interpolate(const Eigen::VectorXd& y0, const Eigen::VectorXd& f0, const Eigen::VectorXd& y1,
                         const Eigen::VectorXd& f1, double h, double th, Eigen::VectorXd& out) {
  // u(theta) = (1 - theta) y0 + theta y1
  //          + theta (theta - 1) ((1 - 2 theta)(y1 - y0) + (theta - 1) h f0 + theta h f1)   (HNW II.6 eq. 6.7)
  const double a = th * (th - 1.0);
  out = (1.0 - th - a * (1.0 - 2.0 * th)) * y0 + (th + a * (1.0 - 2.0 * th)) * y1 + (a * (th - 1.0) * h) * f0 +
        (a * th * h) * f1;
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

// Shampine's (1986) fourth-order continuous extension of the pair, as in Hairer's DOPRI5
// (HNW II.6, Table 6.1's method with its dense output): with the step's own stages, no further
// evaluation,
//   u(theta) = y0 + theta (D + (1 - theta) (B + theta (C + (1 - theta) E))),
//   D = y1 - y0,  B = h k1 - D,  C = D - h k7 - B,  E = h (d1 k1 + d3 k3 + d4 k4 + d5 k5 + d6 k6 + d7 k7).
// Without E it is the cubic Hermite interpolant (HNW eq. 6.7); E lifts its local error from
// O(h^4) to O(h^5), which is what locating an event or sampling inside a long step needs.
constexpr double d1 = -12715105075.0 / 11282082432.0, d3 = 87487479700.0 / 32700410799.0,
                 d4 = -10690763975.0 / 1880347072.0, d5 = 701980252875.0 / 199316789632.0,
                 d6 = -1453857185.0 / 822651844.0, d7 = 69997945.0 / 29380423.0;

// One Dormand-Prince step of size h from (t, y) with k[0] = f(t, y): ws.y_new and
// k[6] = f(t + h, y_new) (FSAL). Returns the RMS of the scaled error (HNW II.4, eq. 4.11).
double dp5_step(OdeSystem& sys, double t, const Eigen::VectorXd& y, double h, const IntegratorSettings& s,
                IntegratorWorkspace& ws, IntegratorStats& st) {
  auto& k = ws.k;
  const Eigen::Index n = y.size();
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
  double sum = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double atol = s.atol.size() == n ? s.atol[i] : 1e-9;
    const double sc = atol + s.rtol * std::max(std::fabs(y[i]), std::fabs(ws.y_new[i]));
    const double r = ws.err[i] / sc;
    sum += r * r;
  }
  return std::sqrt(sum / static_cast<double>(n));
}

// E of the continuous extension above for the step just taken (its stages in ws.k), into ws.dense_e.
void dense_extension(double h, IntegratorWorkspace& ws) {
  const auto& k = ws.k;
  ws.dense_e = h * (d1 * k[0] + d3 * k[2] + d4 * k[3] + d5 * k[4] + d6 * k[5] + d7 * k[6]);
}

// The state at t0 + theta h on the step's interpolant: the cubic Hermite one, plus Shampine's
// fourth-order term when e (dense_extension) is given (Dormand-Prince steps; RK4's are cubic).
void interpolate(const Eigen::VectorXd& y0, const Eigen::VectorXd& f0, const Eigen::VectorXd& y1,
                 const Eigen::VectorXd& f1, double h, double th, const Eigen::VectorXd* e, Eigen::VectorXd& out) {
  hermite_interpolate(y0, f0, y1, f1, h, th, out);
  if (e) {
    const double s = th * (1.0 - th);
    out += (s * s) * *e;
  }
}

// Classical RK4 from (t, y): ws.y_new; k[0] = f(t, y).
void rk4_step(OdeSystem& sys, double t, const Eigen::VectorXd& y, double h, IntegratorWorkspace& ws,
              IntegratorStats& st) {
  auto& k = ws.k;
  sys.rhs(t, y, k[0]);
  ws.y_stage = y + 0.5 * h * k[0];
  sys.rhs(t + 0.5 * h, ws.y_stage, k[1]);
  ws.y_stage = y + 0.5 * h * k[1];
  sys.rhs(t + 0.5 * h, ws.y_stage, k[2]);
  ws.y_stage = y + h * k[2];
  sys.rhs(t + h, ws.y_stage, k[3]);
  ws.y_new = y + (h / 6.0) * (k[0] + 2.0 * k[1] + 2.0 * k[2] + k[3]);
  st.rhs_evals += 4;
}

// The first switching function that rose from g < 0 (in a) to g >= 0 (in b); -1: none.
int first_crossing(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  for (Eigen::Index j = 0; j < a.size(); ++j)
    if (a[j] < 0.0 && b[j] >= 0.0) return static_cast<int>(j);
  return -1;
}

// The earliest rise on the step's interpolant (y0, f0) -> (y1, f1) over [t0, t0 + h], by
// bisection on theta to ~1e-13 of the step: returns theta at the right end of the last bracket,
// where ws.g_new then holds g (the functions that rose there fire together: simultaneous
// switches, e.g. two mirror-symmetric fingers touching at once, stay simultaneous), and in j the
// first of them.
double locate_event(OdeSystem& sys, double t0, double h, const Eigen::VectorXd& y0, const Eigen::VectorXd& f0,
                    const Eigen::VectorXd& y1, const Eigen::VectorXd& f1, const Eigen::VectorXd* e,
                    IntegratorWorkspace& ws, int& j) {
  double lo = 0.0, hi = 1.0;
  j = first_crossing(ws.g_old, ws.g_new);
  for (int it = 0; it < 45 && hi - lo > 1e-13; ++it) {
    const double mid = 0.5 * (lo + hi);
    interpolate(y0, f0, y1, f1, h, mid, e, ws.y_interp);
    sys.event_values(t0 + mid * h, ws.y_interp, ws.g_try.data());
    const int jc = first_crossing(ws.g_old, ws.g_try);
    if (jc >= 0) {
      hi = mid;
      j = jc;
      ws.g_new.swap(ws.g_try);
    } else {
      lo = mid;
    }
  }
  return hi;
}

// Fires every function that rose from g_old to g_new (located: g_new at the event time), then
// those that have risen at the step's end state as well (a switch a round-off after the first
// one, which the next step would not see rise).
void fire_events(OdeSystem& sys, double t, Eigen::VectorXd& y, IntegratorWorkspace& ws, IntegratorStats& st) {
  const Eigen::Index ne = ws.g_old.size();
  for (Eigen::Index j = 0; j < ne; ++j)
    if (ws.g_old[j] < 0.0 && ws.g_new[j] >= 0.0) {
      sys.apply_event(static_cast<int>(j), t, y);
      ++st.events;
    }
  sys.event_values(t, y, ws.g_try.data());
  for (Eigen::Index j = 0; j < ne; ++j)
    if (ws.g_old[j] < 0.0 && ws.g_new[j] < 0.0 && ws.g_try[j] >= 0.0) {
      sys.apply_event(static_cast<int>(j), t, y);
      ++st.events;
    }
  ws.g_valid = false;
}

void deliver_samples(DenseSampler* sp, double t0, double h, const Eigen::VectorXd& y0, const Eigen::VectorXd& f0,
                     const Eigen::VectorXd& y1, const Eigen::VectorXd& f1, const Eigen::VectorXd* e,
                     IntegratorWorkspace& ws) {
  if (!sp || !sp->sample) return;
  const double t1 = t0 + h, eps = 1e-12 * std::max(1.0, std::fabs(t1));
  for (double ts = sp->next_t_s(); ts <= t1 + eps; ts = sp->next_t_s()) {
    const double th = std::clamp((ts - t0) / h, 0.0, 1.0);
    interpolate(y0, f0, y1, f1, h, th, e, ws.y_interp);
    sp->sample(ts, ws.y_interp);
    ++sp->delivered;
  }
}

bool sample_due(const DenseSampler* sp, double t1) {
  return sp && sp->sample && sp->next_t_s() <= t1 + 1e-12 * std::max(1.0, std::fabs(t1));
}

// g at the current (t, y) when not known (the start, after an event or a projection).
void prepare_events(OdeSystem& sys, double t, const Eigen::VectorXd& y, IntegratorWorkspace& ws) {
  const int ne = sys.event_count();
  if (ws.g_old.size() != ne) {
    ws.g_old.resize(ne);
    ws.g_new.resize(ne);
    ws.g_try.resize(ne);
    ws.g_valid = false;
  }
  if (ws.g_valid) return;
  sys.event_values(t, y, ws.g_old.data());
  ws.g_valid = true;
}

IntegrateStatus rk4(OdeSystem& sys, double& t, Eigen::VectorXd& y, double t_end, const IntegratorSettings& s,
                    IntegratorWorkspace& ws, IntegratorStats& st, DenseSampler* sp) {
  auto& k = ws.k;
  while (t < t_end) {
    if (st.accepted >= s.max_steps) return IntegrateStatus::kMaxSteps;
    double h = std::min(s.fixed_dt_s, t_end - t);
    // Absorb a remainder below 1e-9 of the step into this one (float round-off of t).
    if (t_end - (t + h) < 1e-9 * s.fixed_dt_s) h = t_end - t;
    const bool armed = sys.events_armed();
    if (armed) prepare_events(sys, t, y, ws);
    rk4_step(sys, t, y, h, ws, st);
    if (!ws.y_new.allFinite()) return IntegrateStatus::kNonFinite;
    int j = -1;
    if (armed) {
      sys.event_values(t + h, ws.y_new, ws.g_new.data());
      if (first_crossing(ws.g_old, ws.g_new) >= 0) {
        sys.rhs(t + h, ws.y_new, ws.f_new);
        ++st.rhs_evals;
        h *= locate_event(sys, t, h, y, k[0], ws.y_new, ws.f_new, nullptr, ws, j);
        rk4_step(sys, t, y, h, ws, st);  // redo to the located time
      }
    }
    if (sample_due(sp, t + h)) {
      sys.rhs(t + h, ws.y_new, ws.f_new);
      ++st.rhs_evals;
      deliver_samples(sp, t, h, y, k[0], ws.y_new, ws.f_new, nullptr, ws);
    }
    y.swap(ws.y_new);
    t = (j < 0 && h == t_end - t) ? t_end : t + h;
    ++st.accepted;
    st.h_last_s = h;
    const bool projected = sys.post_step(t, y);
    if (j >= 0) {
      fire_events(sys, t, y, ws, st);  // after the step's own projections: the events begin the next step
    } else if (armed) {
      ws.g_old.swap(ws.g_new);
      if (projected) ws.g_valid = false;
    }
  }
  return IntegrateStatus::kOk;
}

}  // namespace

IntegrateStatus integrate(OdeSystem& sys, double& t, Eigen::VectorXd& y, double t_end, const IntegratorSettings& s,
                          IntegratorWorkspace& ws, IntegratorStats& st, DenseSampler* sp) {
  const Eigen::Index n = y.size();
  ws.resize(n);
  if (s.method == IntegratorMethod::kRk4Fixed) {
    ws.fsal_valid = false;
    return rk4(sys, t, y, t_end, s, ws, st, sp);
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
    const bool armed = sys.events_armed();
    if (armed) prepare_events(sys, t, y, ws);
    if (!ws.fsal_valid) {
      sys.rhs(t, y, k[0]);
      ++st.rhs_evals;
      ws.fsal_valid = true;
    }
    const double err = dp5_step(sys, t, y, h, s, ws, st);
    if (!std::isfinite(err)) {
      // A stage left the domain (e.g. a huge penetration): retry much smaller.
      ++st.rejected;
      h *= 0.1;
      if (h < s.h_min_s) return IntegrateStatus::kNonFinite;
      continue;
    }
    if (err > 1.0) {
      ++st.rejected;
      h *= std::max(0.2, 0.9 * std::pow(err, -0.2));
      if (h < s.h_min_s) return IntegrateStatus::kStepTooSmall;
      continue;
    }
    const double fac = err > 0.0 ? std::min(5.0, std::max(0.2, 0.9 * std::pow(err, -0.2))) : 5.0;
    const double h_next = std::min(s.h_max_s, h * fac);
    int j = -1;
    if (armed) {
      sys.event_values(t + h, ws.y_new, ws.g_new.data());
      if (first_crossing(ws.g_old, ws.g_new) >= 0) {
        dense_extension(h, ws);
        h *= locate_event(sys, t, h, y, k[0], ws.y_new, k[6], &ws.dense_e, ws, j);
        dp5_step(sys, t, y, h, s, ws, st);  // redo to the located time (shorter: within the tolerance)
        last = false;
      }
    }
    if (sample_due(sp, t + h)) {
      dense_extension(h, ws);
      deliver_samples(sp, t, h, y, k[0], ws.y_new, k[6], &ws.dense_e, ws);
    }
    t = last ? t_end : t + h;
    y.swap(ws.y_new);
    std::swap(k[0], k[6]);  // FSAL
    ++st.accepted;
    st.h_last_s = h;
    if (st.h_min_used_s == 0.0 || h < st.h_min_used_s) st.h_min_used_s = h;
    const bool projected = sys.post_step(t, y);
    if (projected) ws.fsal_valid = false;
    if (j >= 0) {
      fire_events(sys, t, y, ws, st);  // after the step's own projections: the events begin the next step
      ws.fsal_valid = false;
    } else if (armed) {
      ws.g_old.swap(ws.g_new);
      if (projected) ws.g_valid = false;
    }
    if (j >= 0) {
      // The step the error allowed, not the shortened one (unless the system bounds it).
      ws.h = h = std::min(h_next, sys.step_cap_after_events_s());
    } else {
      if (!last) ws.h = h_next;
      h = last ? std::min(s.h_max_s, ws.h) : h_next;
    }
  }
  return IntegrateStatus::kOk;
}

}  // namespace softgrasp
