#include "render/png_io.h"

#include <png.h>
#include <zlib.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace sphdrop::render {
namespace {

// libpng reports errors by longjmp. The functions that call setjmp below hold only trivially
// destructible locals, so jumping out of them skips no destructor; the message is copied into
// a caller-owned buffer.
struct ErrorSlot {
  char message[256] = "";
};

void on_error(png_structp png, png_const_charp message) {
  auto* slot = static_cast<ErrorSlot*>(png_get_error_ptr(png));
  std::strncpy(slot->message, message, sizeof slot->message - 1);
  png_longjmp(png, 1);
}
void on_warning(png_structp, png_const_charp) {}

void append_bytes(png_structp png, png_bytep data, png_size_t length) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + length);
}
void no_flush(png_structp) {}

struct Reader {
  const std::vector<std::uint8_t>* bytes;
  size_t offset;
};

void read_bytes(png_structp png, png_bytep data, png_size_t length) {
  auto* reader = static_cast<Reader*>(png_get_io_ptr(png));
  if (reader->offset + length > reader->bytes->size()) png_error(png, "truncated PNG data");
  std::memcpy(data, reader->bytes->data() + reader->offset, length);
  reader->offset += length;
}

/// A grey image (r = g = b everywhere) is stored as one grey channel, a third of the data.
bool encode(const Image& image, bool grey, double dpi, png_text* chunks, int chunk_count, int level,
            std::vector<std::uint8_t>* out, png_bytep* rows, ErrorSlot* slot) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, slot, on_error, on_warning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, out, append_bytes, no_flush);
  png_set_compression_level(png, level);
  // Frames and plots are flat colours: unfiltered rows compress best and encode fastest
  // (measured: 3x faster than libpng's adaptive choice, and smaller).
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_NONE);
  // Grey frames are long runs of white and black: run-length matching is as small and faster
  // (measured with callgrind: 0.6x the instructions of the default strategy, same size).
  if (grey) png_set_compression_strategy(png, Z_RLE);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width()),
               static_cast<png_uint_32>(image.height()), 8,
               grey ? PNG_COLOR_TYPE_GRAY : PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  if (dpi > 0) {
    const auto per_metre = static_cast<png_uint_32>(std::lround(dpi / 0.0254));
    png_set_pHYs(png, info, per_metre, per_metre, PNG_RESOLUTION_METER);
  }
  if (chunk_count > 0) png_set_text(png, info, chunks, chunk_count);
  png_write_info(png, info);
  png_write_image(png, rows);
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return true;
}

struct Decoded {
  png_uint_32 width, height;
};

bool read_header(png_structp png, png_infop info, Decoded* d) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_info(png, info);
  png_set_expand(png);
  png_set_strip_16(png);
  png_set_strip_alpha(png);
  png_set_gray_to_rgb(png);
  png_read_update_info(png, info);
  d->width = png_get_image_width(png, info);
  d->height = png_get_image_height(png, info);
  return png_get_rowbytes(png, info) == d->width * 3;
}

bool read_body(png_structp png, png_infop info, png_bytep* rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_image(png, rows);
  png_read_end(png, info);
  return true;
}

}  // namespace

std::vector<std::uint8_t> encode_png(const Image& image, const PngText& text,
                                     int compression_level, double dpi) {
  if (image.width() == 0 || image.height() == 0)
    throw std::invalid_argument("cannot encode an empty image as PNG");
  std::vector<png_text> chunks;
  for (const auto& [key, value] : text) {
    png_text chunk{};
    chunk.compression = PNG_TEXT_COMPRESSION_NONE;
    chunk.key = const_cast<char*>(key.c_str());
    chunk.text = const_cast<char*>(value.c_str());
    chunk.text_length = value.size();
    chunks.push_back(chunk);
  }
  ByteBuffer grey_levels;
  const bool grey = image.grey_levels(grey_levels);
  std::vector<png_bytep> rows(static_cast<size_t>(image.height()));
  if (grey) {
    for (size_t y = 0; y < rows.size(); ++y) rows[y] = grey_levels.data() + y * image.width();
  } else {
    auto* base = const_cast<std::uint8_t*>(image.bytes().data());
    for (size_t y = 0; y < rows.size(); ++y) rows[y] = base + y * image.width() * 3;
  }
  std::vector<std::uint8_t> out;
  ErrorSlot slot;
  if (!encode(image, grey, dpi, chunks.data(), static_cast<int>(chunks.size()), compression_level,
              &out, rows.data(), &slot))
    throw std::runtime_error(std::string("PNG encoding failed: ") + slot.message);
  return out;
}

void write_file_atomic(const std::filesystem::path& path, const std::string& bytes) {
  std::error_code ec;
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
  auto temporary = path;
  temporary += ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(path.string() + ": cannot write");
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out.flush()) throw std::runtime_error(path.string() + ": write failed (disk full?)");
  }
  std::filesystem::rename(temporary, path, ec);
  if (ec) throw std::runtime_error(path.string() + ": cannot rename into place: " + ec.message());
}

void write_png(const std::filesystem::path& path, const Image& image, const PngText& text,
               int compression_level, double dpi) {
  const auto bytes = encode_png(image, text, compression_level, dpi);
  write_file_atomic(path, std::string(bytes.begin(), bytes.end()));
}

PngFile decode_png(const std::vector<std::uint8_t>& bytes, const std::string& what) {
  if (bytes.size() < 8 || png_sig_cmp(bytes.data(), 0, 8) != 0)
    throw std::runtime_error(what + ": not a PNG file");
  ErrorSlot slot;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &slot, on_error, on_warning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    throw std::runtime_error(what + ": out of memory");
  }
  Reader reader{&bytes, 0};
  png_set_read_fn(png, &reader, read_bytes);
  Decoded d{};
  PngFile file;
  bool ok = read_header(png, info, &d);
  if (ok) {
    file.image = Image(static_cast<int>(d.width), static_cast<int>(d.height), Image::Uninitialised{});
    std::vector<png_bytep> rows(d.height);
    for (size_t y = 0; y < rows.size(); ++y) rows[y] = file.image.bytes().data() + y * d.width * 3;
    ok = read_body(png, info, rows.data());
  }
  if (ok) {
    png_textp chunks = nullptr;
    const int count = png_get_text(png, info, &chunks, nullptr);
    for (int i = 0; i < count; ++i)
      file.text[chunks[i].key] = std::string(chunks[i].text, chunks[i].text_length);
    png_uint_32 x_res = 0, y_res = 0;
    int unit = 0;
    if (png_get_pHYs(png, info, &x_res, &y_res, &unit) && unit == PNG_RESOLUTION_METER)
      file.dpi = x_res * 0.0254;
  }
  png_destroy_read_struct(&png, &info, nullptr);
  if (!ok) throw std::runtime_error(what + ": bad PNG: " + slot.message);
  return file;
}

PngFile read_png(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot open");
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return decode_png(bytes, path.string());
}

}  // namespace sphdrop::render
