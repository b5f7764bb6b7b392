#include "core/run/output_manifest.h"

#include <cstdio>
#include <fstream>
#include <stdexcept>

namespace sphdrop {

namespace fs = std::filesystem;

OutputManifest::OutputManifest(fs::path out_dir) : path_(out_dir / kFileName) {
  fs::create_directories(out_dir);
  file_ = std::fopen(path_.c_str(), "a");
  if (!file_) throw std::runtime_error(std::string(kFileName) + ": cannot be opened");
}

OutputManifest::~OutputManifest() {
  if (file_) std::fclose(file_);
}

void OutputManifest::add(const std::string& name) {
  if (name.empty() || name.find('\n') != std::string::npos) return;
  if (!added_.insert(name).second) return;
  const std::string line = name + "\n";
  if (std::fputs(line.c_str(), file_) < 0 || std::fflush(file_) != 0) {
    added_.erase(name);
    throw std::runtime_error(std::string(kFileName) + ": write failed");
  }
}

std::set<std::string> OutputManifest::read(const fs::path& out_dir) {
  std::set<std::string> names;
  std::ifstream in(out_dir / kFileName);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) names.insert(line);
  return names;
}

bool OutputManifest::exists(const fs::path& out_dir) {
  std::error_code ec;
  return fs::is_regular_file(fs::symlink_status(out_dir / kFileName, ec));
}

}  // namespace sphdrop
