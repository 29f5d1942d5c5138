// softgrasp.ForceSolver: the dedicated force-distribution solver (host/softgrasp/grasp/
// force_solver.hpp) on numpy arrays, a batch of problems per call. Inputs are checked (shapes,
// finite values, ranges) with the GIL held, raising softgrasp.InputError naming the argument and
// index; the solves then run without the GIL, on the object's own workspace (a mutex keeps two
// Python threads from sharing it: one ForceSolver per thread runs them in parallel).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <time.h>

#include <cmath>
#include <mutex>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "softgrasp/common/error.hpp"
#include "softgrasp/grasp/force_solver.hpp"
#include "softgrasp/grasp/random_force_problem.hpp"
#include "softgrasp/io/eval_input.hpp"

namespace py = pybind11;
using namespace softgrasp;

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// One input and how it maps onto (batch b, contact i): its rows per problem and per contact.
struct Input {
  Array a;
  const double* d = nullptr;
  bool batched = false;     // has a leading batch axis
  bool per_contact = false; // has a contact axis (else one value for every contact)
  py::ssize_t n = 1, k = 1, width = 1;
  const double* at(py::ssize_t b, py::ssize_t i) const {
    return d + ((batched ? b : 0) * (per_contact ? k : 1) + (per_contact ? i : 0)) * width;
  }
};

std::string shape_of(const Array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

/// width > 1: rows of `width` numbers ((k, w) or (n, k, w)); width == 1: a scalar, (k,) or (n, k).
Input read_input(const py::handle& obj, const char* name, py::ssize_t width, bool contact_axis_required) {
  Input in;
  in.a = Array::ensure(obj);
  if (!in.a) throw InputError(name, "must be an array of numbers");
  in.width = width;
  const py::ssize_t extra = width > 1 ? 1 : 0;  // the trailing axis of the rows
  const py::ssize_t nd = in.a.ndim() - extra;
  if (extra && (in.a.ndim() < 1 || in.a.shape(in.a.ndim() - 1) != width))
    throw InputError(name, "the last axis must have length " + std::to_string(width) + ", got shape " + shape_of(in.a));
  if (nd < (contact_axis_required ? 1 : 0) || nd > 2)
    throw InputError(name, std::string("shape ") + shape_of(in.a) + " is not " +
                               (width > 1 ? "(k, " + std::to_string(width) + ") or (n, k, " + std::to_string(width) + ")"
                                          : std::string("a number, (k,) or (n, k)")));
  in.per_contact = nd >= 1;
  in.batched = nd == 2;
  if (in.batched) in.n = in.a.shape(0);
  if (in.per_contact) in.k = in.a.shape(nd - 1);
  in.d = in.a.data();
  const bool inf_allowed = std::string(name) == "fn_max_N";  // no damage limit
  for (py::ssize_t j = 0; j < in.a.size(); ++j)
    if (!std::isfinite(in.d[j]) && !(inf_allowed && std::isinf(in.d[j]) && in.d[j] > 0))
      throw InputError(std::string(name) + "[flat " + std::to_string(j) + "]", "must be finite, got " + std::to_string(in.d[j]));
  return in;
}

struct Batch {
  py::ssize_t n = 1, k = 0;
  bool batched = false;
  Input points, dirs, mu, mu_t, fn_max, w;
};

Batch read_batch(py::handle points, py::handle push_dirs, py::handle mu, py::handle wrenches, py::handle mu_torsion,
                 py::handle fn_max) {
  Batch b;
  b.points = read_input(points, "points_m", 3, true);
  b.dirs = read_input(push_dirs, "push_dirs", 3, true);
  b.mu = read_input(mu, "mu", 1, false);
  b.mu_t = read_input(mu_torsion, "mu_torsion_m", 1, false);
  b.fn_max = read_input(fn_max, "fn_max_N", 1, false);
  // wrenches: (6,) or (n, 6): one row per problem, no contact axis.
  b.w.a = Array::ensure(wrenches);
  if (!b.w.a || b.w.a.ndim() < 1 || b.w.a.ndim() > 2 || b.w.a.shape(b.w.a.ndim() - 1) != 6)
    throw InputError("wrenches", "must have shape (6,) or (n, 6) (F [N], T [N m] about the object frame's origin)" +
                                     (b.w.a ? ", got " + shape_of(b.w.a) : std::string()));
  b.w.d = b.w.a.data();
  b.w.width = 6;
  b.w.batched = b.w.a.ndim() == 2;
  b.w.n = b.w.batched ? b.w.a.shape(0) : 1;
  for (py::ssize_t j = 0; j < b.w.a.size(); ++j)
    if (!std::isfinite(b.w.d[j])) throw InputError("wrenches[flat " + std::to_string(j) + "]", "must be finite");
  b.k = b.points.k;
  const std::pair<const Input*, const char*> all[] = {{&b.points, "points_m"}, {&b.dirs, "push_dirs"}, {&b.mu, "mu"},
                                                      {&b.mu_t, "mu_torsion_m"}, {&b.fn_max, "fn_max_N"}, {&b.w, "wrenches"}};
  for (const auto& [in, name] : all) {
    if (in->per_contact && in->k != b.k)
      throw InputError(name, "has " + std::to_string(in->k) + " contacts, points_m has " + std::to_string(b.k));
    if (in->batched) {
      if (b.batched && in->n != b.n)
        throw InputError(name, "has " + std::to_string(in->n) + " problems, another input has " + std::to_string(b.n));
      b.batched = true;
      b.n = in->n;
    }
  }
  if (b.k < 1) throw InputError("points_m", "needs at least one contact");
  for (py::ssize_t p = 0; p < b.n; ++p)
    for (py::ssize_t i = 0; i < b.k; ++i) {
      // the index in the field's name, built only for an error (this loop runs on every call)
      const auto at = [&](const char* field) {
        return field + ("[" + (b.batched ? std::to_string(p) + ", " : std::string()) + std::to_string(i) + "]");
      };
      const double* n = b.dirs.at(p, i);
      if (!(std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]) > 1e-12)) throw InputError(at("push_dirs"), "must not be zero");
      if (!(*b.mu.at(p, i) >= 0)) throw InputError(at("mu"), "must be >= 0");
      if (!(*b.mu_t.at(p, i) >= 0)) throw InputError(at("mu_torsion_m"), "must be >= 0 m");
      if (!(*b.fn_max.at(p, i) > 0)) throw InputError(at("fn_max_N"), "must be > 0 N");
    }
  return b;
}

