#pragma once
// The Ipopt plumbing both synthesis programs share (continuous_synthesis.cpp, eq. 3.4, and
// preload_synthesis.cpp): the constraint Jacobian handed to Ipopt from ONE function that fills
// either the sparsity pattern or the values, so the two can never disagree, and the solution
// kept when Ipopt finishes. CRTP: Derived provides
//   void prepare(const double* x);     // the contact layout (charts, points, normals) at x
//   void jacobian(const double* x, std::vector<Index>* rows, std::vector<Index>* cols,
//                 std::vector<Number>* vals) const;   // pattern when x == nullptr, else values
//   ContactLayout& layout() const;     // the program's contact layout
// (make SynthesisTnlp<Derived> a friend when jacobian is private).

#include <coin/IpTNLP.hpp>

#include <vector>

#include "softgrasp/grasp/force_problem.hpp"
#include "softgrasp/synthesis/contact_layout.hpp"

namespace softgrasp {

template <class Derived>
class SynthesisTnlp : public Ipopt::TNLP {
 public:
  using Index = Ipopt::Index;
  using Number = Ipopt::Number;

  const std::vector<double>& solution() const { return xs_; }

  /// Surface points at x (the chart centres when x is the start).
  std::vector<SurfacePoint> points_at(const double* x) {
    ContactLayout& l = static_cast<Derived&>(*this).layout();
    l.update(x);
    return l.points();
  }
  /// True when a chart coordinate at x is beyond the re-centring threshold.
  bool chart_active(const double* x) const { return static_cast<const Derived&>(*this).layout().chart_active(x); }
  double final_value() const { return final_value_; }

  bool eval_jac_g(Index, const Number* x, bool, Index, Index nele, Index* iRow, Index* jCol, Number* values) override {
    Derived& self = static_cast<Derived&>(*this);
    if (!values) {
      std::vector<Index> r, c;
      self.jacobian(nullptr, &r, &c, nullptr);
      for (Index e = 0; e < nele; ++e) { iRow[e] = r[static_cast<size_t>(e)]; jCol[e] = c[static_cast<size_t>(e)]; }
      return true;
    }
    self.prepare(x);
    std::vector<Number> v;
    self.jacobian(x, nullptr, nullptr, &v);
    for (Index e = 0; e < nele; ++e) values[e] = v[static_cast<size_t>(e)];
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*, const Number*, Index, const Number*,
                         const Number*, Number obj, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    xs_.assign(x, x + n);
    final_value_ = obj;
  }

 protected:
  std::vector<double> xs_;         ///< Ipopt's final iterate
  double final_value_ = kInf;      ///< the objective there
};

}  // namespace softgrasp
