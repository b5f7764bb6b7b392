#include "core/io/energy_log.h"

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace sphdrop::io {

EnergyLog::EnergyLog(const std::filesystem::path& path, long resume_after_step) : path_(path) {
  std::string kept;
  if (resume_after_step >= 0) {
    std::ifstream in(path);
    std::string line;
    bool header = true;
    while (std::getline(in, line)) {
      if (header) {
        header = false;
        continue;
      }
      if (line.empty()) continue;
      const long step = std::stol(line.substr(0, line.find(',')));
      if (step > resume_after_step) break;
      kept += line + "\n";
    }
  }
  file_ = std::fopen(path.c_str(), "w");
  if (!file_) throw std::runtime_error(path.string() + ": cannot write energy log");
  std::string header;
  for (const auto& c : diagnostic_columns()) header += c + ",";
  header += "wall_s\n";
  std::fputs(header.c_str(), file_);
  std::fputs(kept.c_str(), file_);
  std::fflush(file_);
}

EnergyLog::~EnergyLog() {
  if (file_) std::fclose(file_);
}

void EnergyLog::write(const Diagnostics& d, double wall_seconds) {
  const auto values = diagnostic_values(d);
  std::fprintf(file_, "%ld", d.step);
  for (std::size_t i = 1; i < values.size(); ++i) std::fprintf(file_, ",%.10e", values[i]);
  std::fprintf(file_, ",%.3f\n", wall_seconds);
  if (std::fflush(file_) != 0)
    throw std::runtime_error(path_.string() + ": writing the energy log failed (disk full?)");
}

}  // namespace sphdrop::io
