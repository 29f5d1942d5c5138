#pragma once
// The Ipopt application both synthesis programs run (continuous_synthesis.hpp, eq. 3.4, and
// preload_synthesis.hpp): interior point, the exact Hessian of the Lagrangian (the program
// provides eval_h) or the limited-memory (L-BFGS) one, adaptive barrier, no options file read,
// and Ipopt's return status in one word for reports.

#include <coin/IpIpoptApplication.hpp>

namespace softgrasp {

/// An initialised application, or a null pointer when Ipopt fails to initialise.
Ipopt::SmartPtr<Ipopt::IpoptApplication> make_synthesis_ipopt(int max_iterations, double tol, int print_level,
                                                              bool exact_hessian = false);

/// "optimal", "acceptable", "infeasible", "max-iterations", "restoration-failed",
/// "step-too-small" or "failed".
const char* ipopt_word(Ipopt::ApplicationReturnStatus s);

/// Optimal or acceptable.
inline bool ipopt_solved(Ipopt::ApplicationReturnStatus s) {
  return s == Ipopt::Solve_Succeeded || s == Ipopt::Solved_To_Acceptable_Level;
}

}  // namespace softgrasp
