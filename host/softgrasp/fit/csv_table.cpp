#include "softgrasp/fit/csv_table.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "softgrasp/common/error.hpp"

namespace softgrasp {
namespace {

std::string trim(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t' || s[b] == '\r')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r')) --e;
  std::string out = s.substr(b, e - b);
  if (out.size() >= 2 && out.front() == '"' && out.back() == '"') out = out.substr(1, out.size() - 2);
  return out;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::string cur;
  bool quoted = false;
  for (char ch : line) {
    if (ch == '"') quoted = !quoted;
    if (ch == ',' && !quoted) {
      cells.push_back(trim(cur));
      cur.clear();
    } else {
      cur += ch;
    }
  }
  cells.push_back(trim(cur));
  return cells;
}

std::string columns_list(const CsvTable& t) {
  std::string s;
  for (const auto& h : t.header) s += (s.empty() ? "" : ", ") + h;
  return s;
}

}  // namespace

std::optional<size_t> CsvTable::find(const std::string& column) const {
  for (size_t i = 0; i < header.size(); ++i)
    if (header[i] == column) return i;
  return std::nullopt;
}

CsvTable parse_csv_table(const std::string& text, const std::string& name) {
  CsvTable t;
  t.name = name;
  std::istringstream in(text);
  std::string raw;
  int lineno = 0;
  bool have_header = false;
  while (std::getline(in, raw)) {
    ++lineno;
    const std::string line = trim(raw);
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells = split(line);
    if (!have_header) {
      for (size_t i = 0; i < cells.size(); ++i) {
        if (cells[i].empty())
          throw InputError("line " + std::to_string(lineno), "header column " + std::to_string(i + 1) + " has no name");
        for (size_t j = 0; j < i; ++j)
          if (cells[j] == cells[i])
            throw InputError("line " + std::to_string(lineno), "column '" + cells[i] + "' appears twice in the header");
      }
      t.header = std::move(cells);
      have_header = true;
      continue;
    }
    if (cells.size() != t.header.size()) {
      std::ostringstream m;
      m << cells.size() << " cells, but the header has " << t.header.size() << " (" << columns_list(t) << ")";
      throw InputError("line " + std::to_string(lineno), m.str());
    }
    t.rows.push_back(std::move(cells));
    t.line.push_back(lineno);
  }
  if (!have_header) throw InputError("", "no header row (expected column names such as displacement_m,force_N)");
  if (t.rows.empty()) throw InputError("", "no data rows after the header");
  return t;
}

CsvTable read_csv_table(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError("", "cannot read '" + path + "'");
  std::ostringstream ss;
  ss << f.rdbuf();
  return parse_csv_table(ss.str(), path);
}

void parse_column_map(const std::string& spec, const std::string& option, ColumnMap& map) {
  std::istringstream in(spec);
  std::string item;
  while (std::getline(in, item, ',')) {
    item = trim(item);
    if (item.empty()) continue;
    const size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size())
      throw InputError(option, "'" + item + "': expected NAME=HEADER (e.g. force_N=fz_N, or force_N=-fz_N to negate)");
    ColumnSource src;
    src.header = trim(item.substr(eq + 1));
    if (!src.header.empty() && src.header[0] == '-') {
      src.negate = true;
      src.header = trim(src.header.substr(1));
    }
    if (src.header.empty()) throw InputError(option, "'" + item + "': empty header name");
    map[trim(item.substr(0, eq))] = src;
  }
}

bool csv_has_column(const CsvTable& t, const std::string& logical, const ColumnMap& map) {
  const auto it = map.find(logical);
  return t.find(it == map.end() ? logical : it->second.header).has_value();
}

std::string csv_row_label(const CsvTable& t, size_t row) {
  return row < t.line.size() ? "line " + std::to_string(t.line[row]) : "row " + std::to_string(row + 1);
}

Eigen::VectorXd csv_column(const CsvTable& t, const std::string& logical, const ColumnMap& map) {
  const auto it = map.find(logical);
  const ColumnSource src = it == map.end() ? ColumnSource{logical, false} : it->second;
  const std::optional<size_t> idx = t.find(src.header);
  if (!idx) {
    std::string msg = "missing (the file has: " + columns_list(t) + ")";
    msg += it == map.end() ? "; name it in the header or map it with --columns " + logical + "=HEADER"
                           : "; mapped from --columns " + logical + "=" + src.header;
    throw InputError("column '" + src.header + "'", msg);
  }
  Eigen::VectorXd v(static_cast<Eigen::Index>(t.rows.size()));
  for (size_t r = 0; r < t.rows.size(); ++r) {
    const std::string& cell = t.rows[r][*idx];
    const std::string where = csv_row_label(t, r) + ", column '" + src.header + "'";
    if (cell.empty()) throw InputError(where, "empty cell (every row needs a number)");
    errno = 0;
    char* end = nullptr;
    const double x = std::strtod(cell.c_str(), &end);
    if (end == cell.c_str() || *end != '\0') throw InputError(where, "'" + cell + "' is not a number");
    if (!std::isfinite(x) || errno == ERANGE) throw InputError(where, "'" + cell + "' is not a finite number");
    v[static_cast<Eigen::Index>(r)] = src.negate ? -x : x;
  }
  return v;
}

}  // namespace softgrasp
