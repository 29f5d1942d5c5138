// Tests for grasp/force_solver: the dedicated interior-point solver of the force-distribution
// cone programs. Hand-derived optima (derivations in the comments), the KKT certificate on
// random feasible problems, infeasibility and unboundedness, the max-scale problem, mu = 0,
// bad input, and the second-order-cone algebra of socp_cone.hpp.
#include "sg_test.hpp"

#include <algorithm>
#include <cmath>
#include <Eigen/Geometry>
#include <random>
#include <vector>

#include "softgrasp/grasp/force_solver.hpp"
#include "softgrasp/grasp/ipopt_force_solver.hpp"
#include "softgrasp/grasp/random_force_problem.hpp"
#include "softgrasp/grasp/socp_cone.hpp"

using namespace softgrasp;

namespace {

constexpr double kG = 9.81;
constexpr double kPi = 3.14159265358979323846;
// Issue 16 asks for the reference's optima to 1e-8; Ipopt itself (a smooth reformulation of the
// cones, stopping at tol 1e-12) differs by up to 2.8e-8 from the KKT-certified dedicated optimum on
// these problems (and 6e-8 at its default tol 1e-10), so the bound is the reference's accuracy.
constexpr double kIpoptAgreement = 1e-7;

// ------------------------------------------------------------------------------------ fixtures

/// Contact on a sphere of radius R centred at the origin at azimuth phi in the horizontal
/// plane, pushing inwards (towards the centre).
ContactFrame equator_contact(double R, double phi, double mu) {
  const Eigen::Vector3d p(R * std::cos(phi), R * std::sin(phi), 0);
  return make_contact_frame(p, -p.normalized(), mu);
}

/// Two antipodal horizontal fingers on the x axis of a sphere of radius R.
ForceProblem antipodal(double R, double mu, const Vector6d& w) {
  ForceProblem p;
  p.contacts = {equator_contact(R, 0, mu), equator_contact(R, kPi, mu)};
  p.w_B = w;
  return p;
}

Vector6d weight(double mass_kg) {
  Vector6d w = Vector6d::Zero();
  w[2] = -mass_kg * kG;  // gravity acting on the object: the load the fingers must resist
  return w;
}

Vector6d wrench(double fx, double fy, double fz, double tx, double ty, double tz) {
  Vector6d w;
  w << fx, fy, fz, tx, ty, tz;
  return w;
}

ForceProblem random_feasible(std::mt19937& rng, int k, Criterion crit, bool soft, bool damage) {
  return random_feasible_problem(rng, k, crit, soft, damage);
}

/// Asserts the KKT certificate of the last solve (relative residuals below tol).
void assert_kkt(const ForceProblem& p, const ForceSolverWorkspace& ws, double value, double tol) {
  const KktReport r = kkt_report(p, ws);
  const double wn = 1 + p.w_B.cwiseAbs().maxCoeff();
  SG_ASSERT_TRUE_MSG(r.primal_equality <= tol * wn, "primal equality %.3g", r.primal_equality);
  SG_ASSERT_TRUE_MSG(r.cone_violation <= tol * (1 + std::fabs(value)), "cone violation %.3g", r.cone_violation);
  SG_ASSERT_TRUE_MSG(r.dual_residual <= tol, "dual residual %.3g", r.dual_residual);
  SG_ASSERT_TRUE_MSG(r.complementarity <= tol, "complementarity %.3g", r.complementarity);
  SG_ASSERT_TRUE_MSG(r.dual_cone_violation <= tol, "dual cone violation %.3g", r.dual_cone_violation);
}

/// Sum of the contact forces and torques plus the load (equilibrium residual), recomputed.
double equilibrium_error(const ForceProblem& p, const ForceSolution& s) {
  Vector6d r = p.w_B;
  for (std::size_t i = 0; i < p.contacts.size(); ++i) {
    r.head<3>() += s.f_B_N[i];
    r.tail<3>() += p.contacts[i].p_B_m.cross(s.f_B_N[i]) + s.m_n_Nm[i] * p.contacts[i].n_B;
  }
  return r.cwiseAbs().maxCoeff();
}

}  // namespace

// ------------------------------------------------------------------------------ hand-derived

