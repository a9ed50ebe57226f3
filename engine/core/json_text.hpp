// Parsing the JSON this engine reads back (results.json, eval.jsonl, trajectories.jsonl,
// compare.json) without trusting it: nesting is capped before nlohmann's recursive parser sees the
// text (200 000 `[` would overflow the stack), and every syntax or range error (`1e999`) becomes
// one csro::Error naming the file and line.
#pragma once

#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace csro {

// Deeper than anything the engine writes (results.json nests 3 levels) by a wide margin.
inline constexpr int kMaxJsonDepth = 64;

// `line` is the 1-based line in a JSONL file, 0 for a whole-file document.
nlohmann::json parse_json(std::string_view text, const std::string& file, int line = 0);

}  // namespace csro
