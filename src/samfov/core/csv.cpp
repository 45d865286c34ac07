#include "samfov/core/csv.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "samfov/core/error.hpp"
#include "samfov/core/input_file.hpp"

namespace samfov::csv {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) cells.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

}  // namespace

std::size_t Table::column(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return i;
  }
  throw Error(file, "missing column '" + name + "'");
}

double Table::number(std::size_t row, std::size_t col) const {
  const std::string& cell = rows.at(row).at(col);
  char* end = nullptr;
  const double value = std::strtod(cell.c_str(), &end);
  if (cell.empty() || end != cell.c_str() + cell.size() || !std::isfinite(value)) {
    throw Error(file + ":" + std::to_string(line_numbers.at(row)),
                "column '" + header.at(col) + "': expected a finite number, got '" + cell + "'");
  }
  return value;
}

Table readFile(const std::string& file) {
  requireReadableFile(file, "CSV file");
  std::ifstream in(file);
  if (!in) throw Error(file, "cannot open file");
  Table table;
  table.file = file;
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (trim(line).empty()) continue;
    std::vector<std::string> cells = split(line);
    if (table.header.empty()) {
      if (!cells.empty() && !cells[0].empty() && cells[0][0] == '#') {
        cells[0] = trim(cells[0].substr(1));
      }
      table.header = cells;
      continue;
    }
    if (cells.size() != table.header.size()) {
      throw Error(file + ":" + std::to_string(line_number),
                  "expected " + std::to_string(table.header.size()) + " cells, got " +
                      std::to_string(cells.size()));
    }
    table.rows.push_back(std::move(cells));
    table.line_numbers.push_back(line_number);
  }
  if (table.header.empty()) throw Error(file, "empty file: expected a header line");
  return table;
}

void writeRow(std::ostream& out, const std::vector<double>& values) {
  char buffer[32];
  for (std::size_t i = 0; i < values.size(); ++i) {
    std::snprintf(buffer, sizeof(buffer), "%.17g", values[i]);
    if (i) out << ',';
    out << buffer;
  }
  out << '\n';
}

}  // namespace samfov::csv
