// Tests for fit/csv_table: header and rows, comments, quoting, column mapping with negation, and
// every bad-file class as an InputError naming the line and the column.
#include "sg_test.hpp"
#include "host/io/input_error_check.hpp"

#include "softgrasp/fit/csv_table.hpp"

using namespace softgrasp;

static void reads_columns(void** /*state*/) {
  const CsvTable t = parse_csv_table("# rig 1, 2026-12-13\n\ndisplacement_m, force_N ,note\n0,0.1,a\n1e-3,\"2.5\",b\r\n", "t.csv");
  assert_int_equal(static_cast<int>(t.rows.size()), 2);
  const Eigen::VectorXd d = csv_column(t, "displacement_m"), F = csv_column(t, "force_N");
  SG_ASSERT_NEAR(d[1], 1e-3, 0);
  SG_ASSERT_NEAR(F[1], 2.5, 0);
  assert_int_equal(t.line[0], 4);  // comments and blank lines count in the line numbers
  assert_true(csv_has_column(t, "note"));
  assert_false(csv_has_column(t, "t_s"));
}

static void mapping_renames_and_negates(void** /*state*/) {
  const CsvTable t = parse_csv_table("t_s,fz_N,z_m\n0,-1.5,0\n1,-3,1e-4\n", "log.csv");
  ColumnMap m;
  parse_column_map("force_N=-fz_N, displacement_m=z_m", "--columns", m);
  const Eigen::VectorXd F = csv_column(t, "force_N", m);
  SG_ASSERT_NEAR(F[1], 3.0, 0);
  SG_ASSERT_NEAR(csv_column(t, "displacement_m", m)[1], 1e-4, 0);
  assert_true(csv_has_column(t, "force_N", m));
  expect_input_error([](const std::string& s) { ColumnMap mm; parse_column_map(s, "--columns", mm); return 0; },
                     "force_N", "--columns", "expected NAME=HEADER");
  expect_input_error([](const std::string& s) { ColumnMap mm; parse_column_map(s, "--columns", mm); return 0; },
                     "force_N=-", "--columns", "empty header");
}

static auto col(const char* name) {
  return [name](const std::string& text) { return csv_column(parse_csv_table(text, "t.csv"), name); };
}

static void bad_files_name_line_and_column(void** /*state*/) {
  expect_input_error(col("force_N"), "displacement_m,force_N\n0,0\n0.1,abc\n", "line 3, column 'force_N'", "'abc' is not a number");
  expect_input_error(col("force_N"), "displacement_m,force_N\n0,\n", "line 2, column 'force_N'", "empty cell");
  expect_input_error(col("force_N"), "displacement_m,force_N\n0,inf\n", "line 2, column 'force_N'", "not a finite number");
  expect_input_error(col("force_N"), "displacement_m,force_N\n0,1\n0,1,2\n", "line 3", "3 cells, but the header has 2");
  expect_input_error(col("force_N"), "displacement_m,fz\n0,1\n", "column 'force_N'", "missing (the file has: displacement_m, fz)");
  expect_input_error(col("force_N"), "displacement_m,force_N,force_N\n0,1,1\n", "line 1", "appears twice");
  expect_input_error(col("force_N"), "# only a comment\n", "", "no header row");
  expect_input_error(col("force_N"), "displacement_m,force_N\n", "", "no data rows");
  expect_input_error(col("force_N"), "displacement_m,,force_N\n0,1,1\n", "line 1", "has no name");
  // A mapped column that is missing says so.
  const CsvTable t = parse_csv_table("a,b\n1,2\n", "t.csv");
  ColumnMap m;
  parse_column_map("force_N=fz_N", "--columns", m);
  try {
    csv_column(t, "force_N", m);
    fail_msg("missing mapped column accepted");
  } catch (const InputError& e) {
    assert_string_equal(e.field().c_str(), "column 'fz_N'");
    assert_true(std::string(e.what()).find("mapped from --columns force_N=fz_N") != std::string::npos);
  }
  expect_input_error([](const std::string& p) { return read_csv_table(p); }, "/nonexistent/x.csv", "", "cannot read");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(reads_columns),
      cmocka_unit_test(mapping_renames_and_negates),
      cmocka_unit_test(bad_files_name_line_and_column),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
