#include "softgrasp/io/mjcf_export.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include "softgrasp/common/error.hpp"
#include "softgrasp/common/strfmt.hpp"
#include "softgrasp/contact/hertz.hpp"
#include "softgrasp/grasp/grasp_object.hpp"
#include "softgrasp/io/eval_input.hpp"
#include "softgrasp/io/json_reader.hpp"
#include "softgrasp/io/plan_report.hpp"

namespace softgrasp {

namespace {

constexpr double kStiffFinger_N_per_m = 2.0e4;  // sim/hold_test.hpp HoldOptions::servo_kp_N_per_m
constexpr double kDmax = 0.95;

std::string v3(const Eigen::Vector3d& v) { return strfmt("%.17g %.17g %.17g", v.x(), v.y(), v.z()); }

/// Stiffness of a finger axis: its own, or the stiff finger's servo when infinite.
double finite_stiffness(double k) { return std::isfinite(k) ? k : kStiffFinger_N_per_m; }

struct TipContact {
  Eigen::Vector3d p, n, t, o;  // contact point, push direction, tangents
  double mu = 0, mu_torsion_m = 0, P0_N = 0;
  bool soft = false, has_hertz = false;
  double kn_N_per_m = 0, delta0_m = 0;
};

}  // namespace

std::string plan_mjcf(const nlohmann::json& plan_doc, const MjcfOptions& opt) {
  const JsonReader root(plan_doc, "");
  if (!plan_doc.is_object() || !plan_doc.contains("found"))
    throw InputError("found", "not a plan document (softgrasp plan --out PLAN.json writes one)");
  if (!root.child("found").boolean()) throw InputError("found", "the plan found no grasp: nothing to export");
  const EvalSetup setup = read_eval_input(eval_input_of(plan_doc));
  if (!setup.object) throw InputError("input.object", "the plan names no object");
  const GraspObject& object = *setup.object;
  if (!object.mass_kg) throw InputError("input.object.mass_kg", "MuJoCo needs the object's mass: give object.mass_kg");
  const double m_obj = *object.mass_kg;
  const auto surface = object_surface(object);
  const JsonReader contacts = root.child("contacts");
  const size_t k = setup.model.contacts.size();
  if (contacts.array_size() != k)
    throw InputError("contacts", strfmt("lists %zu contacts, the plan's input %zu", contacts.array_size(), k));
  const double m_tip = opt.fingertip_mass_kg;
  const double m_red = m_obj * m_tip / (m_obj + m_tip);
  const double r_tip = setup.fingertip.radius_m;
  if (!std::isfinite(r_tip)) throw InputError("input.fingertip.radius_m", "a flat pad cannot be exported (a sphere is)");

  std::vector<TipContact> tips(k);
  double tau_min = 0.02;
  for (size_t i = 0; i < k; ++i) {
    const GraspContact& c = setup.model.contacts[i];
    TipContact& tc = tips[i];
    tc.p = c.frame.p_B_m, tc.n = c.frame.n_B, tc.t = c.frame.t_B, tc.o = c.frame.o_B;
    tc.mu = c.frame.mu;
    tc.mu_torsion_m = c.frame.mu_torsion_m;
    tc.soft = c.model == ContactModel::kSoft;
    tc.P0_N = contacts.element(i).child("planned_normal_force_N").positive();
    tc.has_hertz = c.has_hertz;
    if (c.has_hertz) {
      const HertzState h = hertz_at_force(c.hertz, tc.P0_N);
      tc.kn_N_per_m = h.kn_N_per_m;
      tc.delta0_m = h.delta_m;
      tau_min = std::min(tau_min, std::sqrt(m_red / tc.kn_N_per_m) / kDmax);
    }
  }
  const double dt = std::max(1e-5, std::min(1e-3, tau_min / 4));

  std::ostringstream x;
  x << "<!-- softgrasp export mjcf: the plan's grasp in MuJoCo (host/softgrasp/io/mjcf_export.hpp says how\n"
       "     each number is made). Object " << object.name << ", " << k << " fingertips, SI units. -->\n";
  x << "<mujoco model=\"softgrasp_plan\">\n";
  // MuJoCo's soft friction creeps under a steady tangential load (the apple of the demo slid
  // 6 mm/s): the no-slip solver and a larger impratio make static friction hold.
  x << strfmt("  <option timestep=\"%.6g\" gravity=\"0 0 %.17g\" integrator=\"implicitfast\" cone=\"elliptic\" impratio=\"10\" "
              "noslip_iterations=\"10\"/>\n", dt, -opt.gravity_m_s2);
  x << "  <compiler angle=\"radian\" autolimits=\"true\"/>\n";
  const SurfaceTriangles tri = surface->triangles();
  x << "  <asset>\n    <mesh name=\"object_mesh\" vertex=\"";
  for (size_t i = 0; i < tri.vertices_m.size(); ++i) x << (i ? " " : "") << v3(tri.vertices_m[i]);
  x << "\"\n      face=\"";
  for (size_t i = 0; i < tri.triangles.size(); ++i)
    x << (i ? " " : "") << tri.triangles[i][0] << ' ' << tri.triangles[i][1] << ' ' << tri.triangles[i][2];
  x << "\"/>\n  </asset>\n";
  x << "  <worldbody>\n";
  const Eigen::Matrix3d I = surface->inertia_kg_m2(m_obj);
  x << "    <body name=\"object\" pos=\"0 0 0\">\n      <freejoint name=\"object_free\"/>\n";
  x << strfmt("      <inertial pos=\"0 0 0\" mass=\"%.17g\" fullinertia=\"%.17g %.17g %.17g %.17g %.17g %.17g\"/>\n", m_obj,
              I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2));
  x << "      <geom name=\"object\" type=\"mesh\" mesh=\"object_mesh\" rgba=\"0.8 0.2 0.2 0.6\"/>\n    </body>\n";
  for (size_t i = 0; i < k; ++i) {
    const TipContact& tc = tips[i];
    const FingerCompliance& f = setup.hand.finger(i);
    const double kt = finite_stiffness(f.tangential_N_per_m);
    const bool force = f.control == FingerControl::kForce;
    const double kn = force ? 0.0 : finite_stiffness(f.normal_N_per_m);
    const double bt = 2 * std::sqrt(kt * m_tip), bn = 2 * std::sqrt((force ? kt : kn) * m_tip);
    const Eigen::Vector3d centre = tc.p - r_tip * tc.n;  // outside the surface, touching it at p
    x << strfmt("    <body name=\"tip%zu\" pos=\"%s\" gravcomp=\"1\">\n", i, v3(centre).c_str());
    x << strfmt("      <inertial pos=\"0 0 0\" mass=\"%.17g\" diaginertia=\"%.6g %.6g %.6g\"/>\n", m_tip,
                0.4 * m_tip * r_tip * r_tip, 0.4 * m_tip * r_tip * r_tip, 0.4 * m_tip * r_tip * r_tip);
    if (force)
      x << strfmt("      <joint name=\"tip%zu_n\" type=\"slide\" axis=\"%s\" damping=\"%.6g\"/>\n", i, v3(tc.n).c_str(), bn);
    else  // rest point P0/k past the touching position: the spring pushes with P0 there
      x << strfmt("      <joint name=\"tip%zu_n\" type=\"slide\" axis=\"%s\" stiffness=\"%.17g\" springref=\"%.17g\" damping=\"%.6g\"/>\n",
                  i, v3(tc.n).c_str(), kn, tc.P0_N / kn, bn);
    x << strfmt("      <joint name=\"tip%zu_t\" type=\"slide\" axis=\"%s\" stiffness=\"%.17g\" damping=\"%.6g\"/>\n", i,
                v3(tc.t).c_str(), kt, bt);
    x << strfmt("      <joint name=\"tip%zu_o\" type=\"slide\" axis=\"%s\" stiffness=\"%.17g\" damping=\"%.6g\"/>\n", i,
                v3(tc.o).c_str(), kt, bt);
    x << strfmt("      <geom name=\"tip%zu\" type=\"sphere\" size=\"%.17g\" contype=\"0\" conaffinity=\"0\" rgba=\"0.2 0.3 0.9 1\"/>\n",
                i, r_tip);
    x << "    </body>\n";
  }
  x << "  </worldbody>\n  <contact>\n";
  for (size_t i = 0; i < k; ++i) {
    const TipContact& tc = tips[i];
    std::string soft = "";
    if (tc.has_hertz)
      soft = strfmt(" solref=\"%.6g 1\" solimp=\"0.9 %.6g %.6g 0.5 2\"", std::sqrt(m_red / tc.kn_N_per_m) / kDmax, kDmax,
                    tc.delta0_m);
    x << strfmt("    <!-- contact %zu: planned normal force %.6g N", i, tc.P0_N);
    if (tc.has_hertz) x << strfmt(", Hertz penetration %.4g mm, tangent stiffness %.6g N/m", tc.delta0_m * 1e3, tc.kn_N_per_m);
    x << " -->\n";
    x << strfmt("    <pair geom1=\"object\" geom2=\"tip%zu\" condim=\"%d\" friction=\"%.17g %.17g %.17g 0 0\"%s/>\n", i,
                tc.soft ? 4 : 3, tc.mu, tc.mu, tc.mu_torsion_m, soft.c_str());
  }
  x << "  </contact>\n";
  bool any_force = false;
  for (size_t i = 0; i < k; ++i) any_force = any_force || setup.hand.finger(i).control == FingerControl::kForce;
  if (any_force) {
    x << "  <actuator>\n";
    for (size_t i = 0; i < k; ++i)
      if (setup.hand.finger(i).control == FingerControl::kForce)  // the force loop: P0 along n, whatever ctrl is
        x << strfmt("    <general name=\"tip%zu_force\" joint=\"tip%zu_n\" gainprm=\"0\" biastype=\"affine\" biasprm=\"%.17g 0 0\"/>\n",
                    i, i, tips[i].P0_N);
    x << "  </actuator>\n";
  }
  x << "</mujoco>\n";
  return x.str();
}

}  // namespace softgrasp
