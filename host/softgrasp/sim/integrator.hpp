#pragma once
// Time integration of the simulator's ODE y' = f(t, y).
//
// Default: the Dormand-Prince 5(4) embedded Runge-Kutta pair (Dormand & Prince 1980; Hairer,
// Norsett & Wanner, "Solving ODEs I", II.5) with per-component error control and FSAL. Why this
// and not an implicit method: the stiffness here comes from the contacts, whose normal
// stiffness k_n = 3P/(2 delta) is ~1e3-1e5 N/m against tip masses of 0.05-0.3 kg, so the fastest
// contact mode has omega = sqrt(k/m) ~ 1e2-1.5e3 rad/s, and the Hertz force has a delta^(1/2)
// stiffness singularity at touch-down. DP5's stability region reaches |h lambda| ~ 3.3 on the
// imaginary axis, so steps of ~1-10 ms stay stable. The error estimate covers what the
// right-hand side holds: the contact laws and the stick-slip law are continuous functions of the
// state (contact_model.hpp), so the error control sees their kinks and shortens the step there.
// Fixed step: classical RK4 (for the real-time plant and the step-size convergence study).
//
// Events (HNW II.6, "discontinuous equations"): a system may declare switching functions
// g_j(t, y) whose sign change is a discrete change of the right-hand side (the controller's
// contact latch). After each accepted step the integrator compares their signs at both ends; on
// a change it finds the earliest root on the step's interpolant (below; HNW II.6)
// by bisection, redoes the step to that time, and calls apply_event there: the switch happens
// at the located time, not at whichever stage crossed it, so its error is the integrator's
// error, not O(step).
//
// Dense output: a sampler gets the state at given times from the same interpolant, so output
// sampling does not shorten the steps. For Dormand-Prince steps the interpolant is Shampine's
// fourth-order continuous extension (local error O(h^5), from the step's own stages; HNW II.6),
// for RK4 steps the cubic Hermite one (O(h^4)); events are located on it too.
//
// Between steps the system may project its state (unit quaternion); the next step then
// re-evaluates its first stage (FSAL is dropped).

#include <Eigen/Core>
#include <functional>
#include <limits>

namespace softgrasp {

class OdeSystem {
 public:
  virtual ~OdeSystem() = default;
  virtual void rhs(double t, const Eigen::VectorXd& y, Eigen::VectorXd& dy) = 0;
  /// Called after every accepted step; returns true when it changed y.
  virtual bool post_step(double /*t*/, Eigen::VectorXd& /*y*/) { return false; }
  /// Number of switching functions (0: no events).
  virtual int event_count() { return 0; }
  /// Whether any event can still fire (false: the integrator skips the checks).
  virtual bool events_armed() { return event_count() > 0; }
  /// g_j(t, y), j < event_count(), into g (sized by the caller).
  virtual void event_values(double /*t*/, const Eigen::VectorXd& /*y*/, double* /*g*/) {}
  /// The discrete change at a located rising root of g_j (from g < 0 to g >= 0 inside a step),
  /// called after that step's post_step (y may change).
  virtual void apply_event(int /*j*/, double /*t*/, Eigen::VectorXd& /*y*/) {}
  /// The longest step to take right after located events (the adaptive integrator then grows
  /// it by its usual factors): a system whose right-hand side begins a regime there that the
  /// error estimate cannot judge from its first stage (the simulator's contact onset) bounds it.
  virtual double step_cap_after_events_s() { return std::numeric_limits<double>::infinity(); }
};

enum class IntegratorMethod { kDormandPrince45, kRk4Fixed };

struct IntegratorSettings {
  IntegratorMethod method = IntegratorMethod::kDormandPrince45;
  double rtol = 1e-6;
  Eigen::VectorXd atol;       ///< per component; empty: 1e-9 for all
  double h_init_s = 1e-4;
  double h_min_s = 1e-10;
  double h_max_s = 5e-3;
  double fixed_dt_s = 1e-4;   ///< kRk4Fixed
  long max_steps = 50'000'000;
};

enum class IntegrateStatus { kOk, kStepTooSmall, kNonFinite, kMaxSteps };
const char* to_string(IntegrateStatus s);

struct IntegratorStats {
  long accepted = 0;
  long rejected = 0;
  long rhs_evals = 0;
  long events = 0;           ///< located switches (apply_event calls)
  double h_last_s = 0;
  double h_min_used_s = 0;   ///< smallest accepted step
};

/// Stage vectors and the step size carried from one call to the next.
struct IntegratorWorkspace {
  Eigen::VectorXd k[7], y_stage, y_new, err, f_new, y_interp;
  Eigen::VectorXd dense_e;  ///< the fourth-order term of the step's continuous extension
  Eigen::VectorXd g_old, g_new, g_try;  ///< switching function values
  double h = 0;
  bool fsal_valid = false;
  bool g_valid = false;      ///< g_old holds the values at the current (t, y)
  void resize(Eigen::Index n);
};

/// Dense output: called with (t, y(t)) for each requested sample time inside a step.
/// Sample i (1, 2, ...) is at t0_s + i dt_s.
struct DenseSampler {
  double t0_s = 0;
  double dt_s = 0;           ///< > 0
  long delivered = 0;        ///< samples delivered so far
  std::function<void(double t_s, const Eigen::VectorXd& y)> sample;
  double next_t_s() const { return t0_s + static_cast<double>(delivered + 1) * dt_s; }
};

/// Advances (t, y) to t_end (exactly). Statuses other than kOk leave (t, y) at the last
/// accepted step. With a sampler, every sample time in (t, t_end] is delivered from the
/// steps' interpolants.
IntegrateStatus integrate(OdeSystem& sys, double& t, Eigen::VectorXd& y, double t_end, const IntegratorSettings& s,
                          IntegratorWorkspace& ws, IntegratorStats& stats, DenseSampler* sampler = nullptr);

/// Cubic Hermite interpolant on [t0, t0 + h] at t0 + theta h (HNW II.6 eq. 6.7).
void hermite_interpolate(const Eigen::VectorXd& y0, const Eigen::VectorXd& f0, const Eigen::VectorXd& y1,
                         const Eigen::VectorXd& f1, double h, double theta, Eigen::VectorXd& out);

}  // namespace softgrasp
