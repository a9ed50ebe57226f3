#include "engine/config/errors.hpp"

#include <algorithm>
#include <limits>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "engine/config/config.hpp"
#include "engine/core/error.hpp"

namespace csro::config {
void fail(const Where& w, std::string key, std::string message, std::string expected,
          std::string found) {
  ErrorInfo info;
  info.file = w.file;
  info.line = w.line;
  info.column = w.column;
  info.key = std::move(key);
  if (!w.set_text.empty())
    message = message.empty() ? fmt::format("from {} {}", w.set_option, w.set_text)
                              : fmt::format("{} (from {} {})", message, w.set_option, w.set_text);
  info.message = std::move(message);
  info.expected = std::move(expected);
  info.found = std::move(found);
  info.exit_code = 2;
  throw Error(std::move(info));
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0u : 1u)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string unknown_key_message(std::string_view key) {
  const std::string best = closest_key(key);
  return best.empty() ? std::string("unknown key")
                      : fmt::format("unknown key, did you mean '{}'?", best);
}

std::vector<std::string> all_keys() {
  Config c;
  std::vector<std::string> out;
  for (const Field& f : fields_of(c)) out.push_back(f.key);
  return out;
}

std::string closest_key(std::string_view key) {
  const std::vector<std::string> keys = all_keys();
  // the right name in the wrong table (or at the top level) is the likeliest slip
  const std::string_view leaf =
      key.substr(key.find('.') == std::string_view::npos ? 0 : key.rfind('.') + 1);
  for (const std::string& k : keys)
    if (std::string_view(k).substr(k.find('.') + 1) == leaf) return k;
  std::string best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const std::string& k : keys)
    if (const std::size_t d = edit_distance(key, k); d < best_d) best_d = d, best = k;
  const std::size_t limit = std::max<std::size_t>(1, std::min<std::size_t>(3, key.size() / 4));
  return best_d <= limit ? best : std::string();
}

}  // namespace csro::config
