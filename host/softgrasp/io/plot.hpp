// PNG plots of CSV columns: the one way softgrasp's tools draw (sim's Figure A.4 panels, fit's
// data against model, log2csv's forces and joints). Runs tools/plot_csv.py under Debian's
// /usr/bin/python3 with python3-matplotlib (`make deps`), so the drawing code lives in one place.
#pragma once

#include <string>
#include <vector>

namespace softgrasp {

struct PlotPanel {
  std::string title;
  std::string ylabel;                       // with its unit, e.g. "force (N)"
  std::vector<std::string> columns;         // fnmatch globs of CSV header names, drawn as lines
  std::vector<std::string> point_columns;   // fnmatch globs, drawn as markers (measured data)
};

// Cells of the matching columns are left out (a gap in the line, not a value) where bit `bit`
// of `mask_column` is 0: a message that says a value did not arrive (fingers_valid) must not
// be drawn as the value 0.
struct PlotMask {
  std::vector<std::string> columns;         // fnmatch globs of CSV header names
  std::string mask_column;
  int bit = 0;                              // 0..31
};

struct PlotSpec {
  std::string title;
  std::string x_column = "t_s";
  std::string x_label;                      // default: x_column
  std::vector<PlotPanel> panels;            // stacked top to bottom, sharing the x axis
  std::vector<PlotMask> masks = {};         // none by default
};

// Draws the panels of spec from csv_path into png_path (written atomically). Throws InputError
// naming the file and the column when a glob matches nothing, or saying what to install when
// python3-matplotlib is missing. SOFTGRASP_TOOLS_DIR in the environment overrides where
// plot_csv.py is looked for (default: this source tree's tools/).
void plot_csv(const std::string& csv_path, const std::string& png_path, const PlotSpec& spec);

}  // namespace softgrasp
