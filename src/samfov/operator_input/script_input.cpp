#include "samfov/operator_input/script_input.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <utility>

#include "samfov/core/error.hpp"
#include "samfov/core/input_file.hpp"

namespace samfov::teleop {
namespace {

// What a column of the script holds.
enum class Kind { kTime, kStick, kTrigger, kButton };

struct Column {
  std::string name;  // as written in the header
  Kind kind = Kind::kTime;
  int index = 0;  // Axis or Button
};

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> splitCells(const std::string& line) {
  std::vector<std::string> cells;
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = line.find(',', begin);
    cells.push_back(trim(line.substr(begin, comma - begin)));
    if (comma == std::string::npos) return cells;
    begin = comma + 1;
  }
}

// A cell quoted in a message: short, printable, so that a binary file gives a readable line.
std::string quoted(const std::string& cell) {
  constexpr std::size_t kMax = 40;
  std::string out = "'";
  for (std::size_t i = 0; i < cell.size() && i < kMax; ++i) {
    const unsigned char c = static_cast<unsigned char>(cell[i]);
    out += (c >= 0x20 && c < 0x7f) ? static_cast<char>(c) : '?';
  }
  if (cell.size() > kMax) out += "...";
  return out + "'";
}

// A finite decimal number (locale-independent, one optional leading '+'); nullopt otherwise.
std::optional<double> parseNumber(const std::string& cell) {
  const char* begin = cell.data();
  const char* end = cell.data() + cell.size();
  if (begin != end && *begin == '+') {
    ++begin;
    if (begin != end && *begin == '-') return std::nullopt;  // "+-1"
  }
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr != end || !std::isfinite(value)) return std::nullopt;
  return value;
}

// Reads one line (without its '\n') of at most kMaxScriptLineBytes; false at the end of input.
bool readLine(std::istream& in, std::string& line, bool& too_long) {
  line.clear();
  too_long = false;
  std::streambuf* buf = in.rdbuf();
  int c = buf->sbumpc();
  if (c == std::char_traits<char>::eof()) return false;
  while (c != std::char_traits<char>::eof() && c != '\n') {
    if (line.size() == kMaxScriptLineBytes) {
      too_long = true;
      return true;
    }
    line.push_back(static_cast<char>(c));
    c = buf->sbumpc();
  }
  return true;
}

class Parser {
 public:
  explicit Parser(std::string file) : file_(std::move(file)) {}