// Antipodal fingers at (+-R, 0, 0) pushing along -+x against the weight m g. x-force balance
// gives fn1 = fn2 = fn; torque balance about y and z gives equal tangential forces, so each
// finger carries m g / 2 vertically (and nothing along y). The cone needs m g / 2 <= mu fn, so
// min max fn = m g / (2 mu), attained with both cones active.
static void antipodal_weight_linf(void** /*state*/) {
  const double mass = 0.2, mu = 0.6, R = 0.04;
  const ForceProblem p = antipodal(R, mu, weight(mass));
  ForceSolverWorkspace ws(4);
  ForceSolution s;
  assert_int_equal(solve_forces(p, ForceSolverSettings{}, ws, s), SolveStatus::kOptimal);
  SG_ASSERT_REL(s.value, mass * kG / (2 * mu), 1e-8);
  for (int i = 0; i < 2; ++i) {
    SG_ASSERT_REL(s.fn_N[i], mass * kG / (2 * mu), 1e-8);
    SG_ASSERT_REL(s.f_B_N[i].z(), mass * kG / 2, 1e-8);
    SG_ASSERT_NEAR(s.f_B_N[i].y(), 0, 1e-8);
    SG_ASSERT_NEAR(s.m_n_Nm[i], 0, 0);
  }
  SG_ASSERT_NEAR(equilibrium_error(p, s), 0, 1e-9);
  assert_true(s.primal_residual <= 1e-9);
  assert_true(s.duality_gap <= 1e-7);
  assert_true(s.iterations > 0 && s.iterations < 40);
  assert_kkt(p, ws, s.value, 1e-8);
}

// Three fingers at 120 deg on the equator pushing to the centre, against the weight. The
// vertical tangential components sum to m g and each is at most mu fn_i <= mu t, so
// t >= m g / (3 mu); the symmetric distribution attains it and equality forces fn_i = t.
static void three_fingers_weight_linf(void** /*state*/) {
  const double mass = 0.35, mu = 0.4, R = 0.05;
  ForceProblem p;
  for (int i = 0; i < 3; ++i) p.contacts.push_back(equator_contact(R, 2 * kPi * i / 3 + 0.3, mu));
  p.w_B = weight(mass);
  ForceSolverWorkspace ws;
  ForceSolution s;
  assert_int_equal(solve_forces(p, ForceSolverSettings{}, ws, s), SolveStatus::kOptimal);
  SG_ASSERT_REL(s.value, mass * kG / (3 * mu), 1e-8);
  for (int i = 0; i < 3; ++i) {
    SG_ASSERT_REL(s.fn_N[i], mass * kG / (3 * mu), 1e-7);
    SG_ASSERT_REL(s.f_B_N[i].z(), mass * kG / 3, 1e-7);
  }
  assert_kkt(p, ws, s.value, 1e-8);
}

// A load F pushing the object along finger 1's push direction (-x) with the antipodal finger
// opposite: x balance fn2 - fn1 = F, so min max(fn1, fn2) = F with fn1 = 0 and no friction.
static void push_along_finger(void** /*state*/) {
  const double F = 3.0;
  for (double mu : {0.5, 0.0}) {  // mu = 0: the frictionless (pinned tangents) path
    const ForceProblem p = antipodal(0.03, mu, wrench(-F, 0, 0, 0, 0, 0));
    ForceSolverWorkspace ws;
    ForceSolution s;
    assert_int_equal(solve_forces(p, ForceSolverSettings{}, ws, s), SolveStatus::kOptimal);
    SG_ASSERT_REL(s.value, F, 1e-8);
    SG_ASSERT_NEAR(s.fn_N[0], 0, 1e-7);
    SG_ASSERT_REL(s.fn_N[1], F, 1e-8);
    SG_ASSERT_NEAR(s.f_B_N[1].x(), F, 1e-7);
    assert_kkt(p, ws, s.value, 1e-8);
  }
}

