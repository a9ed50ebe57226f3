#include "engine/config/config.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <utility>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "engine/core/atomic_file.hpp"
#include "engine/core/error.hpp"
#include "engine/core/fnv.hpp"
#include "engine/core/text_file.hpp"

namespace csro::config {
namespace fs = std::filesystem;
namespace {

// A config is a page of TOML; a cap keeps `csro run /dev/zero` (or a mistyped huge file) from
// being read into memory.
constexpr std::size_t kMaxConfigBytes = 1 << 20;

// Where a value came from: a file position, or a --set (then `file` is the config file named on
// the command line, so the message still says which run the override belonged to).
struct Where {
  std::string file;
  int line = 0;
  int column = 0;
  std::string set_text;  // "algo.meta_batch=8" when the value came from --set
};

Where at(const std::string& file, const toml::source_region& r) {
  return Where{file, static_cast<int>(r.begin.line), static_cast<int>(r.begin.column), {}};
}

[[noreturn]] void fail(const Where& w, std::string key, std::string message, std::string expected,
                       std::string found) {
  ErrorInfo info;
  info.file = w.file;
  info.line = w.line;
  info.column = w.column;
  info.key = std::move(key);
  if (!w.set_text.empty())
    message = message.empty() ? fmt::format("from --set {}", w.set_text)
                              : fmt::format("{} (from --set {})", message, w.set_text);
  info.message = std::move(message);
  info.expected = std::move(expected);
  info.found = std::move(found);
  info.exit_code = 2;
  throw Error(std::move(info));
}

constexpr const char* kKnownKey = "a key of the schema (all are listed in configs/defaults.toml)";

// ---- suggestions ---------------------------------------------------------------------------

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

std::string did_you_mean(std::string_view key) {
  const std::string best = closest_key(key);
  return best.empty() ? std::string() : fmt::format("did you mean '{}'?", best);
}

std::string unknown_key_message(std::string_view key) {
  const std::string hint = did_you_mean(key);
  return hint.empty() ? std::string("unknown key") : "unknown key, " + hint;
}

// ---- rendering ------------------------------------------------------------------------------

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
    Where w{main_file_, 0, 0, o.text};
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
    resolve();
    validate();
    return config_;
  }

 private:
  const Field* find(std::string_view key) const {
    for (const Field& f : fields_)
      if (f.key == key) return &f;
    return nullptr;
  }

  // A cross-key failure is reported where `key` was last set (or at the top file if it still
  // holds its built-in default).
  [[noreturn]] void reject(const std::string& key, std::string message, std::string expected,
                           std::string found) const {
    Where w{main_file_, 0, 0, {}};
    if (auto it = origin_.find(key); it != origin_.end())
      w = it->second;
    else
      message += " (built-in default)";
    fail(w, key, std::move(message), std::move(expected), std::move(found));
  }

  void resolve() {
    AlgoConfig& a = config_.algo;
    if (a.np_random_steps == -1) a.np_random_steps = a.num_steps_per_eval / 2;  // code's t_r
  }

  void check_epochs(const std::string& key, const std::vector<std::int64_t>& r) const {
    const std::int64_t start = r[0], stop = r[1], step = r[2];
    const std::string found = fmt::format("[{}, {}, {}]", start, stop, step);
    if (step < 1 || start >= stop)
      reject(key, "empty checkpoint range", "[start, stop, step) with start < stop and step >= 1",
             found);
    const CollectConfig& c = config_.collect;
    // the labels are start + k*step < stop; checked in closed form (a range may be huge)
    const std::int64_t last = start + (stop - 1 - start) / step * step;
    std::int64_t bad = -1;
    if (start % c.eval_every != 0 || start < c.seed_steps || start >= c.total_steps)
      bad = start;
    else if (last > start && step % c.eval_every != 0)
      bad = start + step;
    else if (last >= c.total_steps)
      bad = last;
    if (bad >= 0)
      reject(key, fmt::format("checkpoint {} is never written by the collection schedule", bad),
             fmt::format("labels that are multiples of collect.eval_every ({}) in "
                         "[collect.seed_steps, collect.total_steps) = [{}, {})",
                         c.eval_every, c.seed_steps, c.total_steps),
             found);
  }

