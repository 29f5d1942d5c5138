// Tests for sim/contact_model against closed forms: Hertz sphere-sphere (A.5), Walton's
// tangential stiffness (A.7), the Coulomb bound (A.2), Kelvin-Voigt damping (A.4), A.18.
#include "sg_test.hpp"

#include "softgrasp/geometry/composite_surface.hpp"
#include "softgrasp/mesh/mesh_surface.hpp"
#include "softgrasp/mesh/test_shapes.hpp"
#include "softgrasp/sim/contact_model.hpp"

using namespace softgrasp;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double R1 = 0.05, R2 = 0.0125;  // object sphere, tip
const ElasticMaterial kObj{1.0e6, 0.4}, kTip{0.9e6, 0.49};

struct Fixture {
  Superquadric sphere = make_superquadric({R1, R1, R1}, 1.0, 1.0);
  ContactPair pair = make_contact_pair(kObj, kTip, R2);
  ContactParams params;
  ContactCache cache;
  RigidBodyState obj;
  // Independent numbers (Johnson 1985, eq. 4.22 and 7.38; circular Hertz).
  double E_star = 1.0 / ((1 - 0.4 * 0.4) / 1.0e6 + (1 - 0.49 * 0.49) / 0.9e6);
  double G_star = 1.0 / ((2 - 0.4) / (1.0e6 / 2.8) + (2 - 0.49) / (0.9e6 / 2.98));
  double R = R1 * R2 / (R1 + R2);
  double hertz(double d) const { return 4.0 / 3.0 * E_star * std::sqrt(R) * std::pow(d, 1.5); }
  ContactEval eval(double delta, const Eigen::Vector3d& u = Eigen::Vector3d::Zero(),
                   const Eigen::Vector3d& v = Eigen::Vector3d::Zero(), const Eigen::Vector3d& w = Eigen::Vector3d::Zero(),
                   double theta = 0.0) {
    TipMotion tip{Eigen::Vector3d(0, 0, R1 + R2 - delta), v, w};
    ContactEval out;
    evaluate_contact(sphere, pair, params, obj, tip, u, theta, cache, out);
    return out;
  }
};
}  // namespace

static void normal_force_is_hertz(void**) {
  Fixture f;
  for (double d : {1e-5, 1e-4, 5e-4, 2e-3}) {
    f.cache = ContactCache{};
    const ContactEval c = f.eval(d);
    assert_true(c.active);
    SG_ASSERT_REL(c.delta_n_m, d, 1e-9);
    SG_ASSERT_REL(c.fn_N, f.hertz(d), 1e-6);
    // The tip pushes the object down (-z) at the top of the sphere; no tangential force at u = 0.
    SG_ASSERT_NEAR(c.f_obj_W_N.z(), -f.hertz(d), 1e-6 * f.hertz(d));
    SG_ASSERT_NEAR(c.f_obj_W_N.head<2>().norm(), 0.0, 1e-9);
    SG_ASSERT_NEAR(c.n_in_W.z(), -1.0, 1e-9);
    // Peak pressure p0 = 3P / (2 pi a^2), a = sqrt(R delta).
    SG_ASSERT_REL(c.p0_Pa, 3 * f.hertz(d) / (2 * kPi * f.R * d), 1e-6);
  }
}

static void apart_means_no_force(void**) {
  Fixture f;
  const ContactEval c = f.eval(-1e-4);
  assert_false(c.active);
  SG_ASSERT_NEAR(c.fn_N, 0.0, 0);
  SG_ASSERT_NEAR(c.f_obj_W_N.norm(), 0.0, 0);
  SG_ASSERT_NEAR(c.delta_n_m, -1e-4, 1e-9);
  // Far away: the broad phase answers without a closest-point query, still with a negative gap.
  f.cache = ContactCache{};
  assert_true(f.eval(-1.0).delta_n_m < 0.0);
}

