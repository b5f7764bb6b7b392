// The output manifest of a run: the names of the files the run itself wrote into its output
// directory, one per line in OUT/.manifest, appended as they are written (across resumed
// attempts). The service serves only files named here, so that nothing else placed in a job's
// folder (a hard link to the job store, say) can be downloaded. Hidden itself (leading '.').
#pragma once

#include <cstdio>
#include <filesystem>
#include <set>
#include <string>

namespace sphdrop {

class OutputManifest {
 public:
  static constexpr const char* kFileName = ".manifest";

  /// Appends to out_dir/.manifest (created with out_dir when missing).
  explicit OutputManifest(std::filesystem::path out_dir);
  ~OutputManifest();
  OutputManifest(const OutputManifest&) = delete;
  OutputManifest& operator=(const OutputManifest&) = delete;

  /// Records `name` (relative, '/' separators) once; throws std::runtime_error when the line
  /// cannot be written.
  void add(const std::string& name);

  /// The names recorded in out_dir's manifest; nothing when it has none.
  static std::set<std::string> read(const std::filesystem::path& out_dir);
  static bool exists(const std::filesystem::path& out_dir);

 private:
  std::filesystem::path path_;
  std::FILE* file_ = nullptr;
  std::set<std::string> added_;
};

}  // namespace sphdrop