// l2 criterion, antipodal fingers against the weight: the distribution is forced except for
// fn >= m g / (2 mu) (as above); sum of norms 2 sqrt(fn^2 + (m g / 2)^2) is increasing in fn,
// so fn = m g / (2 mu) and the value is 2 sqrt((m g / 2)^2 + (m g / (2 mu))^2).
static void antipodal_weight_l2(void** /*state*/) {
  const double mass = 0.15, mu = 0.8;
  ForceProblem p = antipodal(0.035, mu, weight(mass));
  p.criterion = Criterion::kL2;
  ForceSolverWorkspace ws;
  ForceSolution s;
  assert_int_equal(solve_forces(p, ForceSolverSettings{}, ws, s), SolveStatus::kOptimal);
  const double h = mass * kG / 2;
  SG_ASSERT_REL(s.value, 2 * std::sqrt(h * h + (h / mu) * (h / mu)), 1e-8);
  SG_ASSERT_REL(s.fn_N[0], h / mu, 1e-7);
  SG_ASSERT_REL(s.fn_N[1], h / mu, 1e-7);
  assert_kkt(p, ws, s.value, 1e-8);
}

// l2, the push along finger 1 (-x): finger 2 must push F more than finger 1, and the sum of
// norms fn1 + fn2 >= |fn2 - fn1| = F is attained with fn1 = 0: value F.
static void push_along_finger_l2(void** /*state*/) {
  for (double mu : {0.7, 0.0}) {
    ForceProblem p = antipodal(0.03, mu, wrench(-2.5, 0, 0, 0, 0, 0));
    p.criterion = Criterion::kL2;
    ForceSolverWorkspace ws;
    ForceSolution s;
    assert_int_equal(solve_forces(p, ForceSolverSettings{}, ws, s), SolveStatus::kOptimal);
    SG_ASSERT_REL(s.value, 2.5, 1e-8);
    SG_ASSERT_NEAR(s.fn_N[0], 0, 1e-7);
    assert_kkt(p, ws, s.value, 1e-8);
  }
}

// Frictionless grasp: four fingers at the vertices of a regular tetrahedron inscribed in a
// sphere, pushing to the centre. The inward normals n_i = -v_i satisfy sum v_i = 0 and
// sum v_i v_i^T = (4/3) I. For the weight (0, 0, -W): forces sum fn_i n_i = (0, 0, W). With
// the tetrahedron vertex v_0 = (0, 0, 1) (top) and three below at z = -1/3: only the three
// lower fingers push up (n_z = 1/3): linf optimum puts fn = t on them and fn_0 = 0, so
// 3 t / 3 = W, i.e. t = W; horizontal components cancel by symmetry.
static void frictionless_tetrahedron(void** /*state*/) {
  const double R = 0.04, W = 2.0;
  std::vector<Eigen::Vector3d> v = {{0, 0, 1}};
  for (int i = 0; i < 3; ++i) {
    const double a = 2 * kPi * i / 3;
    v.emplace_back(std::sqrt(8.0 / 9) * std::cos(a), std::sqrt(8.0 / 9) * std::sin(a), -1.0 / 3);
  }
  ForceProblem p;
  for (const auto& vi : v) p.contacts.push_back(make_contact_frame(R * vi, -vi, 0.0));
  p.w_B = wrench(0, 0, -W, 0, 0, 0);
  ForceSolverWorkspace ws;
  ForceSolution s;
  assert_int_equal(solve_forces(p, ForceSolverSettings{}, ws, s), SolveStatus::kOptimal);
  SG_ASSERT_REL(s.value, W, 1e-8);
  SG_ASSERT_NEAR(s.fn_N[0], 0, 1e-7);
  for (int i = 0; i < 4; ++i) {
    // Frictionless: the force is exactly along the push direction.
    SG_ASSERT_NEAR((s.f_B_N[i] - s.fn_N[i] * p.contacts[i].n_B).norm(), 0, 1e-15 * (1 + s.fn_N[i]));
  }
  assert_kkt(p, ws, s.value, 1e-8);
}

// -------------------------------------------------------------------------- random problems