static void stick_is_walton_and_slip_is_coulomb(void**) {
  Fixture f;
  f.params.mu = 0.5;
  const double d = 5e-4;
  const double kt = 16.0 / 3.0 * f.G_star * std::sqrt(f.R * d);  // A.7
  const Eigen::Vector3d u(2e-6, 0, 0);
  ContactEval c = f.eval(d, u);
  assert_false(c.slipping);
  SG_ASSERT_REL(c.ft_tip_W_N.x(), -kt * 2e-6, 1e-6);
  SG_ASSERT_REL(c.kt_N_per_m, kt, 1e-6);
  // Ten times the cone: the force saturates at mu fn, opposing u.
  const double u_slip = 10.0 * 0.5 * f.hertz(d) / kt;
  c = f.eval(d, Eigen::Vector3d(0, u_slip, 0));
  assert_true(c.slipping);
  SG_ASSERT_REL(c.ft_tip_W_N.norm(), 0.5 * f.hertz(d), 1e-9);
  assert_true(c.ft_tip_W_N.y() < 0.0);
  // Sliding further outward does not load the spring: du/dt has no outward part at the cone.
  c = f.eval(d, Eigen::Vector3d(0, u_slip, 0), Eigen::Vector3d(0, 0.01, 0));
  SG_ASSERT_NEAR(c.du_B_m_s.y(), 0.0, 1e-12);
  SG_ASSERT_NEAR(c.slip_rate_m_s, 0.01, 1e-12);
  // Frictionless: no tangential force at all.
  f.params.mu = 0.0;
  c = f.eval(d, u);
  SG_ASSERT_NEAR(c.ft_tip_W_N.norm(), 0.0, 0);
}

static void damping_is_kelvin_voigt_on_the_tangent_stiffness(void**) {
  Fixture f;
  f.params.relaxation_time_s = 0.01;
  const double d = 5e-4, v = 0.02;  // tip moving into the object at 2 cm/s
  const ContactEval c = f.eval(d, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, -v));
  SG_ASSERT_REL(c.delta_n_rate_m_s, v, 1e-9);
  const double kn = 1.5 * f.hertz(d) / d;
  SG_ASSERT_REL(c.fn_N, f.hertz(d) + 0.01 * kn * v, 1e-6);
  // Receding fast: the viscous part would pull; the contact force is clamped at zero.
  const ContactEval r = f.eval(d, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 10.0));
  SG_ASSERT_NEAR(r.fn_N, 0.0, 0);
}

static void torsion_is_a18(void**) {
  Fixture f;
  f.params.mu = 0.5;
  f.params.torsion_viscosity = 0.01;
  const double d = 5e-4, w = 0.3;
  const ContactEval c = f.eval(d, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, w));
  // T = mu_rot * (pi a^2) * omega_n with a^2 = R delta; on the object, about n_in = -z.
  const double T = 0.01 * kPi * f.R * d * w;
  SG_ASSERT_REL(std::fabs(c.torsion_Nm), T, 1e-6);
  SG_ASSERT_REL(std::fabs(c.T_obj_W_Nm.z()), T, 1e-6);
  assert_true(c.T_obj_W_Nm.z() > 0.0);  // the spinning tip drags the object along
}

// The combined limit surface (Xydas & Kao): (|f_t| / (mu f_n))^2 + (T / T_max)^2 <= 1.
// Closed forms for the circular contact of the fixture (Johnson 1985 4.22, 7.4):
//   a = sqrt(R delta), P = (4/3) E* sqrt(R) delta^(3/2), k_t = (16/3) G* sqrt(R delta),
//   k_tor = (16/3) G_t a^3 with 1/G_t = 1/G1 + 1/G2 (G = E / (2 (1 + nu))),
//   T_max = (3/8) mu a E(0) P = (3 pi / 16) mu a P   (E(0) = pi/2, the circle's elliptic integral).
// Stick states are set to fractions (ca, cb) of the two limits: k_t |u| = ca mu P,
// k_tor theta = cb T_max.
namespace {
struct Surface2 {
  Fixture f;
  double d = 5e-4, mu = 0.5;
  double a = std::sqrt(f.R * d), P = f.hertz(d);
  double kt = 16.0 / 3.0 * f.G_star * std::sqrt(f.R * d);
  double G_t = 1.0 / (2.8 / 1.0e6 + 2.98 / 0.9e6);
  double k_tor = 16.0 / 3.0 * G_t * a * a * a;
  double T_max = 3.0 * kPi / 16.0 * mu * a * P;
  Surface2() {
    f.params.mu = mu;
    f.params.torsion_viscosity = 0.0;  // the elastic twist alone (A.18's viscosity is tested above)
  }
  Eigen::Vector3d u_for(double ca) const { return Eigen::Vector3d(0, ca * mu * P / kt, 0); }
  double theta_for(double cb) const { return cb * T_max / k_tor; }
};
}  // namespace

