// Suite for io/plot: the PNG really is drawn (size from figure inches x dpi), SVG and PDF by the
// output's extension, and bad panels or files are refused naming the column.
#include "sg_test.hpp"

#include <unistd.h>

#include "softgrasp/common/error.hpp"
#include "softgrasp/io/plot.hpp"

namespace {

std::string tmp_path(const char* name) { return "/tmp/sg_test_plot_" + std::to_string(getpid()) + "_" + name; }

void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// Width and height from the PNG's IHDR chunk (bytes 16..23, big-endian), 0 if not a PNG.
std::pair<uint32_t, uint32_t> png_size(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  unsigned char b[24] = {};
  f.read(reinterpret_cast<char*>(b), sizeof b);
  const unsigned char sig[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  if (f.gcount() != 24 || !std::equal(sig, sig + 8, b)) return {0, 0};
  auto be32 = [&](int i) { return uint32_t(b[i]) << 24 | uint32_t(b[i + 1]) << 16 | uint32_t(b[i + 2]) << 8 | b[i + 3]; };
  return {be32(16), be32(20)};
}

softgrasp::PlotSpec two_panels() {
  softgrasp::PlotSpec s;
  s.title = "test";
  s.panels.push_back({"position", "m", {"object_*_m"}, {}});
  s.panels.push_back({"force", "N", {"model_N"}, {"force_N"}});
  return s;
}

void test_draws_png_of_the_figure_size(void** /*state*/) {
  // Fixture: a small CSV with the columns two panels name.
  const std::string csv = tmp_path("ok.csv"), png = tmp_path("ok.png");
  write_text(csv, "t_s,object_x_m,object_y_m,force_N,model_N\n0,0,1,0,0\n0.5,0.1,0.9,1.1,1\n1,0.2,0.7,1.9,2\n");
  // Act
  softgrasp::plot_csv(csv, png, two_panels());
  // Assert: tools/plot_csv.py draws 8 in x 2.6 in per panel at 110 dpi: 880 x 572 pixels.
  const auto [w, h] = png_size(png);
  assert_int_equal(w, 880);
  assert_int_equal(h, 572);
  std::remove(csv.c_str());
  std::remove(png.c_str());
}

void test_unknown_column_is_named(void** /*state*/) {
  const std::string csv = tmp_path("bad.csv"), png = tmp_path("bad.png");
  write_text(csv, "t_s,force_N\n0,1\n");
  softgrasp::PlotSpec s;
  s.panels.push_back({"force", "N", {"torque_Nm"}, {}});
  try {
    softgrasp::plot_csv(csv, png, s);
    fail_msg("a panel naming a missing column was drawn");
  } catch (const softgrasp::InputError& e) {
    SG_ASSERT_TRUE_MSG(std::string(e.what()).find("torque_Nm") != std::string::npos, "message: %s", e.what());
  }
  assert_int_equal(access(png.c_str(), F_OK), -1);  // nothing half-written
  std::remove(csv.c_str());
}

void test_missing_csv_is_named(void** /*state*/) {
  const std::string csv = tmp_path("missing.csv");
  try {
    softgrasp::plot_csv(csv, tmp_path("missing.png"), two_panels());
    fail_msg("a missing CSV was accepted");
  } catch (const softgrasp::InputError& e) {
    SG_ASSERT_TRUE_MSG(std::string(e.what()).find(csv) != std::string::npos, "message: %s", e.what());
  }
}

// The format follows the output's extension: SVG text and PDF bytes, not PNG bytes renamed;
// an extension that names no format is refused and nothing is written.
void test_format_follows_the_extension(void** /*state*/) {
  const std::string csv = tmp_path("fmt.csv");
  write_text(csv, "t_s,object_x_m,object_y_m,force_N,model_N\n0,0,1,0,0\n1,0.2,0.7,1.9,2\n");
  auto head = [](const std::string& path, size_t n) {
    std::ifstream f(path, std::ios::binary);
    std::string b(n, '\0');
    f.read(&b[0], static_cast<std::streamsize>(n));
    b.resize(static_cast<size_t>(f.gcount()));
    return b;
  };
  const std::string svg = tmp_path("fmt.svg"), pdf = tmp_path("fmt.pdf"), png = tmp_path("fmt.PNG");
  softgrasp::plot_csv(csv, svg, two_panels());
  const std::string s = head(svg, 400);
  SG_ASSERT_TRUE_MSG(s.rfind("<?xml", 0) == 0 && s.find("<svg") != std::string::npos, "not SVG: %.40s", s.c_str());
  softgrasp::plot_csv(csv, pdf, two_panels());
  assert_string_equal(head(pdf, 5).c_str(), "%PDF-");
  softgrasp::plot_csv(csv, png, two_panels());  // upper-case extension: still PNG
  assert_int_equal(png_size(png).first, 880);
  const std::string bad = tmp_path("fmt.jpeg");
  try {
    softgrasp::plot_csv(csv, bad, two_panels());
    fail_msg("drew into a .jpeg");
  } catch (const softgrasp::InputError& e) {
    SG_ASSERT_TRUE_MSG(std::string(e.what()).find(".svg") != std::string::npos, "message: %s", e.what());
  }
  assert_int_equal(access(bad.c_str(), F_OK), -1);
  for (const std::string& p : {csv, svg, pdf, png}) std::remove(p.c_str());
}

}  // namespace

// A mask naming a column the CSV lacks, or a bit outside 0..31, is refused naming it; nothing is
// written.
void test_bad_masks_are_named(void** /*state*/) {
  const std::string csv = tmp_path("mask.csv"), png = tmp_path("mask.png");
  write_text(csv, "t_s,force_N,valid\n0,1,1\n1,2,0\n");
  softgrasp::PlotSpec s;
  s.panels.push_back({"force", "N", {"force_N"}, {}});
  s.masks.push_back({{"force_N"}, "fingers_valid", 0});
  try {
    softgrasp::plot_csv(csv, png, s);
    fail_msg("a mask on a missing column was drawn");
  } catch (const softgrasp::InputError& e) {
    SG_ASSERT_TRUE_MSG(std::string(e.what()).find("fingers_valid") != std::string::npos, "message: %s", e.what());
  }
  s.masks = {{{"force_N"}, "valid", 40}};
  try {
    softgrasp::plot_csv(csv, png, s);
    fail_msg("a mask bit of 40 was drawn");
  } catch (const softgrasp::InputError& e) {
    SG_ASSERT_TRUE_MSG(std::string(e.what()).find("40") != std::string::npos, "message: %s", e.what());
  }
  assert_int_equal(access(png.c_str(), F_OK), -1);
  s.masks = {{{"force_N"}, "valid", 0}};
  softgrasp::plot_csv(csv, png, s);
  assert_int_equal(access(png.c_str(), F_OK), 0);
  std::remove(csv.c_str());
  std::remove(png.c_str());
}

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_draws_png_of_the_figure_size),
      cmocka_unit_test(test_unknown_column_is_named),
      cmocka_unit_test(test_bad_masks_are_named),
      cmocka_unit_test(test_missing_csv_is_named),
      cmocka_unit_test(test_format_follows_the_extension),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
