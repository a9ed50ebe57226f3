// config.hpp's loading: the layers (C++ defaults < base chain < file < --set), each value read as
// its schema type and range-checked, then the derived defaults and the cross-key checks.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "engine/config/checks.hpp"
#include "engine/config/config.hpp"
#include "engine/config/errors.hpp"
#include "engine/config/value_text.hpp"
#include "engine/core/error.hpp"
#include "engine/core/text_file.hpp"

namespace csro::config {
namespace fs = std::filesystem;
namespace {

// A config is a page of TOML; a cap keeps `csro run /dev/zero` (or a mistyped huge file) from
// being read into memory.
constexpr std::size_t kMaxConfigBytes = 1 << 20;

Where at(const std::string& file, const toml::source_region& r) {
  return Where{file, static_cast<int>(r.begin.line), static_cast<int>(r.begin.column), {}};
}

constexpr const char* kKnownKey = "a key of the schema (all are listed in configs/defaults.toml)";

// "integer 8", "float 8.5", "string \"abc\"" ... for the `found` part of a message.
std::string describe(const toml::node& n) {
  if (auto v = n.as_integer()) return fmt::format("integer {}", v->get());
  if (auto v = n.as_floating_point()) return fmt::format("float {}", format_real(v->get()));
  if (auto v = n.as_boolean()) return fmt::format("boolean {}", v->get());
  if (auto v = n.as_string()) return fmt::format("string {}", quote(v->get()));
  if (n.is_table()) return "a table";
  if (auto a = n.as_array()) {
    std::ostringstream os;
    os << *a;
    return "array " + os.str();
  }
  return "a date/time";
}

// ---- typed reads ----------------------------------------------------------------------------

// One scalar of a field's element type, range-checked. `what` names an array element.
std::int64_t read_int(const Field& f, const toml::node& n, const Where& w, std::string_view what) {
  const auto* v = n.as_integer();
  if (v == nullptr) {
    std::string msg = std::string(what);
    if (const auto* d = n.as_floating_point();
        d && std::isfinite(d->get()) && d->get() == std::floor(d->get()))
      msg += std::string(msg.empty() ? "" : "; ") +
             "integers take no decimal point or exponent (write 1000000 or 1_000_000)";
    fail(w, f.key, msg, f.expected(), describe(n));
  }
  const std::int64_t x = v->get();
  if (x < f.ints.lo || x > f.ints.hi)
    fail(w, f.key, fmt::format("{}{}value out of range", what, what.empty() ? "" : ": "),
         f.expected(), std::to_string(x));
  return x;
}

double read_real(const Field& f, const toml::node& n, const Where& w, std::string_view what) {
  double x = 0.0;
  if (const auto* d = n.as_floating_point())
    x = d->get();
  else if (const auto* i = n.as_integer())
    x = static_cast<double>(i->get());
  else
    fail(w, f.key, std::string(what), f.expected(), describe(n));
  const bool below = f.reals.lo_open ? !(x > f.reals.lo) : !(x >= f.reals.lo);
  if (!std::isfinite(x) || below || !(x <= f.reals.hi))
    fail(w, f.key, fmt::format("{}{}value out of range", what, what.empty() ? "" : ": "),
         f.expected(), format_real(x));
  return x;
}

const toml::array& read_array(const Field& f, const toml::node& n, const Where& w) {
  const auto* a = n.as_array();
  if (a == nullptr) fail(w, f.key, "", f.expected(), describe(n));
  if (a->size() < f.length.min || a->size() > f.length.max)
    fail(w, f.key, fmt::format("wrong number of elements ({})", a->size()), f.expected(),
         describe(n));
  return *a;
}

void assign(const Field& f, const toml::node& n, const Where& w) {
  switch (f.kind) {
    case Kind::int32:
      *static_cast<int*>(f.target) = static_cast<int>(read_int(f, n, w, ""));
      return;
    case Kind::int64:
      *static_cast<std::int64_t*>(f.target) = read_int(f, n, w, "");
      return;
    case Kind::real:
      *static_cast<double*>(f.target) = read_real(f, n, w, "");
      return;
    case Kind::boolean: {
      const auto* b = n.as_boolean();
      if (b == nullptr) fail(w, f.key, "", f.expected(), describe(n));
      *static_cast<bool*>(f.target) = b->get();
      return;
    }
    case Kind::string: {
      const auto* s = n.as_string();
      if (s == nullptr) fail(w, f.key, "", f.expected(), describe(n));
      const std::string& v = s->get();
      if (!f.choices.empty() && std::find(f.choices.begin(), f.choices.end(), v) == f.choices.end())
        fail(w, f.key, "not an accepted value", f.expected(), quote(v));
      *static_cast<std::string*>(f.target) = v;
      return;
    }
    case Kind::int_list: {
      const toml::array& a = read_array(f, n, w);
      std::vector<std::int64_t> out;
      for (std::size_t i = 0; i < a.size(); ++i)
        out.push_back(read_int(f, a[i], w, fmt::format("element {}", i)));
      *static_cast<std::vector<std::int64_t>*>(f.target) = std::move(out);
      return;
    }
    case Kind::real_list: {
      const toml::array& a = read_array(f, n, w);
      std::vector<double> out;
      for (std::size_t i = 0; i < a.size(); ++i)
        out.push_back(read_real(f, a[i], w, fmt::format("element {}", i)));
      *static_cast<std::vector<double>*>(f.target) = std::move(out);
      return;
    }
  }
}

// ---- the loader -----------------------------------------------------------------------------

// A Config being built, its fields (pointing into `config`, so a Loader never moves) and, per
// key, where its current value came from (for cross-key messages).
class Loader {
 public:
  explicit Loader(std::string main_file) : main_file_(std::move(main_file)) {
    fields_ = fields_of(config_);
  }
  Loader(const Loader&) = delete;
  Loader& operator=(const Loader&) = delete;

