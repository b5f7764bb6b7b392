#include "core/io/checkpoint.h"

#include "core/io/atomic_file.h"

#include <cstdio>
#include <cstring>
#include <fstream>
#include <ostream>
#include <stdexcept>
#include <vector>

namespace sphdrop {

namespace {

constexpr char kMagic[12] = {'S', 'P', 'H', 'D', 'R', 'O', 'P', 'C', 'K', 'P', 'T', '\0'};
// version 2 added the smoothing lengths h (a resumed run then rebuilds its neighbour list from
// the same h as the run that wrote it); version 1 files are still read, with h left 0
constexpr std::uint32_t kVersion = 2;
constexpr std::uint32_t kOldestVersion = 1;

/// FNV-1a, 64 bit, fed piece by piece.
class Fnv1a {
 public:
  void add(const void* data, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) {
      h_ ^= c[i];
      h_ *= 1099511628211ull;
    }
  }
  std::uint64_t value() const { return h_; }

 private:
  std::uint64_t h_ = 1469598103934665603ull;
};

std::uint64_t fnv1a(const std::string& bytes) {
  Fnv1a h;
  h.add(bytes.data(), bytes.size());
  return h.value();
}

/// Streams the checkpoint's bytes into the file and hashes them on the way, so that neither a
/// copy of the state nor the file's bytes are held in memory.
class Writer {
 public:
  explicit Writer(std::ostream& out) : out_(out) {}
  template <class T>
  void put(const T& v) {
    put_bytes(&v, sizeof(T));
  }
  void put_bytes(const void* data, std::size_t n) {
    hash_.add(data, n);
    out_.write(static_cast<const char*>(data), static_cast<std::streamsize>(n));
  }
  /// The checksum of everything put so far, appended (not itself hashed).
  void put_checksum() {
    const std::uint64_t h = hash_.value();
    out_.write(reinterpret_cast<const char*>(&h), sizeof h);
  }

 private:
  std::ostream& out_;
  Fnv1a hash_;
};

class Reader {
 public:
  Reader(std::string bytes, std::string name) : buf_(std::move(bytes)), name_(std::move(name)) {}
  template <class T>
  T get() {
    T v;
    take(&v, sizeof(T));
    return v;
  }
  void take(void* out, std::size_t n) {
    if (pos_ + n > buf_.size()) fail("truncated");
    std::memcpy(out, buf_.data() + pos_, n);
    pos_ += n;
  }
  [[noreturn]] void fail(const std::string& why) const {
    throw std::runtime_error(name_ + ": not a usable sphdrop checkpoint (" + why + ")");
  }
  std::size_t pos() const { return pos_; }
  const std::string& bytes() const { return buf_; }

 private:
  std::string buf_;
  std::string name_;
  std::size_t pos_ = 0;
};

/// Opens and verifies a checkpoint, leaving the reader after the version, which it returns.
Reader open_checked(const std::filesystem::path& path, std::uint32_t* version = nullptr) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot open checkpoint");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Reader r(std::move(bytes), path.string());
  if (r.bytes().size() < sizeof(kMagic) + 8) r.fail("file too short");
  if (std::memcmp(r.bytes().data(), kMagic, sizeof(kMagic)) != 0) r.fail("bad magic");
  const std::string body = r.bytes().substr(0, r.bytes().size() - 8);
  std::uint64_t stored;
  std::memcpy(&stored, r.bytes().data() + body.size(), 8);
  if (fnv1a(body) != stored) r.fail("checksum mismatch");
  char magic[sizeof(kMagic)];
  r.take(magic, sizeof(magic));
  const std::uint32_t v = r.get<std::uint32_t>();
  if (v < kOldestVersion || v > kVersion) r.fail("unsupported version " + std::to_string(v));
  if (version) *version = v;
  return r;
}

}  // namespace

