#pragma once
/// @file
/// Minimal CSV reading and writing with error messages that name the file, line and column.

#include <ostream>
#include <string>
#include <vector>

namespace samfov::csv {

struct Table {
  std::string file;
  std::vector<std::string> header;             // column names, '#' stripped from the first
  std::vector<std::vector<std::string>> rows;  // every row has header.size() cells
  std::vector<int> line_numbers;               // 1-based source line of each row

  /// Index of a column; throws samfov::Error naming the file and the column if absent.
  std::size_t column(const std::string& name) const;
  /// Cell as a finite number; throws naming file, line and column otherwise.
  double number(std::size_t row, std::size_t col) const;
};

/// Reads a CSV file with a header line. Blank lines are skipped; a row with the wrong number of
/// cells throws. Cells are trimmed of spaces.
Table readFile(const std::string& file);

/// Writes one row, comma-separated, with full double precision.
void writeRow(std::ostream& out, const std::vector<double>& values);

}  // namespace samfov::csv
