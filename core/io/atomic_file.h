// Writing a file so that a reader (or a crash) never sees it half written: the bytes go to
// PATH.tmp, are flushed (and with `sync`, fsync'ed), and the temporary is renamed over PATH.
#pragma once

#include <filesystem>
#include <functional>
#include <ostream>
#include <string_view>

namespace sphdrop::io {

/// Throws std::runtime_error naming `path` when the file cannot be written (disk full,
/// missing directory, no permission); the temporary is removed then.
void write_file_atomically(const std::filesystem::path& path, std::string_view bytes,
                           bool sync = false);

/// The same for a file written piece by piece: `write` streams into PATH.tmp through stdio's
/// buffer, so that a large text file (a snapshot) is never held in memory whole.
void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(std::ostream&)>& write, bool sync = false);

}  // namespace sphdrop::io