  std::vector<ScriptRow> parse(std::istream& in) {
    std::string line;
    bool too_long = false;
    while (readLine(in, line, too_long)) {
      ++line_number_;
      if (too_long) {
        fail(kMaxScriptLineBytes,
             "a line of at most " + std::to_string(kMaxScriptLineBytes) + " bytes",
             "a longer line");
      }
      if (line_number_ == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // BOM
      const std::string content = trim(line);
      if (content.empty() || content[0] == '#') continue;
      if (columns_.empty()) {
        header(splitCells(line));
      } else {
        row(splitCells(line));
      }
    }
    if (columns_.empty()) {
      throw Error(file_, "expected a header line (t [s],<axis and button names>), got none");
    }
    if (rows_.empty()) throw Error(file_, "expected at least one row after the header, got none");
    return std::move(rows_);
  }

 private:
  [[noreturn]] void fail(std::size_t col, const std::string& expected,
                         const std::string& got) const {
    std::string where = "column " + std::to_string(col + 1);
    if (col < columns_.size()) where += " '" + columns_[col].name + "'";
    throw Error(file_ + ":" + std::to_string(line_number_),
                where + ": expected " + expected + ", got " + got);
  }

  void header(const std::vector<std::string>& cells) {
    for (std::size_t col = 0; col < cells.size(); ++col) {
      const std::string& name = cells[col];
      if (col == 0) {
        if (name != "t [s]" && name != "t") {
          fail(col, "the time column 't [s]' (or 't') first", quoted(name));
        }
        columns_.push_back({name, Kind::kTime, 0});
        continue;
      }
      std::optional<Column> column;
      for (int a = 0; a < kAxisCount; ++a) {
        if (name == kAxisNames[a]) {
          const bool trigger = a == kTriggerLeft || a == kTriggerRight;
          column = Column{name, trigger ? Kind::kTrigger : Kind::kStick, a};
        }
      }
      for (int b = 0; b < kButtonCount; ++b) {
        if (name == kButtonNames[b]) column = Column{name, Kind::kButton, b};
      }
      if (!column) {
        fail(col,
             "an axis (left_x, left_y, right_x, right_y, trigger_left, trigger_right) or "
             "a button (deadman, take_yaw, autonomy, cycle_frame)",
             quoted(name));
      }
      for (const Column& other : columns_) {
        if (other.name == name) fail(col, "each column once", "a second " + quoted(name));
      }
      columns_.push_back(*column);
    }
  }

  void row(const std::vector<std::string>& cells) {
    if (cells.size() != columns_.size()) {
      fail(std::min(cells.size(), columns_.size()),
           std::to_string(columns_.size()) + " cells as in the header",
           std::to_string(cells.size()));
    }
    if (rows_.size() == kMaxScriptRows) {
      fail(0, "at most " + std::to_string(kMaxScriptRows) + " rows", "more");
    }
    ScriptRow out;
    for (std::size_t col = 0; col < cells.size(); ++col) {
      const Column& column = columns_[col];
      const std::optional<double> value = parseNumber(cells[col]);
      switch (column.kind) {
        case Kind::kTime:
          if (!value || *value < 0.0) fail(col, "a finite time >= 0", quoted(cells[col]));
          if (!rows_.empty() && !(*value > rows_.back().t_s)) {
            char previous[32];
            std::snprintf(previous, sizeof(previous), "%.17g", rows_.back().t_s);
            fail(col,
                 std::string("a time after the previous row's ") + previous +
                     " (times strictly increase)",
                 quoted(cells[col]));
          }
          out.t_s = *value;
          break;
        case Kind::kStick:
          if (!value || *value < -1.0 || *value > 1.0) {
            fail(col, "a stick value in [-1, 1]", quoted(cells[col]));
          }
          out.input.axes[column.index] = *value;
          break;
        case Kind::kTrigger:
          if (!value || *value < 0.0 || *value > 1.0) {
            fail(col, "a trigger value in [0, 1]", quoted(cells[col]));
          }
          out.input.axes[column.index] = *value;
          break;
        case Kind::kButton:
          if (cells[col] != "0" && cells[col] != "1") {
            fail(col, "a button state 0 or 1", quoted(cells[col]));
          }
          out.input.buttons[column.index] = cells[col] == "1";
          break;
      }
    }
    rows_.push_back(out);
  }

  std::string file_;
  std::size_t line_number_ = 0;
  std::vector<Column> columns_;
  std::vector<ScriptRow> rows_;
};

}  // namespace

ScriptInput::ScriptInput(std::string name, std::vector<ScriptRow> rows, double end_hold_s)
    : name_(std::move(name)), rows_(std::move(rows)), end_hold_s_(end_hold_s) {
  if (rows_.empty()) throw Error(name_, "an input script needs at least one row");
  for (std::size_t i = 0; i < rows_.size(); ++i) {
    const double t = rows_[i].t_s;
    if (!std::isfinite(t) || t < 0.0 || (i > 0 && !(t > rows_[i - 1].t_s))) {
      throw Error(name_, "row " + std::to_string(i + 1) +
                             ": expected a finite time >= 0 after the previous row's");
    }
  }
  if (!std::isfinite(end_hold_s_) || end_hold_s_ < 0.0) {
    throw Error(name_, "end_hold_s: expected a finite time >= 0");
  }
}

InputReading ScriptInput::read(double t_s) {
  InputReading reading;
  if (std::isnan(t_s)) return reading;
  // The first row later than t; the one before it is in force.
  const auto later = std::upper_bound(rows_.begin(), rows_.end(), t_s,
                                      [](double t, const ScriptRow& r) { return t < r.t_s; });
  if (later == rows_.begin()) return reading;  // before the first row
  const ScriptRow& row = *(later - 1);
  reading.last_event_s = row.t_s;
  if (t_s > endTime()) return reading;  // the script has ended: the device is gone
  reading.input = row.input;
  reading.connected = true;
  return reading;
}

std::string ScriptInput::describe() const { return "script " + name_; }

ScriptInput loadInputScript(const std::string& path, double end_hold_s) {
  requireReadableFile(path, "input script");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path, "cannot open input script");
  return ScriptInput(path, Parser(path).parse(in), end_hold_s);
}

}  // namespace samfov::teleop
