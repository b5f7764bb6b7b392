// energy.csv (written by energy_log.h) read by column name (the header line), not by position,
// so that columns the run driver adds later break no reader. The one reader of the file: the
// analysis, the plots and the tests use it.
#pragma once

#include <filesystem>
#include <istream>
#include <string>
#include <vector>

namespace sphdrop::io {

class EnergyTable {
 public:
  /// Throws std::runtime_error naming the file (and line) when it is missing or malformed.
  /// An unterminated last line (a run still writing) is ignored.
  static EnergyTable read(const std::filesystem::path& csv);
  static EnergyTable parse(std::istream& in, const std::string& source);

  bool has(const std::string& name) const;
  /// Throws std::runtime_error naming the source and the column when absent.
  const std::vector<double>& column(const std::string& name) const;
  size_t rows() const { return columns_.empty() ? 0 : columns_.front().size(); }
  const std::vector<std::string>& names() const { return names_; }
  const std::string& source() const { return source_; }

 private:
  std::string source_;
  std::vector<std::string> names_;
  std::vector<std::vector<double>> columns_;
};

}  // namespace sphdrop::io
