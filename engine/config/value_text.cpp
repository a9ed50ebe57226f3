#include "engine/config/value_text.hpp"

#include <cstdint>
#include <vector>

#include <fmt/format.h>

namespace csro::config {

std::string format_real(double v) {
  std::string s = fmt::format("{}", v);
  // TOML needs a '.' or an exponent to read a float back as a float
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string quote(std::string_view s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (c < 0x20 || c == 0x7f)
          out += fmt::format("\\u{:04X}", static_cast<unsigned>(c));
        else
          out += ch;
    }
  }
  return out + "\"";
}

std::string value_text(const Field& f) {
  switch (f.kind) {
    case Kind::int32:
      return std::to_string(*static_cast<const int*>(f.target));
    case Kind::int64:
      return std::to_string(*static_cast<const std::int64_t*>(f.target));
    case Kind::real:
      return format_real(*static_cast<const double*>(f.target));
    case Kind::boolean:
      return *static_cast<const bool*>(f.target) ? "true" : "false";
    case Kind::string:
      return quote(*static_cast<const std::string*>(f.target));
    case Kind::int_list: {
      std::string out = "[";
      for (const auto v : *static_cast<const std::vector<std::int64_t>*>(f.target))
        out += (out.size() > 1 ? ", " : "") + std::to_string(v);
      return out + "]";
    }
    case Kind::real_list: {
      std::string out = "[";
      for (const auto v : *static_cast<const std::vector<double>*>(f.target))
        out += (out.size() > 1 ? ", " : "") + format_real(v);
      return out + "]";
    }
  }
  return "";
}

}  // namespace csro::config