template <int D>
void write_checkpoint(const std::filesystem::path& path, const CheckpointView<D>& c) {
  const auto& p = c.particles;
  const std::uint64_t n = p.size();
  auto write = [&](std::ostream& out) {
    Writer w(out);
    w.put_bytes(kMagic, sizeof(kMagic));
    w.put(kVersion);
    w.put(static_cast<std::int32_t>(D));
    w.put(n);
    w.put(static_cast<std::int64_t>(c.step));
    w.put(c.time);
    w.put(c.initial_energy);
    w.put(static_cast<std::uint64_t>(c.config_json.size()));
    w.put_bytes(c.config_json.data(), c.config_json.size());
    static_assert(sizeof(typename Particles<D>::Vec) == sizeof(double) * D,
                  "vectors are D contiguous doubles");
    w.put_bytes(p.x.data(), sizeof(double) * D * n);
    w.put_bytes(p.v.data(), sizeof(double) * D * n);
    w.put_bytes(p.U.data(), sizeof(double) * n);
    w.put_bytes(p.m.data(), sizeof(double) * n);
    w.put_bytes(p.id.data(), sizeof(std::int64_t) * n);
    w.put_bytes(p.acc.data(), sizeof(double) * D * n);
    w.put_bytes(p.dUdt.data(), sizeof(double) * n);
    w.put_bytes(p.h.data(), sizeof(double) * n);
    w.put_checksum();
  };
  try {
    io::write_file_atomically(path, write, /*sync=*/true);
  } catch (const std::runtime_error&) {
    throw std::runtime_error(path.string() + ": writing the checkpoint failed (disk full?)");
  }
}

template <int D>
void write_checkpoint(const std::filesystem::path& path, const Checkpoint<D>& c) {
  write_checkpoint(path, CheckpointView<D>{c.particles, c.step, c.time, c.initial_energy,
                                           c.config_json});
}

template <int D>
Checkpoint<D> read_checkpoint(const std::filesystem::path& path) {
  std::uint32_t version = 0;
  Reader r = open_checked(path, &version);
  const int dim = r.get<std::int32_t>();
  if (dim != D)
    r.fail("it holds a " + std::to_string(dim) + "-D state, expected " + std::to_string(D) + "-D");
  const std::uint64_t n = r.get<std::uint64_t>();
  if (n == 0 || n > (1ull << 31)) r.fail("bad particle count");
  Checkpoint<D> c;
  c.step = r.get<std::int64_t>();
  c.time = r.get<double>();
  c.initial_energy = r.get<double>();
  const std::uint64_t len = r.get<std::uint64_t>();
  if (len > r.bytes().size()) r.fail("bad configuration length");
  c.config_json.resize(len);
  r.take(c.config_json.data(), len);
  auto& p = c.particles;
  p.resize(n);
  auto get_vecs = [&](auto& vs) {
    for (auto& v : vs) r.take(v.data(), sizeof(double) * D);
  };
  get_vecs(p.x);
  get_vecs(p.v);
  r.take(p.U.data(), sizeof(double) * n);
  r.take(p.m.data(), sizeof(double) * n);
  r.take(p.id.data(), sizeof(std::int64_t) * n);
  get_vecs(p.acc);
  r.take(p.dUdt.data(), sizeof(double) * n);
  if (version >= 2) r.take(p.h.data(), sizeof(double) * n);
  if (r.pos() + 8 != r.bytes().size()) r.fail("unexpected trailing bytes");
  return c;
}

int checkpoint_dimension(const std::filesystem::path& path) {
  Reader r = open_checked(path);
  return r.get<std::int32_t>();
}

template void write_checkpoint<2>(const std::filesystem::path&, const Checkpoint<2>&);
template void write_checkpoint<3>(const std::filesystem::path&, const Checkpoint<3>&);
template void write_checkpoint<2>(const std::filesystem::path&, const CheckpointView<2>&);
template void write_checkpoint<3>(const std::filesystem::path&, const CheckpointView<3>&);
template Checkpoint<2> read_checkpoint<2>(const std::filesystem::path&);
template Checkpoint<3> read_checkpoint<3>(const std::filesystem::path&);

}  // namespace sphdrop
