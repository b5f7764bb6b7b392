#include "sweep_test_support.h"

namespace sphdrop::test {

Scratch::Scratch(const std::string& name) : path(std::filesystem::path(SPHDROP_SWEEP_TEST_TMP) / name) {
  std::filesystem::remove_all(path);
  std::filesystem::create_directories(path);
}

std::vector<std::vector<std::string>> parse_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> row;
  std::string field;
  bool quoted = false, any = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    any = true;
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') field += '"', ++i;
      else if (c == '"') quoted = false;
      else field += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      row.push_back(field);
      field.clear();
    } else if (c == '\n') {
      row.push_back(field);
      rows.push_back(row);
      row.clear();
      field.clear();
      any = false;
    } else if (c != '\r') {
      field += c;
    }
  }
  if (any) {
    row.push_back(field);
    rows.push_back(row);
  }
  return rows;
}

config::json tiny_run(int steps) {
  return {{"initial", {{"lattice", {6, 6}}}},
          {"time", {{"steps", steps}}},
          {"output", {{"energy_every", 5}, {"snapshot_every", 0}, {"frame_every", 10},
                      {"checkpoint_every", 0}, {"frame", {{"width", 96}, {"height", 96}}}}}};
}

}  // namespace sphdrop::test