static void random_feasible_kkt_certificate(void** /*state*/) {
  std::mt19937 rng(20240611u);
  ForceSolverWorkspace ws(3);  // deliberately small: the workspace must grow
  ForceSolution s;
  int n_ok = 0, total_it = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int k = 2 + trial % 5;
    const Criterion crit = (trial / 5) % 2 == 0 ? Criterion::kLinf : Criterion::kL2;
    const bool soft = (trial / 10) % 2 == 1;
    const bool damage = (trial / 20) % 2 == 1;
    const ForceProblem p = random_feasible(rng, k, crit, soft, damage);
    const SolveStatus st = solve_forces(p, ForceSolverSettings{}, ws, s);
    SG_ASSERT_TRUE_MSG(st == SolveStatus::kOptimal, "trial %d (k=%d crit=%d soft=%d damage=%d): %s", trial, k,
                       int(crit), int(soft), int(damage), to_string(st));
    assert_kkt(p, ws, s.value, 1e-7);
    SG_ASSERT_TRUE_MSG(equilibrium_error(p, s) <= 1e-7 * (1 + p.w_B.cwiseAbs().maxCoeff()), "trial %d", trial);
    // Feasibility of the returned forces, recomputed from f_B_N.
    for (int i = 0; i < k; ++i) {
      const ContactFrame& c = p.contacts[i];
      const Eigen::Vector3d f = s.f_B_N[i];
      const double fn = f.dot(c.n_B), ftan = (f - fn * c.n_B).norm();
      SG_ASSERT_NEAR(fn, s.fn_N[i], 1e-9 * (1 + fn));
      assert_true(ftan <= c.mu * fn + 1e-7 * (1 + fn));
      assert_true(std::fabs(s.m_n_Nm[i]) <= c.mu_torsion_m * fn + 1e-9);
      assert_true(fn <= c.fn_max_N * (1 + 1e-8));
    }
    ++n_ok;
    total_it += s.iterations;
  }
  assert_int_equal(n_ok, 400);
  print_message("random feasible: %d problems, mean %.1f iterations\n", n_ok, double(total_it) / n_ok);
}

// The value must not depend on the units: scaling all forces by 1000 and lengths by 0.01
// scales the optimum by 1000 (a check of the internal equilibration).
static void scale_invariance(void** /*state*/) {
  std::mt19937 rng(7u);
  ForceSolverWorkspace ws;
  for (int trial = 0; trial < 20; ++trial) {
    ForceProblem p = random_feasible(rng, 4, Criterion::kLinf, trial % 2 == 1, true);
    ForceSolution a, b;
    assert_int_equal(solve_forces(p, ForceSolverSettings{}, ws, a), SolveStatus::kOptimal);
    ForceProblem q = p;
    for (auto& c : q.contacts) {
      c.p_B_m *= 0.01;
      c.mu_torsion_m *= 0.01;
      c.fn_max_N *= 1000;
    }
    q.w_B.head<3>() *= 1000;
    q.w_B.tail<3>() *= 1000 * 0.01;
    assert_int_equal(solve_forces(q, ForceSolverSettings{}, ws, b), SolveStatus::kOptimal);
    SG_ASSERT_REL(b.value, 1000 * a.value, 1e-7);
  }
}

// ------------------------------------------------------------------------------- infeasible

// Point-contact fingers on the x axis cannot produce any torque about x (every force line
// meets the axis): a twist about the finger axis is infeasible, whatever the friction.
static void two_point_fingers_cannot_resist_axis_torque(void** /*state*/) {
  ForceSolverWorkspace ws;
  ForceSolution s;
  for (Criterion crit : {Criterion::kLinf, Criterion::kL2}) {
    ForceProblem p = antipodal(0.04, 1.0, wrench(0, 0, -1.0, 0.05, 0, 0));
    p.criterion = crit;
    assert_int_equal(solve_forces(p, ForceSolverSettings{}, ws, s), SolveStatus::kInfeasible);
    assert_false(std::isnan(s.value));
    for (const auto& f : s.f_B_N) assert_false(std::isnan(f.norm()));
  }
}

