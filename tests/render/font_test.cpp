// Text through FreeType: ink lands inside the box it reports, longer strings are wider,
// rotation swaps the box, Greek letters render, a missing font file names the package.
#include "render/font.h"

#include "support.h"

#include <catch2/catch.hpp>

using namespace sphdrop::render;

TEST_CASE("text draws ink inside its box and nowhere else", "[font]") {
  Font font;
  Image image(300, 80);
  const PixelRect box = font.draw(image, "t = 62.0", 24, 150, 40, {0.5, 0.5}, kBlack);
  CHECK(box.w > 60);
  CHECK(box.w < 150);
  CHECK(box.h >= 24);
  const auto inside = sphdrop::test::ink(image, box, kWhite);
  const auto all = sphdrop::test::ink(image, {0, 0, 300, 80}, kWhite);
  CHECK(inside.count > 80);
  CHECK(all.count == inside.count);
  CHECK(inside.cx == Approx(150).margin(box.w * 0.15));
}

TEST_CASE("text metrics: width grows with the string and size, line height is shared", "[font]") {
  Font font;
  CHECK(font.width("t = 62.0", 20) > font.width("t = 6", 20));
  CHECK(font.width("x", 40) > font.width("x", 20));
  CHECK(font.render("x", 20).height == font.render("Ty", 20).height);
  const TextMask mask = font.render("energy", 20), turned = rotated_ccw(mask);
  CHECK(turned.width == mask.height);
  CHECK(turned.height == mask.width);
  CHECK(turned.at(0, turned.height - 1) == mask.at(0, 0));
}

TEST_CASE("UTF-8 decoding and Greek letters", "[font]") {
  CHECK(decode_utf8("D = 3, \xCE\xB5") == std::vector<char32_t>{'D', ' ', '=', ' ', '3', ',', ' ', 0x3B5});
  CHECK(decode_utf8("\xFF" "a") == std::vector<char32_t>{0xFFFD, 'a'});
  CHECK(decode_utf8("\xCE") == std::vector<char32_t>{0xFFFD});
  Font font;
  Image image(60, 60);
  const PixelRect box = font.draw(image, "\xCE\xB5", 30, 5, 5, {0, 0}, kBlack);
  CHECK(sphdrop::test::ink(image, box, kWhite).count > 20);
}

TEST_CASE("a missing font file is reported with the Debian package", "[font]") {
  CHECK_THROWS_WITH(Font("/nonexistent/Font.ttf"),
                    Catch::Contains("/nonexistent/Font.ttf") && Catch::Contains("fonts-dejavu-core"));
  CHECK(default_font_path().filename() == "DejaVuSans.ttf");
}
