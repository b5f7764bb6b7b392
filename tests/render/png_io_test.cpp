// PNG writing and reading: pixels and tEXt metadata survive a round trip; bad files are named.
#include "render/png_io.h"

#include "support.h"

#include <catch2/catch.hpp>

#include <fstream>

using namespace sphdrop::render;

TEST_CASE("PNG round trip keeps pixels and text chunks", "[png]") {
  Image image(37, 23, {10, 20, 30});
  for (int x = 0; x < 37; ++x) image.set(x, x % 23, {static_cast<std::uint8_t>(x * 7), 200, 5});
  const auto dir = sphdrop::test::scratch_dir("png_round_trip");
  write_png(dir / "a.png", image, {{"Time", "62.5"}, {"Step", "12500"}, {"Software", "sphdrop x"}});
  CHECK_FALSE(std::filesystem::exists(dir / "a.png.tmp"));
  const PngFile back = read_png(dir / "a.png");
  CHECK(back.image.width() == 37);
  CHECK(back.image.height() == 23);
  CHECK(back.image.bytes() == image.bytes());
  CHECK(back.text.at("Time") == "62.5");
  CHECK(back.text.at("Step") == "12500");
  CHECK(back.text.at("Software") == "sphdrop x");
}

TEST_CASE("bad PNG input is reported with its name", "[png]") {
  const auto dir = sphdrop::test::scratch_dir("png_bad");
  std::ofstream(dir / "junk.png") << "not a png at all";
  CHECK_THROWS_WITH(read_png(dir / "junk.png"), Catch::Contains("junk.png") && Catch::Contains("not a PNG"));
  CHECK_THROWS_WITH(read_png(dir / "missing.png"), Catch::Contains("missing.png"));
  auto bytes = encode_png(Image(8, 8), {});
  bytes.resize(bytes.size() / 2);
  CHECK_THROWS_WITH(decode_png(bytes, "half.png"), Catch::Contains("half.png"));
  CHECK_THROWS(encode_png(Image(0, 0), {}));
}

TEST_CASE("grey images are stored as one grey channel and read back as the same RGB", "[png]") {
  Image grey(64, 32, kWhite);
  for (int x = 0; x < 64; ++x) grey.set(x, x / 2, {static_cast<std::uint8_t>(4 * x), static_cast<std::uint8_t>(4 * x),
                                                  static_cast<std::uint8_t>(4 * x)});
  Image colour = grey;
  colour.set(3, 3, {10, 20, 30});
  CHECK(grey.grey());
  CHECK_FALSE(colour.grey());
  const auto g = encode_png(grey, {}), c = encode_png(colour, {});
  CHECK(g[25] == 0);  // IHDR colour type: 0 = grey
  CHECK(c[25] == 2);  // 2 = RGB
  CHECK(decode_png(g).image.bytes() == grey.bytes());
  CHECK(decode_png(c).image.bytes() == colour.bytes());
}

TEST_CASE("the resolution survives a round trip, and none is written unless asked", "[png]") {
  const Image image(10, 10);
  CHECK(decode_png(encode_png(image, {}, 3, 300)).dpi == Approx(300).epsilon(1e-3));
  CHECK(decode_png(encode_png(image, {})).dpi == 0);
}
