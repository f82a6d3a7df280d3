#pragma once
// Output files that are never seen half written: each is written to `NAME.partial`, then renamed
// into place, so an interrupted run leaves no file that looks complete.

#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string_view>

namespace flexcast {

/// Writes `text` to `path` through `path.partial` and a rename. IoError naming the file and the
/// reason when it cannot be written or renamed; the partial file is then removed.
void write_file_atomically(const std::filesystem::path& path, std::string_view text);

/// The same, with the contents streamed by `write` (binary mode).
void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(std::ostream&)>& write);

/// The same for a writer that opens the file itself (a library taking a file name): `write`
/// writes the temporary file it is given; whatever it throws removes that file and propagates.
void write_named_file_atomically(
    const std::filesystem::path& path,
    const std::function<void(const std::filesystem::path& temporary)>& write);

}  // namespace flexcast