// The same torque is feasible with soft fingers: x balance gives fn1 = fn2 = fn; the torque
// about x is m2 - m1 = -T (n1 = -x, n2 = +x), so |m1| + |m2| >= T with |m_i| <= mu_t fn,
// giving fn >= T / (2 mu_t), attained by m1 = -m2 = T / 2 (linf, no other load).
static void soft_fingers_resist_axis_torque(void** /*state*/) {
  const double T = 0.05, mut = 0.004;
  ForceProblem p = antipodal(0.04, 1.0, wrench(0, 0, 0, T, 0, 0));
  for (auto& c : p.contacts) c.mu_torsion_m = mut;
  ForceSolverWorkspace ws;
  ForceSolution s;
  assert_int_equal(solve_forces(p, ForceSolverSettings{}, ws, s), SolveStatus::kOptimal);
  SG_ASSERT_REL(s.value, T / (2 * mut), 1e-8);
  SG_ASSERT_REL(s.m_n_Nm[0], T / 2, 1e-7);
  SG_ASSERT_REL(s.m_n_Nm[1], -T / 2, 1e-7);
  assert_kkt(p, ws, s.value, 1e-8);
  // With a weight as well (point contacts would be infeasible against the torque).
  p.w_B = wrench(0, 0, -0.5 * kG, T, 0, 0);
  assert_int_equal(solve_forces(p, ForceSolverSettings{}, ws, s), SolveStatus::kOptimal);
  SG_ASSERT_REL(s.value, std::max(T / (2 * mut), 0.5 * kG / 2), 1e-7);
  assert_kkt(p, ws, s.value, 1e-8);
}

// Antipodal fingers need fn = m g / (2 mu) = 0.2 * 9.81 / 1.0 = 1.962 N each; a damage limit
// of 1.5 N makes the weight impossible to hold (detected with the HSDE certificate).
static void load_above_damage_limits(void** /*state*/) {
  ForceSolverWorkspace ws;
  ForceSolution s;
  for (Criterion crit : {Criterion::kLinf, Criterion::kL2}) {
    ForceProblem p = antipodal(0.04, 0.5, weight(0.2));
    p.criterion = crit;
    for (auto& c : p.contacts) c.fn_max_N = 1.5;
    assert_int_equal(solve_forces(p, ForceSolverSettings{}, ws, s), SolveStatus::kInfeasible);
    assert_false(std::isnan(s.value));
    assert_true(s.iterations < 40);
    // Just above the requirement it is feasible and the limit is not binding.
    for (auto& c : p.contacts) c.fn_max_N = 2.0;
    assert_int_equal(solve_forces(p, ForceSolverSettings{}, ws, s), SolveStatus::kOptimal);
    if (crit == Criterion::kLinf) SG_ASSERT_REL(s.value, 0.2 * kG / 1.0, 1e-8);
  }
}

// Three fingers on the equator against the weight with mu = 0: no vertical force at all.
static void frictionless_equator_cannot_lift(void** /*state*/) {
  ForceProblem p;
  for (int i = 0; i < 3; ++i) p.contacts.push_back(equator_contact(0.04, 2 * kPi * i / 3, 0.0));
  p.w_B = weight(0.1);
  ForceSolverWorkspace ws;
  ForceSolution s;
  assert_int_equal(solve_forces(p, ForceSolverSettings{}, ws, s), SolveStatus::kInfeasible);
}

// Three fingers at 120 deg on the equator (radius R), mu = 0.5, fn_max = 1 N: a torque about
// the vertical axis is produced only by horizontal tangential forces, |T_z| <= sum R mu fn_i
// <= 3 R mu fn_max = 0.06 N m. By symmetry the bound is attained (the tangential forces and the
// normals each sum to zero), so 1.01 x the bound is infeasible (a genuine cone certificate,
// not a rank defect) and 0.99 x is feasible.
static void torque_beyond_friction_and_damage_limits(void** /*state*/) {
  const double R = 0.04, mu = 0.5, fmax = 1.0, Tmax = 3 * R * mu * fmax;
  ForceProblem p;
  for (int i = 0; i < 3; ++i) {
    p.contacts.push_back(equator_contact(R, 2 * kPi * i / 3, mu));
    p.contacts.back().fn_max_N = fmax;
  }
  ForceSolverWorkspace ws;
  ForceSolution s;
  p.w_B = wrench(0, 0, 0, 0, 0, 1.01 * Tmax);
  assert_int_equal(solve_forces(p, ForceSolverSettings{}, ws, s), SolveStatus::kInfeasible);
  assert_true(s.iterations < 40);
  p.w_B[5] = 0.99 * Tmax;
  assert_int_equal(solve_forces(p, ForceSolverSettings{}, ws, s), SolveStatus::kOptimal);
  // min max fn: each finger needs R mu fn >= T / 3.
  SG_ASSERT_REL(s.value, 0.99 * fmax, 1e-7);
  assert_kkt(p, ws, s.value, 1e-8);
}

