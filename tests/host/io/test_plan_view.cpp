// Suite for io/plan_view (`softgrasp plan --view`): the page of the apple plan (examples/
// apple_plan.yaml, one start) carries the scene the issue asks for (every load, the fingertip
// radius, the friction cones' half-angles atan(mu), the exclusion zones, the hold verdicts),
// escapes "</", and, rendered by headless Chromium, runs without a script error and draws.
#include "sg_test.hpp"

#include <cstdio>
#include <cstdlib>
#include <unistd.h>

#include "softgrasp/io/document.hpp"
#include "softgrasp/io/plan_input.hpp"
#include "softgrasp/io/plan_view.hpp"

namespace {

using softgrasp::Plan;
using softgrasp::PlanSetup;

PlanSetup g_setup;
Plan g_plan;
std::string g_html;

int plan_apple(void** /*state*/) {
  g_setup = softgrasp::read_plan_input(softgrasp::load_document(std::string(SOFTGRASP_EXAMPLES) + "/apple_plan.yaml"));
  g_setup.options.starts = 1;
  g_setup.options.quiet = true;
  g_plan = softgrasp::plan_grasp(g_setup.problem, g_setup.options);
  if (!g_plan.found) {
    std::fprintf(stderr, "apple plan not found: %s\n", g_plan.message.c_str());
    return -1;
  }
  g_html = softgrasp::plan_view_html(g_setup, g_plan);
  return 0;
}

// The scene JSON between "const S = " and the next ";\n".
nlohmann::json scene_of(const std::string& html) {
  const std::string key = "const S = ";
  const size_t a = html.find(key);
  if (a == std::string::npos) return nullptr;
  const size_t b = html.find(";\n", a);
  return nlohmann::json::parse(html.substr(a + key.size(), b - a - key.size()));
}

void test_scene_has_loads_tips_cones_and_zones(void** /*state*/) {
  const nlohmann::json s = scene_of(g_html);
  assert_true(s.is_object());
  // Every load of the plan, the worst preselected.
  assert_int_equal(s["loads"].size(), g_plan.evaluation.loads.size());
  assert_int_equal(s["worst_load"].get<int>(), g_plan.evaluation.worst_load);
  assert_true(g_plan.evaluation.loads.size() == 52);  // 26 gravity + 26 shake directions
  // The fingertip: dragon_skin_30, a 12.5 mm hemisphere; centre = contact + r * outward normal.
  SG_ASSERT_NEAR(s["tip_radius_m"].get<double>(), 0.0125, 1e-12);
  const double mu = 0.36;  // the apple preset's friction coefficient
  const double half = std::atan(mu);
  SG_ASSERT_NEAR(half, 0.345556, 1e-6);
  assert_int_equal(s["contacts"].size(), 3);
  for (size_t i = 0; i < 3; ++i) {
    const nlohmann::json& c = s["contacts"][i];
    SG_ASSERT_NEAR(c["cone_half_angle_rad"].get<double>(), half, 1e-9);
    const auto& p = g_plan.points[i];
    for (int d = 0; d < 3; ++d) SG_ASSERT_NEAR(c["tip_center_m"][d].get<double>(), p.p_B_m[d] + 0.0125 * p.n_B[d], 1e-12);
  }
  // The exclusion zones of the example: stem and calyx, 0.35 rad about +z and -z.
  assert_int_equal(s["exclusions"].size(), 2);
  assert_string_equal(s["exclusions"][0]["label"].get<std::string>().c_str(), "stem");
  SG_ASSERT_NEAR(s["exclusions"][1]["axis"][2].get<double>(), -1, 1e-12);
  SG_ASSERT_NEAR(s["exclusions"][1]["half_angle_rad"].get<double>(), 0.35, 1e-12);
  SG_ASSERT_NEAR(s["min_distance_m"].get<double>(), 0.025, 1e-12);
  const std::string cap = s["caption"];
  SG_ASSERT_TRUE_MSG(cap.find("min spacing 25.0 mm") != std::string::npos, "caption: %s", cap.c_str());
  SG_ASSERT_TRUE_MSG(cap.find("stem 20 deg") != std::string::npos, "caption: %s", cap.c_str());
  // Per load and contact: fn and friction use |f_t| / (mu fn), recomputed here from f and n.
  const auto& wl = s["loads"][static_cast<size_t>(g_plan.evaluation.worst_load)];
  for (size_t i = 0; i < 3; ++i) {
    const Eigen::Vector3d f = g_plan.evaluation.loads[static_cast<size_t>(g_plan.evaluation.worst_load)].contacts[i].f_B_N;
    const Eigen::Vector3d n = -g_plan.points[i].n_B;
    const double fn = f.dot(n), ft = (f - fn * n).norm();
    SG_ASSERT_NEAR(wl["contacts"][i]["fn_N"].get<double>(), fn, 1e-6);
    SG_ASSERT_NEAR(wl["contacts"][i]["friction_use"].get<double>(), ft / (mu * fn), 1e-6);
  }
  // The hold verdicts (the preload plan has the compliant response): one per load, counted in the caption.
  assert_true(g_plan.hold.evaluated);
  int held = 0;
  for (size_t j = 0; j < s["loads"].size(); ++j) {
    assert_true(s["loads"][j]["held"].is_boolean());
    held += s["loads"][j]["held"].get<bool>();
  }
  assert_int_equal(held, g_plan.hold.prediction.held);
  const std::string words = std::to_string(held) + " of 52 loads held";
  SG_ASSERT_TRUE_MSG(cap.find(words) != std::string::npos, "caption lacks '%s': %s", words.c_str(), cap.c_str());
  // Self-contained: nothing fetched.
  assert_true(g_html.find("http") == std::string::npos);
  assert_true(g_html.find("<select id=\"load\">") != std::string::npos);
}

void test_closing_tags_in_labels_are_escaped(void** /*state*/) {
  Plan p = g_plan;
  p.evaluation.loads[0].label = "</script><b>x";
  const std::string html = softgrasp::plan_view_html(g_setup, p);
  assert_true(html.find("</script><b>x") == std::string::npos);
  assert_string_equal(scene_of(html)["loads"][0]["label"].get<std::string>().c_str(), "</script><b>x");
}

// Headless Chromium's DOM after the page ran: the text of <div id="status">, or why not.
bool chromium_present() { return std::system("command -v chromium >/dev/null 2>&1") == 0; }

std::string rendered_status(const std::string& html, const char* name, std::string* dom_out = nullptr) {
  const std::string path = "/tmp/sg_test_plan_view_" + std::to_string(getpid()) + "_" + name + ".html";
  std::ofstream(path) << html;
  const std::string cmd = "timeout 120 chromium --headless=new --no-sandbox --disable-gpu --window-size=800,600 "
                          "--virtual-time-budget=3000 --dump-dom " + path + " 2>/dev/null";
  std::string dom;
  if (FILE* f = popen(cmd.c_str(), "r")) {
    char buf[4096];
    for (size_t n; (n = fread(buf, 1, sizeof buf, f)) > 0;) dom.append(buf, n);
    pclose(f);
  }
  std::remove(path.c_str());
  if (dom_out) *dom_out = dom;
  const std::string key = "<div id=\"status\">";
  const size_t a = dom.find(key);
  if (a == std::string::npos) return "no status in the DOM (" + std::to_string(dom.size()) + " bytes)";
  return dom.substr(a + key.size(), dom.find("</div>", a) - a - key.size());
}

void test_chromium_renders_without_error(void** /*state*/) {
  if (!chromium_present()) {
    std::fprintf(stderr, "SKIP: chromium not installed (tools/install-deps.sh installs it as root)\n");
    skip();
  }
  const std::string st = rendered_status(g_html, "ok");
  std::fprintf(stderr, "chromium status: %s\n", st.c_str());
  long drawn = 0, total = 0;
  SG_ASSERT_TRUE_MSG(std::sscanf(st.c_str(), "ok pixels=%ld of %ld", &drawn, &total) == 2, "status: %s", st.c_str());
  // The canvas fills the window (800 px wide; --dump-dom's viewport is less than 600 high).
  SG_ASSERT_TRUE_MSG(total >= 800 * 400 && total <= 800 * 600, "canvas of %ld pixels", total);
  // Measured: 16 % of the canvas (the apple, 40 mm semi-axes in a view of 1.6 x 40 mm per 0.38
  // of the height, ~12 %; the fingertips, cones, axes and labels); 7 % with no face drawn.
  SG_ASSERT_TRUE_MSG(drawn > total / 8, "only %ld of %ld pixels drawn", drawn, total);
}

void test_chromium_reports_a_script_error(void** /*state*/) {
  if (!chromium_present()) {
    std::fprintf(stderr, "SKIP: chromium not installed (tools/install-deps.sh installs it as root)\n");
    skip();
  }
  // The harness must see a broken page: a call to an undefined function inside draw().
  std::string broken = g_html;
  const size_t at = broken.find("function draw(){");
  assert_true(at != std::string::npos);
  broken.insert(at + 16, " no_such_function();");
  const std::string st = rendered_status(broken, "broken");
  SG_ASSERT_TRUE_MSG(st.rfind("error: ", 0) == 0 && st.find("no_such_function") != std::string::npos, "status: %s", st.c_str());
}

void test_chromium_selector_redraws_another_load(void** /*state*/) {
  if (!chromium_present()) {
    std::fprintf(stderr, "SKIP: chromium not installed (tools/install-deps.sh installs it as root)\n");
    skip();
  }
  // Pick load 0 in the selector (the worst is another): the table names it and the page redraws.
  assert_true(g_plan.evaluation.worst_load != 0);
  std::string html = g_html;
  html.insert(html.rfind("</body>"),
              "<script>const s0 = document.getElementById('load'); s0.value = '0'; s0.onchange();</script>");
  std::string dom;
  const std::string st = rendered_status(html, "select", &dom);
  SG_ASSERT_TRUE_MSG(st.rfind("ok pixels=", 0) == 0, "status: %s", st.c_str());
  const std::string label = g_plan.evaluation.loads[0].label;
  const std::string key = "<div id=\"table\">";
  const size_t t = dom.find(key);
  assert_true(t != std::string::npos);
  SG_ASSERT_TRUE_MSG(dom.compare(t + key.size(), label.size() + 1, label + ":") == 0, "table: %.80s", dom.c_str() + t);
  // Every load in the selector, marked held or slipped.
  size_t options = 0;
  for (size_t at = dom.find("<option"); at != std::string::npos; at = dom.find("<option", at + 1)) ++options;
  assert_int_equal(options, g_plan.evaluation.loads.size());
  assert_true(dom.find("class=\"held\"") != std::string::npos);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_scene_has_loads_tips_cones_and_zones),
      cmocka_unit_test(test_closing_tags_in_labels_are_escaped),
      cmocka_unit_test(test_chromium_renders_without_error),
      cmocka_unit_test(test_chromium_reports_a_script_error),
      cmocka_unit_test(test_chromium_selector_redraws_another_load),
  };
  return cmocka_run_group_tests(tests, plan_apple, nullptr);
}