static void friction_is_the_combined_limit_surface(void**) {
  Surface2 s;
  // Inside (0.6, 0.6): use = 0.6 sqrt(2) = 0.849 < 1, both elastic, unchanged.
  ContactEval c = s.f.eval(s.d, s.u_for(0.6), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), s.theta_for(0.6));
  assert_false(c.slipping);
  SG_ASSERT_REL(c.ft_tip_W_N.norm(), 0.6 * s.mu * s.P, 1e-6);
  SG_ASSERT_REL(c.torsion_Nm, 0.6 * s.T_max, 1e-6);  // T_tip = -k_tor theta, torsion_Nm = -T_tip
  SG_ASSERT_REL(c.T_max_Nm, s.T_max, 1e-6);
  SG_ASSERT_REL(c.k_tor_Nm_per_rad, s.k_tor, 1e-6);
  // (0.8, 0.8): each within its own limit (the separate caps would keep both), but
  // use = 0.8 sqrt(2) > 1: returned radially to the surface, both divided by use, so each is at
  // 1/sqrt(2) of its limit and (1/sqrt 2)^2 + (1/sqrt 2)^2 = 1.
  c = s.f.eval(s.d, s.u_for(0.8), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), s.theta_for(0.8));
  assert_true(c.slipping);
  SG_ASSERT_REL(c.ft_tip_W_N.norm(), s.mu * s.P / std::sqrt(2.0), 1e-6);
  assert_true(c.ft_tip_W_N.y() < 0.0);  // still opposing u
  SG_ASSERT_REL(c.torsion_Nm, s.T_max / std::sqrt(2.0), 1e-6);
  // Torsion alone beyond its limit (0, 3): T = T_max exactly, no tangential force.
  c = s.f.eval(s.d, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), s.theta_for(3.0));
  assert_true(c.slipping);
  SG_ASSERT_REL(c.torsion_Nm, s.T_max, 1e-9);
  SG_ASSERT_NEAR(c.ft_tip_W_N.norm(), 0.0, 1e-15);
}

static void stick_states_stop_growing_on_the_surface(void**) {
  // On the surface, state (0.8, 0.6) (|z| = 1), the tip sliding along u (v_t = +y) and spinning
  // with theta (omega_n = w . n_in > 0, n_in = -z): in the scaled state z = (k_t u / mu P,
  // k_tor theta / T_max) the rate's outward radial part is removed (weight 1 on the surface),
  // its part along the surface's tangent (-0.6, 0.8) kept:
  //   z . dz/dt = 0,   t . dz/dt = t . (k_t v / mu P, k_tor omega / T_max).
  Surface2 s;
  const double v = 0.01, w = 0.5;
  const ContactEval c = s.f.eval(s.d, s.u_for(0.8), Eigen::Vector3d(0, v, 0), Eigen::Vector3d(0, 0, -w), s.theta_for(0.6));
  const double sa = s.kt / (s.mu * s.P), sb = s.k_tor / s.T_max;
  const Eigen::Vector2d z(0.8, 0.6), t(-0.6, 0.8);
  const Eigen::Vector2d dz(sa * c.du_B_m_s.y(), sb * c.dtheta_rad_s), dz_in(sa * v, sb * w);
  SG_ASSERT_NEAR(z.dot(dz), 0.0, 1e-6 * dz_in.norm());
  SG_ASSERT_REL(t.dot(dz), t.dot(dz_in), 1e-6);
  // The sliding speed is the removed tangential rate: v - du_y.
  SG_ASSERT_REL(c.slip_rate_m_s, v - c.du_B_m_s.y(), 1e-9);
  assert_true(c.slip_rate_m_s > 0.0);
  // Moving inward (v_t = -y, omega_n < 0): nothing removed, the states unload elastically.
  const ContactEval in = s.f.eval(s.d, s.u_for(0.8), Eigen::Vector3d(0, -v, 0), Eigen::Vector3d(0, 0, w), s.theta_for(0.6));
  SG_ASSERT_REL(in.du_B_m_s.y(), -v, 1e-12);
  SG_ASSERT_REL(in.dtheta_rad_s, -w, 1e-12);
  SG_ASSERT_NEAR(in.slip_rate_m_s, 0.0, 0);
}

