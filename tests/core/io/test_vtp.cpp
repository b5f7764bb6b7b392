// The VTP writer's numbers: every value as printf's "%.17g" (integers as "%lld") writes it, six
// (connectivity and offsets twelve) to a line, through the writer's buffer and past its flushes.
#include "core/io/vtp.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

using namespace sphdrop;

namespace {

/// The text between the opening tag of the array named `name` and its "</DataArray>".
std::string array_text(const std::string& document, const std::string& name) {
  const std::size_t tag = document.find("Name=\"" + name + "\"");
  REQUIRE(tag != std::string::npos);
  const std::size_t begin = document.find('>', tag) + 1;
  const std::size_t end = document.find("</DataArray>", begin);
  return document.substr(begin, end - begin);
}

/// The text printf would give: "\n", then the values, each followed by a space or, after every
/// per_line-th, a newline, then a newline.
std::string printf_text(const std::vector<double>& values, bool integer, std::size_t per_line) {
  std::string text = "\n";
  char buffer[64];
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (integer)
      std::snprintf(buffer, sizeof buffer, "%lld", static_cast<long long>(values[i]));
    else
      std::snprintf(buffer, sizeof buffer, "%.17g", values[i]);
    text += buffer;
    text += (i + 1) % per_line == 0 ? '\n' : ' ';
  }
  return text + "\n";
}

}  // namespace

TEST_CASE("VTP values are written as printf's %.17g and %lld would", "[io][vtp]") {
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<double> awkward = {
      0.0, -0.0, 0.1, -1.5, std::acos(-1.0), 1e-320, 4.9e-324, 1e300, -1.7976931348623157e308,
      123456789012345678.0, 1.0 / 3.0, 2.5e-5, 1e16, inf, -inf, std::nan(""), -std::nan("")};
  // enough points that the text passes the writer's 64 KiB buffer several times
  const std::size_t n = 6000;
  io::Snapshot s;
  s.step = 7;
  s.time = 0.035;
  s.points.resize(3 * n);
  for (std::size_t i = 0; i < s.points.size(); ++i)
    s.points[i] = i < awkward.size() ? awkward[i] : std::sin(0.37 * static_cast<double>(i)) * 1e3;
  io::PointArray T{"temperature", 1, {}, false};
  io::PointArray id{"id", 1, {}, true};
  for (std::size_t i = 0; i < n; ++i) {
    T.values.push_back(std::exp(-0.01 * static_cast<double>(i)));
    id.values.push_back(static_cast<double>(1000000007LL + static_cast<long long>(i) * 977));
  }
  s.arrays = {T, id};
  std::ostringstream os;
  io::write_vtp_text(os, s);
  const std::string document = os.str();

  CHECK(array_text(document, "Points") == printf_text(s.points, false, 6));
  CHECK(array_text(document, "temperature") == printf_text(T.values, false, 6));
  CHECK(array_text(document, "id") == printf_text(id.values, true, 6));
  std::vector<double> connectivity, offsets;
  for (std::size_t i = 0; i < n; ++i) {
    connectivity.push_back(static_cast<double>(i));
    offsets.push_back(static_cast<double>(i + 1));
  }
  CHECK(array_text(document, "connectivity") == printf_text(connectivity, true, 12));
  CHECK(array_text(document, "offsets") == printf_text(offsets, true, 12));
}

TEST_CASE("an empty snapshot's arrays are one newline each", "[io][vtp]") {
  io::Snapshot s;
  s.arrays = {io::PointArray{"temperature", 1, {}, false}};
  std::ostringstream os;
  io::write_vtp_text(os, s);
  CHECK(array_text(os.str(), "temperature") == "\n\n");
  CHECK(array_text(os.str(), "connectivity") == "\n\n");
}
