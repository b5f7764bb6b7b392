// PNG files through libpng: 8-bit RGB, with tEXt metadata chunks (time, step, program version).
#pragma once

#include "render/image.h"

#include <filesystem>
#include <map>
#include <string>

namespace sphdrop::render {

/// tEXt chunks: keyword (1-79 Latin-1 characters) -> text.
using PngText = std::map<std::string, std::string>;

/// Encodes to PNG in memory: 8-bit grey when every pixel is grey (paper-style frames), RGB
/// otherwise. zlib level 1-9 (1: fastest; frames compress well either way). `dpi` > 0 writes
/// the resolution (pHYs), so that a figure prints at its physical size.
std::vector<std::uint8_t> encode_png(const Image& image, const PngText& text,
                                     int compression_level = 3, double dpi = 0.0);

/// Writes atomically (a temporary file in the same folder, then rename), creating the folder.
/// Throws std::runtime_error naming the file.
void write_png(const std::filesystem::path& path, const Image& image, const PngText& text = {},
               int compression_level = 3, double dpi = 0.0);

/// Writes `bytes` to `path` atomically (a temporary file beside it, then rename), creating the
/// folder. Throws std::runtime_error naming the file. Used for every file the module writes.
void write_file_atomic(const std::filesystem::path& path, const std::string& bytes);

struct PngFile {
  Image image;  // converted to 8-bit RGB whatever the file's format
  PngText text;
  double dpi = 0.0;  // from pHYs; 0 when absent
};

/// Decodes any PNG (palette, grey, alpha and 16-bit are converted). Throws naming the file.
PngFile read_png(const std::filesystem::path& path);
PngFile decode_png(const std::vector<std::uint8_t>& bytes, const std::string& what = "PNG data");

}  // namespace sphdrop::render