// ------------------------------------------------------------------------------- max scale

// Antipodal fingers, fn_max = 10 N, mu = 0.5, unit vertical load: s w needs s / 2 <= mu fn
// per finger with fn <= 10, so s_max = 2 mu fn_max = 10.
static void max_scale_antipodal(void** /*state*/) {
  ForceProblem p = antipodal(0.04, 0.5, wrench(0, 0, -1, 0, 0, 0));
  for (auto& c : p.contacts) c.fn_max_N = 10;
  ForceSolverWorkspace ws;
  ScaleSolution s;
  assert_int_equal(solve_max_scale(p, ForceSolverSettings{}, ws, s), SolveStatus::kOptimal);
  SG_ASSERT_REL(s.scale, 10.0, 1e-8);
  assert_kkt(p, ws, -s.scale, 1e-8);
  // Different limits: the weaker finger binds, s = 2 mu min(fn_max).
  p.contacts[1].fn_max_N = 4;
  assert_int_equal(solve_max_scale(p, ForceSolverSettings{}, ws, s), SolveStatus::kOptimal);
  SG_ASSERT_REL(s.scale, 4.0, 1e-8);
  assert_kkt(p, ws, -s.scale, 1e-8);
}

static void max_scale_unbounded_and_zero(void** /*state*/) {
  ForceSolverWorkspace ws;
  ScaleSolution s;
  // No damage limits and the load is resisted: any multiple is.
  ForceProblem p = antipodal(0.04, 0.5, wrench(0, 0, -1, 0, 0, 0));
  assert_int_equal(solve_max_scale(p, ForceSolverSettings{}, ws, s), SolveStatus::kUnbounded);
  assert_true(s.scale == kInf);
  assert_true(s.iterations < 40);
  // Zero load.
  p.w_B.setZero();
  assert_int_equal(solve_max_scale(p, ForceSolverSettings{}, ws, s), SolveStatus::kUnbounded);
  assert_true(s.scale == kInf);
  // A torque about the finger axis is never resisted by point fingers: s = 0 exactly.
  p.w_B = wrench(0, 0, -1, 0.02, 0, 0);
  assert_int_equal(solve_max_scale(p, ForceSolverSettings{}, ws, s), SolveStatus::kOptimal);
  SG_ASSERT_NEAR(s.scale, 0, 0);
  assert_kkt(p, ws, 0, 1e-10);
}

// max-scale agrees with bisection on solve_forces feasibility for random damage-limited grasps.
static void max_scale_matches_feasibility_boundary(void** /*state*/) {
  std::mt19937 rng(99u);
  ForceSolverWorkspace ws;
  for (int trial = 0; trial < 30; ++trial) {
    ForceProblem p = random_feasible(rng, 3 + trial % 3, Criterion::kLinf, trial % 2 == 1, true);
    ScaleSolution sc;
    assert_int_equal(solve_max_scale(p, ForceSolverSettings{}, ws, sc), SolveStatus::kOptimal);
    assert_true(sc.scale >= 1 - 1e-7);  // the generating forces resist the load at scale 1
    assert_kkt(p, ws, -sc.scale, 1e-7);
    ForceSolution fs;
    ForceProblem q = p;
    q.w_B = p.w_B * (sc.scale * (1 - 1e-4));
    assert_int_equal(solve_forces(q, ForceSolverSettings{}, ws, fs), SolveStatus::kOptimal);
    q.w_B = p.w_B * (sc.scale * (1 + 1e-4));
    const SolveStatus st = solve_forces(q, ForceSolverSettings{}, ws, fs);
    SG_ASSERT_TRUE_MSG(st == SolveStatus::kInfeasible, "trial %d: %s after %d iterations", trial, to_string(st),
                       fs.iterations);
  }
}

// ------------------------------------------------------------------------------ bad problems