  void apply_file(const fs::path& path, const std::string& named_by) {
    const std::string what =
        named_by.empty() ? std::string("a TOML config file")
                         : fmt::format("a TOML config file (named by 'base' in {})", named_by);
    apply_text(read_text_file(path, kMaxConfigBytes, what), path);
  }

  void apply_text(std::string_view text, const fs::path& source) {
    const std::string name = source.string();
    toml::table root;
    try {
      root = toml::parse(text, name);
    } catch (const toml::parse_error& e) {
      ErrorInfo info;
      info.file = name;
      info.line = static_cast<int>(e.source().begin.line);
      info.column = static_cast<int>(e.source().begin.column);
      info.message = fmt::format("TOML syntax error: {}", e.description());
      throw Error(std::move(info));
    }

    // the base first, so this file's values win
    if (const toml::node* base = root.get("base")) {
      const auto* s = base->as_string();
      if (s == nullptr)
        fail(at(name, base->source()), "base", "", "a path relative to this file", describe(*base));
      const fs::path base_path = (source.parent_path() / s->get()).lexically_normal();
      if (std::find(chain_.begin(), chain_.end(), base_path) != chain_.end() ||
          base_path == source.lexically_normal())
        fail(at(name, base->source()), "base", "the base chain loops back to this file",
             "a file not already in the chain", quote(s->get()));
      if (chain_.size() >= 16)
        fail(at(name, base->source()), "base", "base chain too deep", "at most 16 files", "");
      chain_.push_back(source.lexically_normal());
      apply_file(base_path, name);
      chain_.pop_back();
    }

    for (auto&& [k, node] : root) {
      const std::string table(k.str());
      if (table == "base") continue;
      if (std::find(std::begin(kTables), std::end(kTables), table) == std::end(kTables)) {
        std::string msg;
        if (node.is_table()) {
          std::string best;
          std::size_t best_d = 3;
          for (const auto t : kTables)
            if (const auto d = edit_distance(table, t); d < best_d) best_d = d, best = t;
          msg = best.empty() ? "unknown table"
                             : fmt::format("unknown table, did you mean [{}]?", best);
        } else {
          msg = unknown_key_message(table);
        }
        fail(at(name, k.source()), table, msg,
             "base, or a key inside [env], [algo], [data], [collect] or [util]", describe(node));
      }
      const auto* tbl = node.as_table();
      if (tbl == nullptr)
        fail(at(name, node.source()), table, "", fmt::format("a table [{}]", table),
             describe(node));
      for (auto&& [k2, value] : *tbl) {
        const std::string key = table + "." + std::string(k2.str());
        const Field* f = find(key);
        if (f == nullptr) fail(at(name, k2.source()), key, unknown_key_message(key), kKnownKey, "");
        const Where w = at(name, value.source());
        assign(*f, value, w);
        origin_[key] = w;
      }
    }
  }

  void apply_override(const Override& o) {
    Where w{main_file_, 0, 0, o.text, o.option};
    const Field* f = find(o.key);
    if (f == nullptr) fail(w, o.key, unknown_key_message(o.key), kKnownKey, "");
    const bool raw_string =
        f->kind == Kind::string && (o.value.empty() || (o.value[0] != '"' && o.value[0] != '\''));
    if (raw_string) {
      assign(*f, toml::value<std::string>(o.value), w);
    } else {
      toml::table parsed;
      try {
        parsed = toml::parse("v = " + o.value, std::string_view("--set"));
      } catch (const toml::parse_error&) {
        fail(w, o.key, "cannot read the value", f->expected(), quote(o.value));
      }
      const toml::node* n = parsed.get("v");
      if (parsed.size() != 1 || n == nullptr)
        fail(w, o.key, "cannot read the value", f->expected(), quote(o.value));
      assign(*f, *n, w);
    }
    origin_[o.key] = w;
  }

  Config finish() {
    resolve_derived(config_);
    check_cross_keys(config_, origin_, main_file_);
    return config_;
  }

 private:
  const Field* find(std::string_view key) const {
    for (const Field& f : fields_)
      if (f.key == key) return &f;
    return nullptr;
  }

  Config config_;
  std::vector<Field> fields_;
  Origins origin_;
  std::vector<fs::path> chain_;
  std::string main_file_;
};

}  // namespace

Override parse_override(std::string_view text) {
  const std::size_t eq = text.find('=');
  auto trim = [](std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
    return s;
  };
  if (eq == std::string_view::npos || trim(text.substr(0, eq)).empty()) {
    ErrorInfo info;
    info.key = std::string(trim(text.substr(0, eq)));
    info.message = fmt::format("bad --set '{}'", text);
    info.expected = "key=value, e.g. --set algo.meta_batch=8";
    info.found = eq == std::string_view::npos ? "no '='" : "an empty key";
    throw Error(std::move(info));
  }
  return Override{std::string(trim(text.substr(0, eq))), std::string(trim(text.substr(eq + 1))),
                  std::string(text)};
}

Config load_file(const fs::path& path, std::span<const Override> overrides) {
  Loader loader(path.string());
  loader.apply_file(path, "");
  for (const Override& o : overrides) loader.apply_override(o);
  return loader.finish();
}

Config load_text(std::string_view text, const fs::path& source_name,
                 std::span<const Override> overrides) {
  Loader loader(source_name.string());
  loader.apply_text(text, source_name);
  for (const Override& o : overrides) loader.apply_override(o);
  return loader.finish();
}

Config defaults() {
  Loader loader("");
  return loader.finish();
}

}  // namespace csro::config
