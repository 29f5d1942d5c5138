#pragma once
// A small CSV reader for measurement files (`softgrasp fit`): one header row of column names
// with their units (`displacement_m,force_N`), then rows of numbers. Lines starting with '#'
// and blank lines are skipped (log2csv and instruments write comments). Cells are converted
// only when a column is asked for, so a file may carry extra non-numeric columns. Every
// failure is an InputError whose field names the line and the column ("line 12, column
// 'force_N'"), so the CLI prints where to look.
//
// A ColumnMap lets files with other header names (e.g. `softgrasp log2csv` wrenches, `fz_N`)
// be read without editing: `force_N=fz_N`, and `force_N=-fz_N` for a sensor whose axis points
// the other way (the values are negated).

#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace softgrasp {

struct CsvTable {
  std::string name;                             ///< file name, for messages
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;   ///< cells, trimmed
  std::vector<int> line;                        ///< 1-based file line of each row
  std::optional<size_t> find(const std::string& column) const;
};

/// Parses text; throws InputError on a missing header, a duplicate column or a row whose cell
/// count differs from the header's.
CsvTable parse_csv_table(const std::string& text, const std::string& name);
/// Reads a file (InputError when it cannot be read).
CsvTable read_csv_table(const std::string& path);

/// Logical column name -> header name in the file, with an optional sign flip.
struct ColumnSource {
  std::string header;
  bool negate = false;
};
using ColumnMap = std::map<std::string, ColumnSource>;

/// Parses "a=b,c=-d" (repeatable: entries accumulate into `map`). Throws InputError naming
/// `option` on a malformed entry.
void parse_column_map(const std::string& spec, const std::string& option, ColumnMap& map);

/// The logical column as numbers (mapped through `map`). Throws InputError naming the column
/// (missing: lists the file's columns and suggests --columns) or the line and column (empty,
/// not a number, not finite).
Eigen::VectorXd csv_column(const CsvTable& t, const std::string& logical, const ColumnMap& map = {});
/// Whether the logical column is present (after mapping).
bool csv_has_column(const CsvTable& t, const std::string& logical, const ColumnMap& map = {});

/// "line L" of row i (for messages of the fits that find a bad row).
std::string csv_row_label(const CsvTable& t, size_t row);

}  // namespace softgrasp