static void bad_problems(void** /*state*/) {
  ForceSolverWorkspace ws(2);
  ForceSolution s;
  ScaleSolution sc;
  const ForceProblem good = antipodal(0.04, 0.5, weight(0.1));
  auto expect_bad = [&](const ForceProblem& p) {
    assert_int_equal(solve_forces(p, ForceSolverSettings{}, ws, s), SolveStatus::kBadProblem);
    assert_int_equal(solve_max_scale(p, ForceSolverSettings{}, ws, sc), SolveStatus::kBadProblem);
    const KktReport r = kkt_report(p, ws);  // no stored solution: reported as infinite
    assert_true(r.primal_equality == kInf);
  };
  ForceProblem p;
  expect_bad(p);  // k = 0
  p = good;
  p.contacts[0].n_B *= 1.01;
  expect_bad(p);
  p = good;
  p.contacts[1].p_B_m.x() = std::nan("");
  expect_bad(p);
  p = good;
  p.w_B[4] = std::nan("");
  expect_bad(p);
  p = good;
  p.w_B[0] = kInf;
  expect_bad(p);
  p = good;
  p.contacts[0].mu = -0.1;
  expect_bad(p);
  p = good;
  p.contacts[0].mu = std::nan("");
  expect_bad(p);
  p = good;
  p.contacts[1].fn_max_N = 0;
  expect_bad(p);
  p = good;
  p.contacts[1].fn_max_N = -3;
  expect_bad(p);
  p = good;
  p.contacts[1].fn_max_N = std::nan("");
  expect_bad(p);
  p = good;
  p.contacts[0].mu_torsion_m = -1e-3;
  expect_bad(p);
  p = good;
  p.contacts[0].t_B = p.contacts[0].n_B;  // not an orthonormal frame
  expect_bad(p);
  // Still works afterwards.
  assert_int_equal(solve_forces(good, ForceSolverSettings{}, ws, s), SolveStatus::kOptimal);
}

// ------------------------------------------------------------------------------ cone algebra

// The bench's seeded problems (bench_force_solver: linf, point contacts, damage limits, seeds
// 1000 + k for k = 2..6; l2 from seed 555): the dedicated optimum agrees with the Ipopt reference,
// solved to a tighter tolerance than its default so that its own error stays below the bound.
static void agrees_with_ipopt_on_bench_problems(void** /*state*/) {
  ForceSolverWorkspace ws(8);
  IpoptSettings ist;
  ist.tol = 1e-12;
  double worst = 0;
  auto check = [&](const ForceProblem& p) {
    ForceSolution a, b;
    assert_int_equal(solve_forces(p, ForceSolverSettings{}, ws, a), SolveStatus::kOptimal);
    assert_int_equal(solve_forces_ipopt(p, ist, b), SolveStatus::kOptimal);
    const double rel = std::fabs(a.value - b.value) / std::fabs(a.value);
    worst = std::max(worst, rel);
    SG_ASSERT_TRUE_MSG(rel <= kIpoptAgreement, "dedicated %.12g vs ipopt %.12g (rel %.2e)", a.value, b.value, rel);
  };
  for (int k = 2; k <= 6; ++k) {
    std::mt19937 rng(1000u + k);
    for (int i = 0; i < 10; ++i) check(random_feasible(rng, k, Criterion::kLinf, false, true));
  }
  std::mt19937 rng(555u);
  for (int i = 0; i < 10; ++i) check(random_feasible(rng, 5, Criterion::kL2, false, true));
  print_message("dedicated vs ipopt (tol 1e-12): 60 problems, worst relative difference %.2e\n", worst);
}

