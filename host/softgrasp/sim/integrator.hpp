#pragma once
// Time integration of the simulator's ODE y' = f(t, y).
//
// Default: the Dormand-Prince 5(4) embedded Runge-Kutta pair (Dormand & Prince 1980; Hairer,
// Norsett & Wanner, "Solving ODEs I", II.5) with per-component error control and FSAL. Why this
// and not an implicit method: the stiffness here comes from the contacts, whose normal
// stiffness k_n = 3P/(2 delta) is ~1e3-1e5 N/m against tip masses of 0.05-0.3 kg, so the fastest
// contact mode has omega = sqrt(k/m) ~ 1e2-1.5e3 rad/s, and the Hertz force has a delta^(1/2)
// stiffness singularity at touch-down. DP5's stability region reaches |h lambda| ~ 3.3 on the
// imaginary axis, so steps of ~1-10 ms stay stable, while the error control shortens the step
// only where it matters: at impacts and at stick-slip transitions, whose non-smoothness an
// implicit method with a fixed step would smear without telling. The error estimate is the
// accuracy guarantee the diagnostics (energy, penetration) then confirm.
// Fixed step: classical RK4 (for the real-time plant and the step-size convergence study).
//
// Between steps the system may project its state (unit quaternion, stick state onto the friction
// cone); the next step then re-evaluates its first stage (FSAL is dropped).

#include <Eigen/Core>

namespace softgrasp {

class OdeSystem {
 public:
  virtual ~OdeSystem() = default;
  virtual void rhs(double t, const Eigen::VectorXd& y, Eigen::VectorXd& dy) = 0;
  /// Called after every accepted step; returns true when it changed y.
  virtual bool post_step(double /*t*/, Eigen::VectorXd& /*y*/) { return false; }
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
  double h_last_s = 0;
  double h_min_used_s = 0;   ///< smallest accepted step
};

/// Stage vectors and the step size carried from one call to the next.
struct IntegratorWorkspace {
  Eigen::VectorXd k[7], y_stage, y_new, err;
  double h = 0;
  bool fsal_valid = false;
  void resize(Eigen::Index n);
};

/// Advances (t, y) to t_end (exactly). Statuses other than kOk leave (t, y) at the last
/// accepted step.
IntegrateStatus integrate(OdeSystem& sys, double& t, Eigen::VectorXd& y, double t_end, const IntegratorSettings& s,
                          IntegratorWorkspace& ws, IntegratorStats& stats);

}  // namespace softgrasp
