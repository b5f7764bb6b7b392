#include "render/image.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace sphdrop::render {

Image::Image(int width, int height, Rgb fill_colour) : width_(width), height_(height) {
  if (width < 0 || height < 0)
    throw std::invalid_argument("image size " + std::to_string(width) + "x" +
                                std::to_string(height) + " is negative");
  bytes_.resize(static_cast<size_t>(width) * static_cast<size_t>(height) * 3);
  for (size_t i = 0; i < bytes_.size(); i += 3) {
    bytes_[i] = fill_colour.r;
    bytes_[i + 1] = fill_colour.g;
    bytes_[i + 2] = fill_colour.b;
  }
}

Image::Image(int width, int height, Uninitialised) : width_(width), height_(height) {
  if (width < 0 || height < 0)
    throw std::invalid_argument("image size " + std::to_string(width) + "x" +
                                std::to_string(height) + " is negative");
  bytes_.resize(static_cast<size_t>(width) * static_cast<size_t>(height) * 3);
}

Rgb Image::at(int x, int y) const {
  if (x < 0 || y < 0 || x >= width_ || y >= height_)
    throw std::out_of_range("pixel (" + std::to_string(x) + ", " + std::to_string(y) +
                            ") outside a " + std::to_string(width_) + "x" +
                            std::to_string(height_) + " image");
  const size_t i = (static_cast<size_t>(y) * width_ + x) * 3;
  return {bytes_[i], bytes_[i + 1], bytes_[i + 2]};
}

void Image::set(int x, int y, Rgb colour) {
  if (x < 0 || y < 0 || x >= width_ || y >= height_) return;
  const size_t i = (static_cast<size_t>(y) * width_ + x) * 3;
  bytes_[i] = colour.r;
  bytes_[i + 1] = colour.g;
  bytes_[i + 2] = colour.b;
}

static std::uint8_t mix(std::uint8_t under, std::uint8_t over, float alpha) {
  return static_cast<std::uint8_t>(std::lround(under + (over - under) * alpha));
}

void Image::blend(int x, int y, Rgb colour, float alpha) {
  if (x < 0 || y < 0 || x >= width_ || y >= height_ || !(alpha > 0.0f)) return;
  alpha = std::min(alpha, 1.0f);
  const size_t i = (static_cast<size_t>(y) * width_ + x) * 3;
  bytes_[i] = mix(bytes_[i], colour.r, alpha);
  bytes_[i + 1] = mix(bytes_[i + 1], colour.g, alpha);
  bytes_[i + 2] = mix(bytes_[i + 2], colour.b, alpha);
}

void Image::fill(const PixelRect& rect, Rgb colour) {
  const int x0 = std::max(rect.x, 0), x1 = std::min(rect.right(), width_);
  const int y0 = std::max(rect.y, 0), y1 = std::min(rect.bottom(), height_);
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) set(x, y, colour);
}

void Image::paste(const Image& source, int x, int y) {
  const int x0 = std::max(x, 0), x1 = std::min(x + source.width(), width_);
  const int y0 = std::max(y, 0), y1 = std::min(y + source.height(), height_);
  if (x0 >= x1) return;
  for (int row = y0; row < y1; ++row) {
    const auto* from = &source.bytes()[(static_cast<size_t>(row - y) * source.width() + (x0 - x)) * 3];
    std::copy(from, from + (x1 - x0) * 3, &bytes_[(static_cast<size_t>(row) * width_ + x0) * 3]);
  }
}

Image Image::crop(const PixelRect& rect) const {
  const int x0 = std::max(rect.x, 0), x1 = std::min(rect.right(), width_);
  const int y0 = std::max(rect.y, 0), y1 = std::min(rect.bottom(), height_);
  Image out(std::max(0, x1 - x0), std::max(0, y1 - y0), Uninitialised{});
  for (int row = y0; row < y1; ++row) {
    const auto* from = &bytes_[(static_cast<size_t>(row) * width_ + x0) * 3];
    std::copy(from, from + (x1 - x0) * 3, &out.bytes_[static_cast<size_t>(row - y0) * out.width_ * 3]);
  }
  return out;
}

bool Image::grey() const {
  ByteBuffer levels;
  return grey_levels(levels);
}

bool Image::grey_levels(ByteBuffer& levels) const {
  const size_t n = bytes_.size() / 3;
  levels.resize(n);
  const std::uint8_t* __restrict in = bytes_.data();
  std::uint8_t* __restrict out = levels.data();
  // Branch-free blocks (the compiler vectorises them), checked block by block.
  constexpr size_t kBlock = 4096;
  for (size_t start = 0; start < n; start += kBlock) {
    const size_t end = std::min(n, start + kBlock);
    std::uint8_t differ = 0;
    for (size_t i = start; i < end; ++i) {
      const std::uint8_t r = in[3 * i], g = in[3 * i + 1], b = in[3 * i + 2];
      differ |= static_cast<std::uint8_t>((r ^ g) | (r ^ b));
      out[i] = r;
    }
    if (differ) return false;
  }
  return true;
}

}  // namespace sphdrop::render