/// Builds problem p of the batch into `prob` (contacts only when they can differ from the last).
void fill_problem(const Batch& b, py::ssize_t p, ForceProblem& prob) {
  const bool same_contacts = p > 0 && !b.points.batched && !b.dirs.batched && !b.mu.batched && !b.mu_t.batched &&
                             !b.fn_max.batched;
  if (!same_contacts) {
    prob.contacts.resize(static_cast<std::size_t>(b.k));
    for (py::ssize_t i = 0; i < b.k; ++i) {
      const double* x = b.points.at(p, i);
      const double* n = b.dirs.at(p, i);
      ContactFrame c = make_contact_frame({x[0], x[1], x[2]}, {n[0], n[1], n[2]}, *b.mu.at(p, i));
      c.mu_torsion_m = *b.mu_t.at(p, i);
      c.fn_max_N = *b.fn_max.at(p, i);
      prob.contacts[static_cast<std::size_t>(i)] = c;
    }
  }
  const double* w = b.w.batched ? b.w.d + 6 * p : b.w.d;
  for (int j = 0; j < 6; ++j) prob.w_B[j] = w[j];
}

class PyForceSolver {
 public:
  PyForceSolver(const std::string& criterion, int max_iterations, double tol)
      : criterion_(parse_criterion(criterion, "criterion")) {
    if (max_iterations < 1 || max_iterations > 1000) throw InputError("max_iterations", "must be in [1, 1000]");
    if (!(tol > 0 && tol < 1e-2)) throw InputError("tol", "must be in (0, 1e-2)");
    settings_.max_iterations = max_iterations;
    settings_.tol_feas = settings_.tol_gap = tol;
  }