static void onset_starts_on_the_regular_solution(void**) {
  // A touch-down with the tip pressing at v_n and sliding at v_t. On one Hertz geometry
  // k_t / P = 4 G* / (E* delta) (A.7 over A.5, circular contact), so with u and delta both
  // growing from 0 the elastic state would sit at z_inf = 4 G* v_t / (E* mu v_n): above 1 the
  // contact slides from the first instant, its stick state growing at v_t / z_inf and |z| = 1.
  Fixture f;
  f.params.mu = 0.5;
  const double vn = 0.08;
  const double v_z1 = f.params.mu * vn * f.E_star / (4.0 * f.G_star);  // the v_t of z_inf = 1
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  for (double delta : {0.0, 1e-13}) {  // at the located touch-down, and a round-off deeper
    f.cache = ContactCache{};
    f.cache.onset = true;
    const ContactEval c = f.eval(delta, zero, Eigen::Vector3d(2.0 * v_z1, 0, -vn));  // z_inf = 2
    assert_true(c.active);
    SG_ASSERT_REL(c.du_B_m_s.x(), v_z1, 1e-9);
    SG_ASSERT_NEAR(c.du_B_m_s.tail<2>().norm(), 0.0, 1e-12 * v_z1);
    SG_ASSERT_REL(c.slip_rate_m_s, v_z1, 1e-9);  // the other half of the travel slides
    // Below z_inf = 1 it sticks: the whole travel is stored.
    f.cache = ContactCache{};
    f.cache.onset = true;
    const ContactEval s = f.eval(delta, zero, Eigen::Vector3d(0.5 * v_z1, 0, -vn));
    SG_ASSERT_REL(s.du_B_m_s.x(), 0.5 * v_z1, 1e-9);
    SG_ASSERT_NEAR(s.slip_rate_m_s, 0.0, 1e-12 * v_z1);
  }
  // Where the onset leaves it, the law finds the state on its limit surface and keeps it there:
  // at delta = v_n t and u = v_z1 t, z = k_t u / (mu P) = 1 and du/dt = v_z1 again.
  const double t = 1e-3, d = vn * t;
  f.cache = ContactCache{};
  const ContactEval c = f.eval(d, Eigen::Vector3d(v_z1 * t, 0, 0), Eigen::Vector3d(2.0 * v_z1, 0, -vn));
  const double kt = 16.0 / 3.0 * f.G_star * std::sqrt(f.R * d);
  SG_ASSERT_REL(kt * v_z1 * t / (f.params.mu * f.hertz(d)), 1.0, 1e-9);
  SG_ASSERT_REL(c.du_B_m_s.x(), v_z1, 1e-6);
  // A tip that grazes without pressing (v_n = 0) has no limit to grow into: nothing is stored.
  f.cache = ContactCache{};
  f.cache.onset = true;
  SG_ASSERT_NEAR(f.eval(0.0, zero, Eigen::Vector3d(v_z1, 0, 0)).du_B_m_s.norm(), 0.0, 0);
}

static void two_rigid_bodies_are_rejected(void**) {
  bool threw = false;
  try { (void)make_contact_pair(rigid_material(), rigid_material(), 0.01); } catch (const std::invalid_argument&) { threw = true; }
  assert_true(threw);
}

