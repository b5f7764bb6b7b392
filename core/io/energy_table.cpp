#include "core/io/energy_table.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <stdexcept>

namespace sphdrop::io {
namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    std::string cell = line.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const auto first = cell.find_first_not_of(" \t\r");
    const auto last = cell.find_last_not_of(" \t\r");
    cells.push_back(first == std::string::npos ? "" : cell.substr(first, last - first + 1));
    if (comma == std::string::npos) return cells;
    start = comma + 1;
  }
}

bool parse_number(const std::string& cell, double& value) {
  if (cell.empty() || cell == "nan" || cell == "NaN") {
    value = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  char* end = nullptr;
  errno = 0;
  value = std::strtod(cell.c_str(), &end);
  return end && *end == '\0' && end != cell.c_str();
}

}  // namespace

EnergyTable EnergyTable::read(const std::filesystem::path& csv) {
  std::ifstream in(csv, std::ios::binary);
  if (!in) throw std::runtime_error(csv.string() + ": cannot open (no energy log in this run?)");
  return parse(in, csv.string());
}

EnergyTable EnergyTable::parse(std::istream& in, const std::string& source) {
  EnergyTable table;
  table.source_ = source;
  std::string line;
  if (!std::getline(in, line) || split(line).size() < 2)
    throw std::runtime_error(source + ": no header line");
  table.names_ = split(line);
  table.columns_.resize(table.names_.size());
  long number = 1;
  while (std::getline(in, line)) {
    ++number;
    const bool complete = !in.eof();  // getline stopped at a newline
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const auto cells = split(line);
    std::vector<double> values(cells.size());
    bool ok = cells.size() == table.names_.size();
    // An unterminated last line with an empty cell is a row still being written.
    if (!complete && std::find(cells.begin(), cells.end(), std::string()) != cells.end()) break;
    for (size_t i = 0; ok && i < cells.size(); ++i) ok = parse_number(cells[i], values[i]);
    if (!ok) {
      if (!complete) break;  // a row being written right now
      throw std::runtime_error(source + ":" + std::to_string(number) + ": expected " +
                               std::to_string(table.names_.size()) + " numbers");
    }
    for (size_t i = 0; i < values.size(); ++i) table.columns_[i].push_back(values[i]);
  }
  return table;
}

bool EnergyTable::has(const std::string& name) const {
  return std::find(names_.begin(), names_.end(), name) != names_.end();
}

const std::vector<double>& EnergyTable::column(const std::string& name) const {
  const auto it = std::find(names_.begin(), names_.end(), name);
  if (it == names_.end()) throw std::runtime_error(source_ + ": no column '" + name + "'");
  return columns_[static_cast<size_t>(it - names_.begin())];
}

}  // namespace sphdrop::io
