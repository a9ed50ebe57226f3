#include "engine/core/json_text.hpp"

#include <fmt/format.h>

#include "engine/core/error.hpp"

namespace csro {
namespace {

// The deepest nesting of [ and { outside strings, stopping as soon as it passes `limit`.
int nesting_depth(std::string_view text, int limit) {
  int depth = 0, deepest = 0;
  bool in_string = false, escaped = false;
  for (const char c : text) {
    if (in_string) {
      if (escaped)
        escaped = false;
      else if (c == '\\')
        escaped = true;
      else if (c == '"')
        in_string = false;
      continue;
    }
    if (c == '"')
      in_string = true;
    else if (c == '[' || c == '{') {
      if (++depth > deepest && (deepest = depth) > limit) break;
    } else if (c == ']' || c == '}')
      --depth;
  }
  return deepest;
}

}  // namespace

nlohmann::json parse_json(std::string_view text, const std::string& file, int line) {
  if (const int depth = nesting_depth(text, kMaxJsonDepth); depth > kMaxJsonDepth)
    throw Error({.file = file,
                 .line = line,
                 .expected = fmt::format("JSON nested at most {} deep", kMaxJsonDepth),
                 .found = fmt::format("more than {} levels", kMaxJsonDepth)});
  try {
    return nlohmann::json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::exception& e) {
    throw Error(
        {.file = file, .line = line, .message = fmt::format("not valid JSON ({})", e.what())});
  }
}

}  // namespace csro
