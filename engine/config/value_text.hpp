// The TOML text of one value, as the canonical writer (canonical.cpp) writes it and as error
// messages quote what they found: floats in shortest round-trip form, strings quoted and escaped.
#pragma once

#include <string>
#include <string_view>

#include "engine/config/schema.hpp"

namespace csro::config {

// Shortest round-trip form, with ".0" added where TOML would read it back as an integer.
std::string format_real(double v);
// A TOML basic string: quotes, backslashes and control characters escaped.
std::string quote(std::string_view s);
// The current value of `f` (what its target holds).
std::string value_text(const Field& f);

}  // namespace csro::config
