#include "core/io/atomic_file.h"

#include <cstdio>
#include <stdexcept>
#include <streambuf>
#include <string>
#include <system_error>
#include <unistd.h>

namespace sphdrop::io {

namespace {

/// A stream buffer that hands everything to a C FILE (which buffers it).
class FileBuffer : public std::streambuf {
 public:
  explicit FileBuffer(std::FILE* f) : f_(f) {}

 protected:
  int_type overflow(int_type ch) override {
    if (traits_type::eq_int_type(ch, traits_type::eof())) return traits_type::not_eof(ch);
    return std::fputc(ch, f_) == EOF ? traits_type::eof() : ch;
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    return static_cast<std::streamsize>(std::fwrite(s, 1, static_cast<std::size_t>(n), f_));
  }

 private:
  std::FILE* f_;
};

/// Opens PATH.tmp, lets `fill` write it (false: a write failed), flushes, syncs, closes and
/// renames it over PATH; removes the temporary and throws on any failure.
template <class Fill>
void replace_atomically(const std::filesystem::path& path, bool sync, Fill&& fill) {
  auto tmp = path;
  tmp += ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw std::runtime_error(path.string() + ": cannot write");
  bool ok = false;
  try {
    ok = fill(f) && std::fflush(f) == 0 && (!sync || ::fsync(fileno(f)) == 0);
  } catch (...) {
    std::fclose(f);
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw;
  }
  const bool closed = std::fclose(f) == 0;
  std::error_code ec;
  if (!ok || !closed) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error(path.string() + ": write failed (disk full?)");
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error(path.string() + ": cannot rename into place: " + ec.message());
  }
}

}  // namespace

void write_file_atomically(const std::filesystem::path& path, std::string_view bytes, bool sync) {
  replace_atomically(path, sync, [&](std::FILE* f) {
    return std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  });
}

void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(std::ostream&)>& write, bool sync) {
  replace_atomically(path, sync, [&](std::FILE* f) {
    FileBuffer buffer(f);
    std::ostream os(&buffer);
    write(os);
    os.flush();
    return static_cast<bool>(os) && !std::ferror(f);
  });
}

}  // namespace sphdrop::io
