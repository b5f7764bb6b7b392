// Atomic file writes (core/io/atomic_file.h): whole or not at all, also when streamed.
#include "core/io/atomic_file.h"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

using namespace sphdrop;
namespace fs = std::filesystem;

namespace {

std::string contents(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

fs::path fresh_dir() {
  const fs::path dir = fs::temp_directory_path() / "sphdrop-test-atomic-file";
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

}  // namespace

TEST_CASE("a streamed write gives the same bytes as a whole one and leaves no temporary",
          "[io]") {
  const fs::path dir = fresh_dir();
  std::string text;
  for (int i = 0; i < 200000; ++i) text += std::to_string(i) + (i % 7 ? ' ' : '\n');
  io::write_file_atomically(dir / "whole.txt", text);
  io::write_file_atomically(dir / "streamed.txt", [&](std::ostream& os) {
    for (char c : text.substr(0, 1000)) os << c;  // single characters (overflow)
    os << text.substr(1000);                      // and a block (xsputn)
  });
  CHECK(contents(dir / "whole.txt") == text);
  CHECK(contents(dir / "streamed.txt") == text);
  CHECK_FALSE(fs::exists(dir / "streamed.txt.tmp"));
  fs::remove_all(dir);
}

TEST_CASE("a streamed write that fails leaves the old file and no temporary", "[io]") {
  const fs::path dir = fresh_dir();
  io::write_file_atomically(dir / "f.txt", std::string("old"));
  CHECK_THROWS_WITH(io::write_file_atomically(dir / "f.txt",
                                              [](std::ostream& os) {
                                                os << "half of the new";
                                                throw std::runtime_error("writer gave up");
                                              }),
                    "writer gave up");
  CHECK(contents(dir / "f.txt") == "old");
  CHECK_FALSE(fs::exists(dir / "f.txt.tmp"));
  CHECK_THROWS_WITH(
      io::write_file_atomically(dir / "missing" / "f.txt", [](std::ostream& os) { os << "x"; }),
      Catch::Contains("missing/f.txt") && Catch::Contains("cannot write"));
  fs::remove_all(dir);
}