// The Surface path (mesh, composite) against the superquadric path and the closed form.
static void superquadric_surface_is_the_superquadric_path(void**) {
  // Through the Surface interface a superquadric takes the same code: identical numbers.
  Fixture f;
  const SuperquadricSurface surf(f.sphere);
  for (double d : {1e-4, 2e-3}) {
    const Eigen::Vector3d dir = Eigen::Vector3d(0.2, -0.1, 1.0).normalized();
    TipMotion tip{(R1 + R2 - d) * dir, Eigen::Vector3d(0.003, 0, -0.01), Eigen::Vector3d::Zero()};
    ContactCache c1, c2;
    ContactEval a, b;
    evaluate_contact(f.sphere, f.pair, f.params, f.obj, tip, Eigen::Vector3d(1e-6, 0, 0), 0.0, c1, a);
    evaluate_contact(surf, f.pair, f.params, f.obj, tip, Eigen::Vector3d(1e-6, 0, 0), 0.0, c2, b);
    assert_true(a.active && b.active);
    SG_ASSERT_NEAR(a.fn_N, b.fn_N, 0);
    SG_ASSERT_NEAR((a.f_obj_W_N - b.f_obj_W_N).norm(), 0.0, 0);
    SG_ASSERT_NEAR((a.T_obj_W_Nm - b.T_obj_W_Nm).norm(), 0.0, 0);
  }
}