  void validate() const {
    const EnvConfig& e = config_.env;
    const AlgoConfig& a = config_.algo;
    const DataConfig& d = config_.data;
    const CollectConfig& c = config_.collect;

    if (e.n_train_tasks + e.n_eval_tasks > e.n_tasks)
      reject("env.n_train_tasks", "train and test tasks do not fit in env.n_tasks",
             fmt::format("n_train_tasks + n_eval_tasks <= n_tasks ({})", e.n_tasks),
             fmt::format("{} + {}", e.n_train_tasks, e.n_eval_tasks));
    if (!e.name.empty() && (e.name == "point_robot") != (e.backend == "none"))
      reject("env.backend", fmt::format("backend does not suit env '{}'", e.name),
             e.name == "point_robot" ? "\"none\" (the point robot needs no physics engine)"
                                     : "\"box2d\", \"ode\" or \"mujoco\"",
             quote(e.backend));
    if (!a.mb_replace && a.meta_batch > e.n_train_tasks)
      reject("algo.meta_batch", "meta-batch tasks are drawn without replacement",
             fmt::format("at most env.n_train_tasks ({}) unless algo.mb_replace", e.n_train_tasks),
             std::to_string(a.meta_batch));
    if (a.alpha_init > a.alpha_max)
      reject("algo.alpha_init", "alpha starts above its clip",
             fmt::format("at most algo.alpha_max ({})", format_real(a.alpha_max)),
             format_real(a.alpha_init));
    if (a.np_random_steps > a.num_steps_per_eval)
      reject("algo.np_random_steps", "more random steps than the meta-test run has",
             fmt::format("-1 or at most algo.num_steps_per_eval ({})", a.num_steps_per_eval),
             std::to_string(a.np_random_steps));
    if (static_cast<std::int64_t>(a.num_exp_traj_eval) * e.max_path_length > a.num_steps_per_eval)
      reject("algo.num_exp_traj_eval", "z would never be inferred during a meta-test run",
             fmt::format("num_exp_traj_eval * env.max_path_length <= algo.num_steps_per_eval ({})",
                         a.num_steps_per_eval),
             fmt::format("{} * {}", a.num_exp_traj_eval, e.max_path_length));
    if (c.seed_steps >= c.total_steps)
      reject("collect.seed_steps", "no learning steps left after the random phase",
             fmt::format("less than collect.total_steps ({})", c.total_steps),
             std::to_string(c.seed_steps));
    if (c.log_std_min >= c.log_std_max)
      reject("collect.log_std_min", "empty log-std range",
             fmt::format("less than collect.log_std_max ({})", format_real(c.log_std_max)),
             format_real(c.log_std_min));
    check_epochs("data.train_epoch", d.train_epoch);
    check_epochs("data.eval_epoch", d.eval_epoch);
    const int written = d.sample ? c.sample_eval_episodes : c.det_eval_episodes;
    if (d.n_trj > written)
      reject("data.n_trj", "more trajectories per checkpoint than collection writes",
             fmt::format("at most collect.{} ({})",
                         d.sample ? "sample_eval_episodes" : "det_eval_episodes", written),
             std::to_string(d.n_trj));
  }

  Config config_;
  std::vector<Field> fields_;
  std::map<std::string, Where> origin_;
  std::vector<fs::path> chain_;
  std::string main_file_;
};

std::string canonical(const Config& config, bool hashed_only,
                      std::span<const std::string_view> tables) {
  // fields_of needs a mutable Config to point into; this copy is only read
  Config copy = config;
  std::string out;
  std::string_view current;
  for (const Field& f : fields_of(copy)) {
    const std::string_view key = f.key;
    const std::size_t dot = key.find('.');
    const std::string_view table = key.substr(0, dot);
    if (hashed_only && !f.hashed) continue;
    if (!tables.empty() && std::find(tables.begin(), tables.end(), table) == tables.end()) continue;
    if (table != current) {
      if (!current.empty()) out += '\n';
      out += fmt::format("[{}]\n", table);
      current = table;
    }
    out += fmt::format("{} = {}\n", key.substr(dot + 1), value_text(f));
  }
  return out;
}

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

std::string to_toml(const Config& config) {
  return canonical(config, false, {});
}

std::string to_resolved_toml(const Config& config) {
  return fmt::format("# csro resolved config, hash {}\n{}", hash_hex(config), to_toml(config));
}

std::uint64_t hash(const Config& config, std::span<const std::string_view> tables) {
  return fnv1a64(canonical(config, true, tables));
}

std::string hash_hex(const Config& config, std::span<const std::string_view> tables) {
  return fmt::format("{:016x}", hash(config, tables));
}

fs::path write_resolved(const Config& config, const fs::path& run_dir) {
  std::error_code ec;
  fs::create_directories(run_dir, ec);
  if (ec) {
    ErrorInfo info;
    info.file = run_dir.string();
    info.message = "cannot create the run directory: " + ec.message();
    info.exit_code = 1;
    throw Error(std::move(info));
  }
  const fs::path path = run_dir / "config.toml";
  write_file_atomic(path, to_resolved_toml(config));
  return path;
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
