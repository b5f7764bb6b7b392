// energy.png and shape.png from energy.csv.
#include "render/run_plots.h"

#include "render/line_plot.h"
#include "render/png_io.h"
#include "support.h"

#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>

using namespace sphdrop::render;

namespace {
/// Whether `c` is `colour` blended over white with a weight of at least 0.4 (a line pixel).
bool line_pixel(Rgb c, Rgb colour) {
  const int channels[3][2] = {{c.r, colour.r}, {c.g, colour.g}, {c.b, colour.b}};
  int strongest = 0;
  for (int i = 1; i < 3; ++i)
    if (255 - channels[i][1] > 255 - channels[strongest][1]) strongest = i;
  const double a = (255.0 - channels[strongest][0]) / (255.0 - channels[strongest][1]);
  if (a < 0.4 || a > 1.05) return false;
  for (const auto& ch : channels)
    if (std::abs(ch[0] - (255.0 - a * (255.0 - ch[1]))) > 12) return false;
  return true;
}

/// Mean row of the pixels of a line in `colour` in the left and right thirds.
std::pair<double, double> mean_rows(const Image& image, Rgb colour) {
  double sum[2] = {0, 0};
  int count[2] = {0, 0};
  for (int y = 0; y < image.height(); ++y)
    for (int x = 0; x < image.width(); ++x) {
      if (!line_pixel(image.at(x, y), colour)) continue;
      const int side = x < image.width() / 3 ? 0 : x > 2 * image.width() / 3 ? 1 : -1;
      if (side >= 0) sum[side] += y, ++count[side];
    }
  return {count[0] ? sum[0] / count[0] : -1, count[1] ? sum[1] / count[1] : -1};
}
}  // namespace

TEST_CASE("shape.png draws a/b rising where it rises", "[plots]") {
  std::istringstream in("time,aspect_ratio\n0,1.0\n5,1.5\n10,2.0\n");
  const EnergyTable table = EnergyTable::parse(in, "test");
  Font font;
  const Image image = shape_plot(table, font, {600, 300});
  const auto [left, right] = mean_rows(image, series_colour(0));
  REQUIRE(left > 0);
  REQUIRE(right > 0);
  CHECK(right < left - 50);  // higher a/b is higher up (smaller row)
}

TEST_CASE("energy.png has four curves, kinetic in its own log panel below", "[plots]") {
  std::ostringstream csv;
  csv << "step,time,e_kinetic,e_thermal,e_cohesive,e_total\n";
  for (int i = 0; i <= 50; ++i)
    csv << i << "," << i * 0.1 << "," << std::pow(10.0, -3 + 0.06 * i) << "," << 300 << "," << -900
        << "," << -600 << "\n";
  std::istringstream in(csv.str());
  const EnergyTable table = EnergyTable::parse(in, "test");
  Font font;
  const Image image = energy_plot(table, font, {800, 700});
  for (int k : {0, 1}) {  // cohesive, thermal (total is black like the axes)
    INFO("series " << k);
    const auto [left, right] = mean_rows(image, series_colour(k));
    CHECK(left > 0);
    CHECK(left < 700 * 0.6);  // upper panel
  }
  // thermal (300) far above cohesive (-900)
  CHECK(mean_rows(image, series_colour(1)).first < mean_rows(image, series_colour(0)).first - 100);
  // kinetic grows exponentially: a straight rising line in the lower (log) panel
  const auto [kl, kr] = mean_rows(image, series_colour(2));
  CHECK(kl > 700 * 0.6);
  CHECK(kr < kl - 50);
}

TEST_CASE("plots name a missing column", "[plots]") {
  std::istringstream in("time,e_total\n0,1\n");
  const EnergyTable table = EnergyTable::parse(in, "short.csv");
  Font font;
  CHECK_THROWS_WITH(energy_plot(table, font), Catch::Contains("short.csv: no column 'e_"));
  CHECK_THROWS_WITH(shape_plot(table, font), Catch::Contains("aspect_ratio"));
}

TEST_CASE("write_run_plots writes both files with metadata", "[plots]") {
  const auto dir = sphdrop::test::scratch_dir("run_plots");
  sphdrop::test::write_synthetic_run(dir, sphdrop::config::json::object(), 1, 100.0);
  Font font;
  write_run_plots(dir, font);
  const auto energy = read_png(dir / "energy.png");
  CHECK(energy.text.at("Software").rfind("sphdrop", 0) == 0);
  CHECK(read_png(dir / "shape.png").image.height() == 500);
}

TEST_CASE("the deviation panel shows (E - E0)/KE_max on its own scale", "[plots]") {
  // Total energy -600 drifting by +0.02 over the run; kinetic up to 2: deviation 0 .. 0.01.
  std::ostringstream csv;
  csv << "step,time,e_kinetic,e_thermal,e_cohesive,e_total\n";
  for (int i = 0; i <= 100; ++i)
    csv << i << "," << i << "," << 2.0 * std::exp(-0.05 * i) + 1e-3 << ",300,-900," << -600 + 2e-4 * i << "\n";
  std::istringstream in(csv.str());
  const EnergyTable table = EnergyTable::parse(in, "test");
  const auto deviation = energy_deviation(table);
  REQUIRE(deviation.size() == 101);
  CHECK(deviation[0] == Approx(0.0).margin(1e-12));
  CHECK(deviation[100] == Approx(0.02 / 2.001).epsilon(1e-6));
  // Drawn: the black deviation line rises from the left to the right of the middle panel, while
  // the total energy (also black) is flat in the top panel.
  Font font;
  const Image image = energy_plot(table, font, {800, 900});
  const auto [left, right] = mean_rows(image, series_colour(3));
  CHECK(right < left);
  // Without kinetic energy the deviation is undefined, not infinite.
  std::istringstream still("time,e_kinetic,e_thermal,e_cohesive,e_total\n0,0,1,1,2\n1,0,1,1,2\n");
  for (double d : energy_deviation(EnergyTable::parse(still, "still"))) CHECK(std::isnan(d));
}
