// Reading a whole text file the engine did not necessarily write (a config, a results.json) with
// bounds: it must be a regular file (not a directory, /dev/zero or a FIFO) of at most `max_bytes`.
// Anything else is one csro::Error naming the file, `what` saying what was expected there.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

namespace csro {

std::string read_text_file(const std::filesystem::path& path, std::size_t max_bytes,
                           const std::string& what);

}  // namespace csro