  py::dict solve(py::handle points, py::handle push_dirs, py::handle mu, py::handle wrenches, py::handle mu_torsion,
                 py::handle fn_max) {
    const Batch b = read_batch(points, push_dirs, mu, wrenches, mu_torsion, fn_max);
    const py::ssize_t n = b.n, k = b.k;
    py::array_t<double> f({n, k, py::ssize_t(3)}), fn({n, k}), m({n, k}), value(n);
    py::array_t<int> status(n), iters(n);
    double *fp = f.mutable_data(), *fnp = fn.mutable_data(), *mp = m.mutable_data(), *vp = value.mutable_data();
    int *sp = status.mutable_data(), *ip = iters.mutable_data();
    {
      py::gil_scoped_release nogil;
      std::lock_guard<std::mutex> lock(mutex_);
      ForceProblem prob;
      prob.criterion = criterion_;
      ForceSolution sol;
      for (py::ssize_t p = 0; p < n; ++p) {
        fill_problem(b, p, prob);
        const SolveStatus st = solve_forces(prob, settings_, ws_, sol);
        sp[p] = static_cast<int>(st);
        ip[p] = sol.iterations;
        vp[p] = st == SolveStatus::kOptimal ? sol.value : std::nan("");
        for (py::ssize_t i = 0; i < k; ++i) {
          const bool ok = st == SolveStatus::kOptimal;
          for (int j = 0; j < 3; ++j) fp[(p * k + i) * 3 + j] = ok ? sol.f_B_N[i][j] : std::nan("");
          fnp[p * k + i] = ok ? sol.fn_N[i] : std::nan("");
          mp[p * k + i] = ok ? sol.m_n_Nm[i] : std::nan("");
        }
      }
    }
    py::dict out;
    if (b.batched) {
      out["forces_N"] = f, out["fn_N"] = fn, out["torsion_Nm"] = m, out["value"] = value;
      out["status"] = status, out["iterations"] = iters;
    } else {  // one problem: no batch axis
      out["forces_N"] = f[py::int_(0)], out["fn_N"] = fn[py::int_(0)], out["torsion_Nm"] = m[py::int_(0)];
      out["value"] = py::float_(value.at(0)), out["status"] = py::int_(status.at(0));
      out["iterations"] = py::int_(iters.at(0));
    }
    return out;
  }

  py::dict max_scale(py::handle points, py::handle push_dirs, py::handle mu, py::handle wrenches, py::handle mu_torsion,
                     py::handle fn_max) {
    const Batch b = read_batch(points, push_dirs, mu, wrenches, mu_torsion, fn_max);
    py::array_t<double> scale(b.n);
    py::array_t<int> status(b.n), iters(b.n);
    double* sc = scale.mutable_data();
    int *sp = status.mutable_data(), *ip = iters.mutable_data();
    {
      py::gil_scoped_release nogil;
      std::lock_guard<std::mutex> lock(mutex_);
      ForceProblem prob;
      ScaleSolution sol;
      for (py::ssize_t p = 0; p < b.n; ++p) {
        fill_problem(b, p, prob);
        const SolveStatus st = solve_max_scale(prob, settings_, ws_, sol);
        sp[p] = static_cast<int>(st);
        ip[p] = sol.iterations;
        sc[p] = st == SolveStatus::kOptimal || st == SolveStatus::kUnbounded ? sol.scale : std::nan("");
      }
    }
    py::dict out;
    if (b.batched) {
      out["scale"] = scale, out["status"] = status, out["iterations"] = iters;
    } else {
      out["scale"] = py::float_(scale.at(0)), out["status"] = py::int_(status.at(0)), out["iterations"] = py::int_(iters.at(0));
    }
    return out;
  }

  std::string criterion() const { return to_string(criterion_); }

 private:
  Criterion criterion_;
  ForceSolverSettings settings_;
  ForceSolverWorkspace ws_{8};
  std::mutex mutex_;
};

}  // namespace

