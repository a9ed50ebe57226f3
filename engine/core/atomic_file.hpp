// Durable whole-file writes: the bytes go to "<path>.tmp.<pid>.<n>", are fsynced, and the temporary
// is renamed over `path` (then the directory is fsynced), so a reader sees either the old file
// or the complete new one, never a partial file, even if the process dies mid-write.
#pragma once

#include <filesystem>
#include <string_view>

namespace csro {

// Throws csro::Error (exit code 1) naming `path` and the OS reason on any failure, after
// removing the temporary; `path` itself is then left as it was.
void write_file_atomic(const std::filesystem::path& path, std::string_view bytes);

// The same protocol for a file that another library writes (HDF5): write it to
// temporary_name(path), which no other thread or process uses, then commit_temporary fsyncs it,
// renames it over `path` and fsyncs the directory. On failure it removes `tmp` and throws as above.
std::filesystem::path temporary_name(const std::filesystem::path& path);
void commit_temporary(const std::filesystem::path& tmp, const std::filesystem::path& path);

// Removes the temporaries a killed writer can leave in `dir` ("<name>.tmp" and
// "<name>.tmp.<pid>[.<n>]", not recursive), so a resumed run ends with the same files as an
// uninterrupted one. A missing directory is fine. Returns how many were removed.
int remove_stale_temporaries(const std::filesystem::path& dir);

}  // namespace csro