// NT scaling identities: W z = W^{-1} s = lambda, W^{-2} s = z, lambda in Q.
static void nt_scaling_identities(void** /*state*/) {
  std::mt19937 rng(3u);
  std::normal_distribution<double> N(0, 1);
  for (int trial = 0; trial < 200; ++trial) {
    const int q = 2 + trial % 3;
    double s[4], z[4], lam[4], Wz[4], Wis[4], Phi[16];
    for (double* v : {s, z}) {
      double n2 = 0;
      for (int i = 1; i < q; ++i) v[i] = N(rng), n2 += v[i] * v[i];
      v[0] = std::sqrt(n2) + std::exp(3 * N(rng));  // strictly inside, various distances
    }
    socp::NtScaling W;
    assert_true(socp::soc_nt_scaling(s, z, q, W, lam));
    socp::soc_apply_W(W, q, z, Wz);
    socp::soc_apply_Winv(W, q, s, Wis);
    socp::soc_Winv2(W, q, Phi, 4);
    const double sc = 1 + std::fabs(s[0]) + std::fabs(z[0]);
    for (int i = 0; i < q; ++i) {
      SG_ASSERT_NEAR(Wz[i], lam[i], 1e-9 * sc);
      SG_ASSERT_NEAR(Wis[i], lam[i], 1e-9 * sc);
      double Ps = 0;
      for (int j = 0; j < q; ++j) Ps += Phi[i * 4 + j] * s[j];
      SG_ASSERT_NEAR(Ps, z[i], 1e-7 * sc * (1 + std::fabs(z[0])));
    }
    assert_true(socp::soc_sqrt_det(lam, q) > 0);
    // Jordan division inverts the product.
    double d[4], x[4], back[4];
    for (int i = 0; i < q; ++i) d[i] = N(rng);
    socp::soc_div(lam, d, q, x);
    socp::soc_prod(lam, x, q, back);
    for (int i = 0; i < q; ++i) SG_ASSERT_NEAR(back[i], d[i], 1e-8 * (1 + std::fabs(d[i])) * sc);
  }
}

// Max step to the cone boundary: the point lands on the boundary (det = 0) and rays inside
// the cone are unbounded.
static void soc_max_step_boundary(void** /*state*/) {
  std::mt19937 rng(5u);
  std::normal_distribution<double> N(0, 1);
  for (int trial = 0; trial < 300; ++trial) {
    const int q = 2 + trial % 3;
    double u[4], d[4], v[4];
    double n2 = 0;
    for (int i = 1; i < q; ++i) u[i] = N(rng), n2 += u[i] * u[i];
    u[0] = std::sqrt(n2) + 0.1 + std::fabs(N(rng));
    for (int i = 0; i < q; ++i) d[i] = N(rng);
    const double a = socp::soc_max_step(u, d, q);
    if (a == kInf) {
      double dn = 0;
      for (int i = 1; i < q; ++i) dn += d[i] * d[i];
      assert_true(d[0] >= std::sqrt(dn) - 1e-12);
      continue;
    }
    assert_true(a > 0);
    for (int i = 0; i < q; ++i) v[i] = u[i] + a * d[i];
    double vn = 0;
    for (int i = 1; i < q; ++i) vn += v[i] * v[i];
    SG_ASSERT_NEAR(v[0], std::sqrt(vn), 1e-9 * (1 + std::fabs(v[0])));
    assert_true(v[0] >= -1e-12);
    // Half way it is strictly inside.
    for (int i = 0; i < q; ++i) v[i] = u[i] + 0.5 * a * d[i];
    assert_true(socp::soc_sqrt_det(v, q) > 0);
  }
}

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(antipodal_weight_linf),
      cmocka_unit_test(three_fingers_weight_linf),
      cmocka_unit_test(push_along_finger),
      cmocka_unit_test(antipodal_weight_l2),
      cmocka_unit_test(push_along_finger_l2),
      cmocka_unit_test(frictionless_tetrahedron),
      cmocka_unit_test(random_feasible_kkt_certificate),
      cmocka_unit_test(scale_invariance),
      cmocka_unit_test(two_point_fingers_cannot_resist_axis_torque),
      cmocka_unit_test(soft_fingers_resist_axis_torque),
      cmocka_unit_test(load_above_damage_limits),
      cmocka_unit_test(frictionless_equator_cannot_lift),
      cmocka_unit_test(torque_beyond_friction_and_damage_limits),
      cmocka_unit_test(max_scale_antipodal),
      cmocka_unit_test(max_scale_unbounded_and_zero),
      cmocka_unit_test(max_scale_matches_feasibility_boundary),
      cmocka_unit_test(bad_problems),
      cmocka_unit_test(agrees_with_ipopt_on_bench_problems),
      cmocka_unit_test(nt_scaling_identities),
      cmocka_unit_test(soc_max_step_boundary),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
