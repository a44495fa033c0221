#include "knobfusion/io/text_table.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "knobfusion/core/error.hpp"

namespace kf {

std::vector<TextRow> read_text_table(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open file");
  std::vector<TextRow> rows;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();  // files written on Windows
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    TextRow row;
    row.line = line_no;
    std::istringstream fields(line);
    for (std::string f; fields >> f;) row.fields.push_back(std::move(f));
    rows.push_back(std::move(row));
  }
  if (in.bad()) throw InputError(path, line_no, "read error");
  return rows;
}

double parse_finite_double(const std::string& path, const TextRow& row, std::size_t index,
                           const char* what) {
  if (index >= row.fields.size())
    throw InputError(path, row.line, fmt::format("missing field {} ({})", index + 1, what));
  const std::string& text = row.fields[index];
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0')
    throw InputError(path, row.line,
                     fmt::format("field {} ({}) is not a number: '{}'", index + 1, what, text));
  if (!std::isfinite(v) || errno == ERANGE)
    throw InputError(path, row.line,
                     fmt::format("field {} ({}) is not finite: '{}'", index + 1, what, text));
  return v;
}

void require_fields(const std::string& path, const TextRow& row, std::size_t count,
                    const char* layout) {
  if (row.fields.size() < count)
    throw InputError(
        path, row.line,
        fmt::format("expected {} fields ({}), found {}", count, layout, row.fields.size()));
}

}  // namespace kf
