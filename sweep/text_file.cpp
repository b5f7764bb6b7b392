#include "sweep/text_file.h"

#include <fstream>
#include <stdexcept>

namespace sphdrop::sweep {

void write_text_atomic(const std::filesystem::path& file, const std::string& text) {
  const std::filesystem::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    if (!out.flush()) throw std::runtime_error(file.filename().string() + ": cannot be written");
  }
  std::filesystem::rename(tmp, file);
}

}  // namespace sphdrop::sweep
