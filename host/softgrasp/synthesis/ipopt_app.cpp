#include "softgrasp/synthesis/ipopt_app.hpp"

namespace softgrasp {

Ipopt::SmartPtr<Ipopt::IpoptApplication> make_synthesis_ipopt(int max_iterations, double tol, int print_level, bool exact_hessian) {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetNumericValue("tol", tol);
  app->Options()->SetNumericValue("acceptable_tol", 1e-5);
  app->Options()->SetIntegerValue("max_iter", max_iterations);
  app->Options()->SetIntegerValue("print_level", print_level);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetStringValue("hessian_approximation", exact_hessian ? "exact" : "limited-memory");
  // Each L-BFGS pair costs two extra augmented-system solves per iteration (Ipopt's
  // LowRankAugSystemSolver: 86 % of the run time with the default 6); 3 pairs gave the same
  // optima on the apple in 40 % less time (make bench).
  app->Options()->SetIntegerValue("limited_memory_max_history", 3);
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  if (exact_hessian) {
    // The programs are small (10^2 variables) and well scaled: MUMPS's MC64 permutation and
    // scaling cost about 20 % of the solve and change no iterate count (bench_synthesis).
    app->Options()->SetIntegerValue("mumps_permuting_scaling", 0);
    app->Options()->SetIntegerValue("mumps_scaling", 0);
  }
  // "": read no ipopt.opt from the working directory (a stray file would change the results).
  if (app->Initialize("") != Ipopt::Solve_Succeeded) return nullptr;
  return app;
}

const char* ipopt_word(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "optimal";
    case Ipopt::Solved_To_Acceptable_Level: return "acceptable";
    case Ipopt::Infeasible_Problem_Detected: return "infeasible";
    case Ipopt::Maximum_Iterations_Exceeded: return "max-iterations";
    case Ipopt::Restoration_Failed: return "restoration-failed";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "step-too-small";
    default: return "failed";
  }
}

}  // namespace softgrasp