void bind_force_solver(py::module_& m) {
  py::list names;
  for (SolveStatus s : {SolveStatus::kOptimal, SolveStatus::kInfeasible, SolveStatus::kUnbounded, SolveStatus::kMaxIterations,
                        SolveStatus::kNumericalError, SolveStatus::kBadProblem})
    names.append(to_string(s));
  m.attr("SOLVE_STATUS") = py::tuple(names);
  // The benchmark's problems (host/bench/bench_force_solver.cpp: random_feasible_problem with
  // damage limits, point contacts, std::mt19937 seeded `seed`), as arrays, for the tests and the
  // Python benchmark to solve the very problems the C++ bench solves.
  m.def(
      "_bench_problems",
      [](int k, int count, unsigned seed, const std::string& criterion) {
        const Criterion c = parse_criterion(criterion, "criterion");
        std::mt19937 rng(seed);
        py::array_t<double> pts({count, k, 3}), dirs({count, k, 3}), mu({count, k}), fmax({count, k}), w({count, 6});
        for (int p = 0; p < count; ++p) {
          const ForceProblem fp = random_feasible_problem(rng, k, c, /*soft=*/false, /*damage=*/true);
          for (int i = 0; i < k; ++i) {
            const ContactFrame& cf = fp.contacts[static_cast<std::size_t>(i)];
            for (int j = 0; j < 3; ++j) pts.mutable_at(p, i, j) = cf.p_B_m[j], dirs.mutable_at(p, i, j) = cf.n_B[j];
            mu.mutable_at(p, i) = cf.mu;
            fmax.mutable_at(p, i) = cf.fn_max_N;
          }
          for (int j = 0; j < 6; ++j) w.mutable_at(p, j) = fp.w_B[j];
        }
        py::dict d;
        d["points_m"] = pts, d["push_dirs"] = dirs, d["mu"] = mu, d["fn_max_N"] = fmax, d["wrenches"] = w;
        return d;
      },
      py::arg("k"), py::arg("count"), py::arg("seed"), py::arg("criterion") = "linf");
  // The benchmark's in-process baseline: the same problems as solve() would get (the same
  // arrays, built into ForceProblems before the clock starts), solved by the C++ loop alone,
  // without Python, numpy or the output arrays; the thread CPU time per solve [us] of each of
  // `repeats` passes. python/bench/bench_force_solver.py interleaves it with its Python calls,
  // so both see the same machine load.
  m.def(
      "_time_solves",
      [](py::handle points, py::handle push_dirs, py::handle mu, py::handle wrenches, py::handle fn_max,
         const std::string& criterion, int repeats) {
        if (repeats < 1) throw InputError("repeats", "must be >= 1");
        const Criterion c = parse_criterion(criterion, "criterion");
        const Batch b = read_batch(points, push_dirs, mu, wrenches, py::float_(0.0), fn_max);
        std::vector<ForceProblem> probs(static_cast<std::size_t>(b.n));
        for (py::ssize_t p = 0; p < b.n; ++p) {
          ForceProblem& q = probs[static_cast<std::size_t>(p)];
          if (p > 0) q = probs[static_cast<std::size_t>(p - 1)];  // fill_problem keeps shared contacts
          q.criterion = c;
          fill_problem(b, p, q);
        }
        std::vector<double> us(static_cast<std::size_t>(repeats));
        {
          py::gil_scoped_release nogil;
          ForceSolverWorkspace ws(8);
          const ForceSolverSettings st;
          ForceSolution sol;
          for (double& t : us) {
            timespec t0{}, t1{};
            clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t0);
            for (const ForceProblem& q : probs) solve_forces(q, st, ws, sol);
            clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t1);
            t = (1e6 * double(t1.tv_sec - t0.tv_sec) + 1e-3 * double(t1.tv_nsec - t0.tv_nsec)) / double(probs.size());
          }
        }
        return us;
      },
      py::arg("points_m"), py::arg("push_dirs"), py::arg("mu"), py::arg("wrenches"), py::arg("fn_max_N"),
      py::arg("criterion") = "linf", py::arg("repeats") = 1);
  py::class_<PyForceSolver>(m, "ForceSolver")
      .def(py::init<const std::string&, int, double>(), py::arg("criterion") = "linf", py::arg("max_iterations") = 60,
           py::arg("tol") = 1e-9)
      .def_property_readonly("criterion", &PyForceSolver::criterion, "\"linf\" or \"l2\"")
      .def("solve", &PyForceSolver::solve,
           "Contact forces of one problem per row of the batch axis: a dict of forces_N, fn_N, torsion_Nm, value, "
           "status (into SOLVE_STATUS), iterations (the class docstring gives the shapes).",
           py::arg("points_m"), py::arg("push_dirs"), py::arg("mu"), py::arg("wrenches"),
           py::arg("mu_torsion_m") = 0.0, py::arg("fn_max_N") = std::numeric_limits<double>::infinity())
      .def("max_scale", &PyForceSolver::max_scale,
           "The largest s with s * wrench resisted (within the damage limits fn_max_N), per problem: a dict of "
           "scale, status, iterations.",
           py::arg("points_m"), py::arg("push_dirs"), py::arg("mu"),
           py::arg("wrenches"), py::arg("mu_torsion_m") = 0.0,
           py::arg("fn_max_N") = std::numeric_limits<double>::infinity());
}
