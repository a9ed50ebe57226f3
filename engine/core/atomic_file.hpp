// Durable whole-file writes: the bytes go to "<path>.tmp.<pid>", are fsynced, and the temporary
// is renamed over `path` (then the directory is fsynced), so a reader sees either the old file
// or the complete new one, never a partial file, even if the process dies mid-write.
#pragma once

#include <filesystem>
#include <string_view>

namespace csro {

// Throws csro::Error (exit code 1) naming `path` and the OS reason on any failure, after
// removing the temporary; `path` itself is then left as it was.
void write_file_atomic(const std::filesystem::path& path, std::string_view bytes);

}  // namespace csro