static void composite_sphere_matches_hertz(void**) {
  // A one-part composite takes the general Surface path (closest point and curvature of the
  // part, no surface coordinates): the normal force is still the circular Hertz force, the
  // direction the sphere's radius, here off-axis and with the object moved and turned.
  Fixture f;
  const CompositeSurface comp({CompositePart{"ball", f.sphere, Eigen::Vector3d::Zero(), false}});
  RigidBodyState obj;
  obj.p_W_m = Eigen::Vector3d(0.1, -0.2, 0.05);
  obj.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  const Eigen::Vector3d dir = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  for (double d : {1e-5, 5e-4, 2e-3}) {
    TipMotion tip{obj.p_W_m + (R1 + R2 - d) * dir, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    ContactCache cache;
    ContactEval c;
    evaluate_contact(comp, f.pair, f.params, obj, tip, Eigen::Vector3d::Zero(), 0.0, cache, c);
    assert_true(c.active);
    SG_ASSERT_REL(c.delta_n_m, d, 1e-7);
    SG_ASSERT_REL(c.fn_N, f.hertz(d), 1e-6);
    SG_ASSERT_NEAR((c.f_obj_W_N + f.hertz(d) * dir).norm(), 0.0, 1e-6 * f.hertz(d));
  }
  // Apart: no force (broad phase on the bounding sphere, then the exact gap).
  ContactCache cache;
  ContactEval c;
  evaluate_contact(comp, f.pair, f.params, obj, TipMotion{obj.p_W_m + (R1 + R2 + 1e-4) * dir, {}, {}},
                   Eigen::Vector3d::Zero(), 0.0, cache, c);
  assert_false(c.active);
  SG_ASSERT_NEAR(c.delta_n_m, -1e-4, 1e-9);
}

static void mesh_sphere_matches_the_superquadric_sphere(void**) {
  // The 50 mm sphere as an icosphere mesh (subdivision 5, 20480 triangles) against the same
  // sphere as a superquadric. Two errors, both O(h^2) in the edge length h:
  //  - depth: the facets are chords; along the radius through a point in a face the mesh lies
  //    inside the sphere by at most s = max over faces of R1 - dist(centre, face plane) (the
  //    sagitta, ~ h^2 / (6 R1)), and by nothing at a vertex;
  //  - curvature: the vertex quadric fits are within 2e-3 of 1/R1 at this subdivision
  //    (tests/host/mesh/test_mesh_curvature.cpp); interpolated inside a face, within that too.
  // P = 4/3 E* sqrt(R_e) delta^(3/2), 1/R_e = kappa + 1/R2: dP/P <= 1.5 s/delta +
  // 0.5 (R_e/R1) eps_k (R_e/R1 = R2/(R1+R2)).
  Fixture f;
  const MeshSurface mesh(superquadric_mesh(f.sphere, 5), MeshSource{"icosphere", "m"});
  double sag = 0;
  const TriangleMesh& tm = mesh.mesh();
  for (const auto& t : tm.triangles) {
    const Eigen::Vector3d &a = tm.vertices_m[t[0]], &b = tm.vertices_m[t[1]], &c = tm.vertices_m[t[2]];
    const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
    sag = std::max(sag, R1 - std::fabs(n.dot(a - mesh.centre_m())));
  }
  assert_true(sag > 0 && sag < 2e-5);  // ~ h^2 / (6 R1) for h ~ 1.8 mm
  const double eps_k = 2e-3, d = 2e-3;
  const double bound = 1.5 * sag / d + 0.5 * R2 / (R1 + R2) * eps_k;
  // Directions: a vertex (the +z axis point: exact depth) and the centroids of three faces
  // (deepest chords), then one arbitrary direction.
  std::vector<Eigen::Vector3d> dirs = {Eigen::Vector3d::UnitZ()};
  for (int i : {0, 777, 5001}) {
    const auto& t = tm.triangles[static_cast<size_t>(i)];
    dirs.push_back(((tm.vertices_m[t[0]] + tm.vertices_m[t[1]] + tm.vertices_m[t[2]]) / 3.0 - mesh.centre_m()).normalized());
  }
  dirs.push_back(Eigen::Vector3d(0.2, 0.9, -0.4).normalized());
  for (size_t k = 0; k < dirs.size(); ++k) {
    // Tip centre along the direction from the mesh's centroid (= the sphere's centre to ~1e-18).
    TipMotion tip{mesh.centre_m() + (R1 + R2 - d) * dirs[k], Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    ContactCache cm, cs;
    ContactEval m, sq;
    evaluate_contact(mesh, f.pair, f.params, f.obj, tip, Eigen::Vector3d::Zero(), 0.0, cm, m);
    evaluate_contact(f.sphere, f.pair, f.params, f.obj, tip, Eigen::Vector3d::Zero(), 0.0, cs, sq);
    assert_true(m.active && sq.active);
    SG_ASSERT_REL(sq.fn_N, f.hertz(d), 1e-6);
    SG_ASSERT_TRUE_MSG(std::fabs(m.fn_N / sq.fn_N - 1.0) <= bound, "direction %zu: mesh %.6g N vs %.6g N, rel %.3g > bound %.3g",
                       k, m.fn_N, sq.fn_N, std::fabs(m.fn_N / sq.fn_N - 1.0), bound);
    // Depth never deeper than the sphere's, at most the sagitta shallower.
    assert_true(m.delta_n_m <= d + 1e-12 && m.delta_n_m >= d - sag - 1e-12);
    if (k == 0) SG_ASSERT_NEAR(m.delta_n_m, d, 1e-12);  // at a vertex the mesh is on the sphere
    // Direction: the interpolated vertex normal, O(h^2) from the sphere's normal at the same
    // point (vertex normals within 1e-4 at this h, test_mesh_curvature; interpolation inside a
    // face adds the same order). The contact point is the foot on the face plane, not on the
    // query ray, so compare with the sphere's normal there, p / |p|.
    SG_ASSERT_NEAR((m.n_in_W + m.p_W_m.normalized()).norm(), 0.0, 2e-4);
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(normal_force_is_hertz),
      cmocka_unit_test(apart_means_no_force),
      cmocka_unit_test(stick_is_walton_and_slip_is_coulomb),
      cmocka_unit_test(damping_is_kelvin_voigt_on_the_tangent_stiffness),
      cmocka_unit_test(torsion_is_a18),
      cmocka_unit_test(friction_is_the_combined_limit_surface),
      cmocka_unit_test(stick_states_stop_growing_on_the_surface),
      cmocka_unit_test(onset_starts_on_the_regular_solution),
      cmocka_unit_test(two_rigid_bodies_are_rejected),
      cmocka_unit_test(superquadric_surface_is_the_superquadric_path),
      cmocka_unit_test(composite_sphere_matches_hertz),
      cmocka_unit_test(mesh_sphere_matches_the_superquadric_sphere),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
