#include "engine/report/run_data.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <sstream>
#include <system_error>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "engine/config/config.hpp"
#include "engine/core/csv.hpp"
#include "engine/core/error.hpp"
#include "engine/core/json_text.hpp"
#include "engine/data/hash.hpp"

namespace csro::report {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// what was found, short enough for a one-line message
std::string shown(const json& j) {
  std::string s = j.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}
std::string shown(std::string_view s) {
  std::string out(s.substr(0, std::min<std::size_t>(s.size(), 60)));
  if (s.size() > 60) out.replace(57, 3, "...");
  return out.empty() ? std::string("an empty cell") : "'" + out + "'";
}

[[noreturn]] void bad(const std::string& file, int line, std::string key, std::string expected,
                      std::string found, std::string message = {}) {
  throw Error({.file = file,
               .line = line,
               .key = std::move(key),
               .expected = std::move(expected),
               .found = std::move(found),
               .message = std::move(message)});
}

const json& member(const json& obj, const std::string& key, const std::string& path,
                   const std::string& file, int line) {
  if (!obj.is_object()) bad(file, line, path, "a JSON object", shown(obj));
  const auto it = obj.find(key);
  if (it == obj.end())
    bad(file, line, path.empty() ? key : path + "." + key, "this key", "nothing");
  return *it;
}

std::string key_path(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

double number(const json& obj, const std::string& key, const std::string& path,
              const std::string& file, int line) {
  const json& v = member(obj, key, path, file, line);
  if (!v.is_number() || !std::isfinite(v.get<double>()))
    bad(file, line, key_path(path, key), "a finite number", shown(v));
  return v.get<double>();
}

std::int64_t integer(const json& obj, const std::string& key, const std::string& path,
                     const std::string& file, int line) {
  const json& v = member(obj, key, path, file, line);
  if (!v.is_number_integer()) bad(file, line, key_path(path, key), "an integer", shown(v));
  return v.get<std::int64_t>();
}

std::string str(const json& obj, const std::string& key, const std::string& path,
                const std::string& file, int line) {
  const json& v = member(obj, key, path, file, line);
  if (!v.is_string() || v.get<std::string>().empty())
    bad(file, line, key_path(path, key), "a non-empty string", shown(v));
  return v.get<std::string>();
}

std::vector<double> numbers(const json& v, const std::string& path, const std::string& file,
                            int line) {
  if (!v.is_array()) bad(file, line, path, "an array of numbers", shown(v));
  std::vector<double> out;
  out.reserve(v.size());
  for (const json& x : v) {
    if (!x.is_number() || !std::isfinite(x.get<double>()))
      bad(file, line, path, "an array of finite numbers", shown(x));
    out.push_back(x.get<double>());
  }
  return out;
}

std::vector<std::vector<double>> rows(const json& v, const std::string& path,
                                      const std::string& file, int line) {
  if (!v.is_array()) bad(file, line, path, "an array of observations", shown(v));
  std::vector<std::vector<double>> out;
  for (const json& r : v) {
    out.push_back(numbers(r, path, file, line));
    if (out.back().size() != out.front().size())
      bad(file, line, path, fmt::format("observations of {} numbers each", out.front().size()),
          fmt::format("one of {}", out.back().size()));
  }
  return out;
}

std::string read_text(const fs::path& path, const char* what) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw Error({.file = path.string(),
                 .expected = what,
                 .found = "no such file",
                 .message =
                     "the run directory is incomplete (results.json is written last, when csro run "
                     "finishes)"});
  std::ifstream in(path, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad())
    throw Error({.file = path.string(), .message = "cannot read the file", .exit_code = 1});
  return text;
}

}  // namespace

Results parse_results_json(std::string_view text, const std::string& file) {
  const json j = parse_json(text, file, 0);
  if (!j.is_object()) bad(file, 0, "", "a JSON object (csro run's results)", shown(j));
  Results r;
  r.env = str(j, "env", "", file, 0);
  r.algo = str(j, "algo", "", file, 0);
  r.config_hash = str(j, "config_hash", "", file, 0);
  r.seed = integer(j, "seed", "", file, 0);
  r.iteration = static_cast<int>(integer(j, "iteration", "", file, 0));
  const json& tr = member(j, "test_return", "", file, 0);
  for (int p = 0; p < kNumProtocols; ++p)
    r.test_return[static_cast<std::size_t>(p)] = number(
        tr, std::string(kProtocolNames[static_cast<std::size_t>(p)]), "test_return", file, 0);
  const json& per = member(j, "per_task", "", file, 0);
  if (!per.is_array() || per.empty())
    bad(file, 0, "per_task", "a non-empty array of test tasks", shown(per));
  for (std::size_t i = 0; i < per.size(); ++i) {
    const std::string path = fmt::format("per_task[{}]", i);
    TaskResult t;
    t.task = static_cast<int>(integer(per[i], "task", path, file, 0));
    if (per[i].contains("task_params"))
      t.params = numbers(per[i]["task_params"], path + ".task_params", file, 0);
    for (int p = 0; p < kNumProtocols; ++p)
      t.ret[static_cast<std::size_t>(p)] =
          number(per[i], std::string(kProtocolNames[static_cast<std::size_t>(p)]), path, file, 0);
    r.per_task.push_back(std::move(t));
  }
  r.wall_seconds = number(j, "wall_seconds", "", file, 0);
  if (j.contains("stage_seconds")) {
    const json& st = j["stage_seconds"];
    if (!st.is_object()) bad(file, 0, "stage_seconds", "an object of stage: seconds", shown(st));
    for (const auto& [name, v] : st.items()) {
      if (!v.is_number()) bad(file, 0, "stage_seconds." + name, "a number", shown(v));
      r.stage_seconds.emplace_back(name, v.get<double>());
    }
  }
  if (j.contains("files")) {
    const json& files = j["files"];
    if (!files.is_object()) bad(file, 0, "files", "an object of file name: sha256", shown(files));
    for (const auto& [name, v] : files.items()) {
      const bool known = name == "progress.csv" || name == "eval.jsonl" ||
                         name == "trajectories.jsonl" || name == "latents.jsonl";
      if (!known)
        bad(file, 0, "files", "progress.csv, eval.jsonl, trajectories.jsonl or latents.jsonl",
            name);
      if (!v.is_string() || v.get<std::string>().size() != 64)
        bad(file, 0, "files." + name, "a sha256 in hex", shown(v));
      r.file_sha256.emplace_back(name, v.get<std::string>());
    }
  }
  return r;
}

Curves parse_progress_csv(std::string_view text, const std::string& file) {
  const CsvTable table = parse_csv(text, file);  // rows of the header's width, or an error
  if (table.header.empty())
    bad(file, 1, "", fmt::format("a header row naming the columns (with '{}')", kStepsColumn),
        "an empty file");
  auto column = [&](std::string_view name) {
    const std::size_t c = table.column(name);
    if (c == CsvTable::npos)
      bad(file, table.header_line, std::string(name), "a header row with this column",
          shown(std::string_view(join_csv_fields(table.header))));
    return c;
  };
  const std::size_t steps_col = column(kStepsColumn);
  std::array<std::size_t, kNumProtocols> cols{};
  for (int p = 0; p < kNumProtocols; ++p)
    cols[static_cast<std::size_t>(p)] = column(kProgressColumns[static_cast<std::size_t>(p)]);

  Curves c;
  for (const CsvRow& row : table.rows) {
    const int line = row.line;
    std::int64_t steps = 0;
    const std::string_view s = row.fields[steps_col];
    const auto [sp, sec] = std::from_chars(s.data(), s.data() + s.size(), steps);
    if (sec != std::errc() || sp != s.data() + s.size() || steps < 0)
      bad(file, line, std::string(kStepsColumn), "a non-negative integer", shown(s));
    for (int p = 0; p < kNumProtocols; ++p) {
      const std::string_view v = row.fields[cols[static_cast<std::size_t>(p)]];
      if (v.empty()) continue;  // an iteration without evaluation
      double x = 0;
      const auto [vp, vec] = std::from_chars(v.data(), v.data() + v.size(), x);
      if (vec != std::errc() || vp != v.data() + v.size() || !std::isfinite(x))
        bad(file, line, std::string(kProgressColumns[static_cast<std::size_t>(p)]),
            "a finite number or an empty cell", shown(v));
      c.by_protocol[static_cast<std::size_t>(p)].emplace_back(steps, x);
    }
  }
  for (int p = 0; p < kNumProtocols; ++p)
    if (c.by_protocol[static_cast<std::size_t>(p)].empty())
      bad(file, 0, std::string(kProgressColumns[static_cast<std::size_t>(p)]),
          "at least one evaluated iteration (a non-empty cell)", "none");
  return c;
}

namespace {

// fn(line's json, line number) for every non-empty line of a JSONL stream (a CRLF ending
// tolerated); throws naming `file` when the stream cannot be read.
template <class Fn>
void for_each_json_line(std::istream& in, const std::string& file, Fn fn) {
  std::string text;
  for (int line = 1; std::getline(in, text); ++line) {
    if (!text.empty() && text.back() == '\r') text.pop_back();
    if (!text.empty()) fn(parse_json(text, file, line), line);
  }
  if (in.bad()) throw Error({.file = file, .message = "cannot read the file", .exit_code = 1});
}

}  // namespace

Latents parse_eval_jsonl(std::istream& in, const std::string& file) {
  Latents out;
  // per task slot of out.tasks and protocol: run number -> z
  std::vector<std::array<std::map<std::int64_t, std::vector<double>>, kNumProtocols>> by_run;
  std::size_t dim = 0;
  for_each_json_line(in, file, [&](const json& j, int line) {
    const int iteration = static_cast<int>(integer(j, "iteration", "", file, line));
    if (iteration < out.iteration) return;  // only the last evaluation counts
    if (iteration > out.iteration) {
      out = Latents{iteration, {}};
      by_run.clear();
    }
    const int task = static_cast<int>(integer(j, "task", "", file, line));
    const std::string protocol = str(j, "protocol", "", file, line);
    const auto pit = std::find(kProtocolNames.begin(), kProtocolNames.end(), protocol);
    if (pit == kProtocolNames.end())
      bad(file, line, "protocol", "np_online, offline or prior", shown(j["protocol"]));
    const auto p = static_cast<std::size_t>(pit - kProtocolNames.begin());
    const std::int64_t run = integer(j, "run", "", file, line);
    if (run < 0) bad(file, line, "run", "a run number >= 0", std::to_string(run));
    const json& eps = member(j, "episodes", "", file, line);
    if (!eps.is_array() || eps.empty())
      bad(file, line, "episodes", "a non-empty array of episodes", shown(eps));
    std::vector<double> z =
        numbers(member(eps.back(), "z", "episodes[-1]", file, line), "episodes[-1].z", file, line);
    if (z.empty()) bad(file, line, "episodes[-1].z", "a non-empty latent vector", "[]");
    if (dim == 0) dim = z.size();
    if (z.size() != dim)
      bad(file, line, "episodes[-1].z",
          fmt::format("a latent of {} numbers, as in every line", dim),
          fmt::format("{} numbers", z.size()));
    auto it = std::find_if(out.tasks.begin(), out.tasks.end(),
                           [&](const TaskLatent& t) { return t.task == task; });
    if (it == out.tasks.end()) {
      it = out.tasks.insert(out.tasks.end(), TaskLatent{task, {}, {}, {}});
      by_run.emplace_back();
    }
    by_run[static_cast<std::size_t>(it - out.tasks.begin())][p][run] = std::move(z);
  });
  if (out.tasks.empty())
    bad(file, 0, "",
        "one JSON line per (iteration, task, protocol, run) with np_online and offline runs 0",
        "no such line");
  for (std::size_t i = 0; i < out.tasks.size(); ++i) {
    TaskLatent& t = out.tasks[i];
    for (int p = 0; p < kNumProtocols; ++p)
      for (auto& [run, z] : by_run[i][static_cast<std::size_t>(p)])
        t.runs[static_cast<std::size_t>(p)].push_back(z);
    const auto& np = by_run[i][kNpOnline];
    const auto& off = by_run[i][kOffline];
    if (!np.contains(0) || !off.contains(0))
      bad(file, 0, "",
          fmt::format("np_online and offline run 0 of task {} at iteration {}", t.task,
                      out.iteration),
          !np.contains(0) ? "no np_online line" : "no offline line");
    t.z_np_online = np.at(0);
    t.z_offline = off.at(0);
  }
  return out;
}

Probe parse_latents_jsonl(std::istream& in, const std::string& file) {
  Probe out;
  std::size_t dim = 0;
  for_each_json_line(in, file, [&](const json& j, int line) {
    const int iteration = static_cast<int>(integer(j, "iteration", "", file, line));
    const int task = static_cast<int>(integer(j, "task", "", file, line));
    const std::string source = str(j, "source", "", file, line);
    if (source != "offline" && source != "label")
      bad(file, line, "source", "\"offline\" or \"label\"", shown(j["source"]));
    const json& label_j = member(j, "label", "", file, line);
    std::int64_t label = 0;
    if (source == "offline") {
      if (!label_j.is_null())
        bad(file, line, "label", "null (source \"offline\" draws from every label)",
            shown(label_j));
    } else {
      label = integer(j, "label", "", file, line);
    }
    const std::int64_t rows = integer(j, "rows", "", file, line);
    if (rows < 1) bad(file, line, "rows", "an integer >= 1", std::to_string(rows));
    const json& zj = member(j, "z", "", file, line);
    if (!zj.is_array() || zj.empty())
      bad(file, line, "z", "a non-empty array of draws (arrays of numbers)", shown(zj));
    std::vector<std::vector<double>> draws;
    for (std::size_t k = 0; k < zj.size(); ++k) {
      const std::string path = fmt::format("z[{}]", k);
      draws.push_back(numbers(zj[k], path, file, line));
      if (draws.back().empty()) bad(file, line, path, "a non-empty latent vector", "[]");
      if (dim == 0) dim = draws.back().size();
      if (draws.back().size() != dim)
        bad(file, line, path, fmt::format("a latent of {} numbers, as in every draw", dim),
            fmt::format("{} numbers", draws.back().size()));
    }
    if (iteration < out.iteration) return;  // only the last iteration counts
    if (iteration > out.iteration) out = Probe{iteration, {}};
    auto it = std::find_if(out.tasks.begin(), out.tasks.end(),
                           [&](const TaskDraws& t) { return t.task == task; });
    if (it == out.tasks.end()) it = out.tasks.insert(out.tasks.end(), TaskDraws{task, 0, {}, {}});
    if (source == "offline") {
      it->rows = static_cast<int>(rows);
      it->offline = std::move(draws);
    } else {
      auto lit = std::find_if(it->labels.begin(), it->labels.end(),
                              [&](const LabelDraws& l) { return l.label == label; });
      if (lit == it->labels.end()) lit = it->labels.insert(it->labels.end(), LabelDraws{label, {}});
      lit->z = std::move(draws);
    }
  });
  if (out.tasks.empty())
    bad(file, 0, "", "one JSON line per (test task, source) of the final iteration",
        "no such line");
  for (TaskDraws& t : out.tasks) {
    if (t.offline.empty())
      bad(file, 0, "source",
          fmt::format("an \"offline\" line for task {} at iteration {}", t.task, out.iteration),
          "only \"label\" lines");
    std::sort(t.labels.begin(), t.labels.end(),
              [](const LabelDraws& a, const LabelDraws& b) { return a.label < b.label; });
  }
  return out;
}

RunProfile parse_profile_json(std::string_view text, const std::string& file) {
  const json j = parse_json(text, file, 0);
  if (!j.is_object()) bad(file, 0, "", "a JSON object (csro run's profiling counters)", shown(j));
  const std::int64_t version = integer(j, "version", "", file, 0);
  if (version != 1) bad(file, 0, "version", "1", std::to_string(version));
  RunProfile p;
  const json& enabled = member(j, "enabled", "", file, 0);
  if (!enabled.is_boolean()) bad(file, 0, "enabled", "true or false", shown(enabled));
  p.enabled = enabled.get<bool>();
  auto non_negative = [&](const json& obj, const std::string& key, const std::string& path) {
    const double v = number(obj, key, path, file, 0);
    if (v < 0) bad(file, 0, key_path(path, key), "a number >= 0", shown(obj[key]));
    return v;
  };
  p.wall_seconds = non_negative(j, "wall_seconds", "");
  const std::int64_t threads = integer(j, "threads", "", file, 0);
  if (threads < 1 || threads > 1 << 20)
    bad(file, 0, "threads", "a thread count >= 1", std::to_string(threads));
  p.threads = static_cast<int>(threads);
  p.kernel_variant = str(j, "kernel_variant", "", file, 0);
  const json& counters = member(j, "counters", "", file, 0);
  if (!counters.is_array()) bad(file, 0, "counters", "an array of counters", shown(counters));
  std::set<std::string> names;
  for (std::size_t i = 0; i < counters.size(); ++i) {
    const std::string path = fmt::format("counters[{}]", i);
    ProfileCounter c;
    c.name = str(counters[i], "name", path, file, 0);
    if (!names.insert(c.name).second)
      bad(file, 0, path + ".name", "a counter name not given before", shown(counters[i]["name"]));
    c.calls = integer(counters[i], "calls", path, file, 0);
    if (c.calls < 0) bad(file, 0, path + ".calls", "an integer >= 0", std::to_string(c.calls));
    c.seconds = non_negative(counters[i], "seconds", path);
    c.mean_us = non_negative(counters[i], "mean_us", path);
    c.share = non_negative(counters[i], "share", path);
    p.counters.push_back(std::move(c));
  }
  return p;
}

std::vector<TaskTrace> parse_trajectories_jsonl(std::istream& in, const std::string& file) {
  std::vector<TaskTrace> out;
  for_each_json_line(in, file, [&](const json& j, int line) {
    TaskTrace t;
    t.task = static_cast<int>(integer(j, "task", "", file, line));
    t.params = numbers(member(j, "task_params", "", file, line), "task_params", file, line);
    t.random_steps = static_cast<int>(integer(j, "random_steps", "", file, line));
    t.random_context =
        rows(member(j, "random_context", "", file, line), "random_context", file, line);
    t.policy_context =
        rows(member(j, "policy_context", "", file, line), "policy_context", file, line);
    t.trajectory = rows(member(j, "trajectory", "", file, line), "trajectory", file, line);
    t.ret = number(j, "return", "", file, line);
    t.z = numbers(member(j, "z", "", file, line), "z", file, line);
    out.push_back(std::move(t));
  });
  return out;
}

Run load_run(const fs::path& dir) {
  Run run;
  run.dir = dir;
  const fs::path results = dir / "results.json", progress = dir / "progress.csv",
                 eval = dir / "eval.jsonl", traces = dir / "trajectories.jsonl",
                 config = dir / "config.toml", latents = dir / "latents.jsonl",
                 profile = dir / "profile.json";
  run.results = parse_results_json(
      read_text(results, "the results.json that csro run writes when it finishes"),
      results.string());
  // the files results.json summarises must be the ones it was written with
  for (const auto& [name, sha] : run.results.file_sha256) {
    std::error_code ec;
    const fs::path f = dir / name;
    const std::string found =
        fs::is_regular_file(f, ec) ? sha256_file(f) : std::string("no such file");
    if (found != sha)
      throw Error(
          {.file = f.string(),
           .key = "files." + name + " in " + results.string(),
           .expected = "sha256 " + sha,
           .found = found,
           .message =
               "this is not the file the run finished with (changed, damaged or copied in since)"});
  }
  run.curves = parse_progress_csv(read_text(progress, "progress.csv with one row per iteration"),
                                  progress.string());
  std::error_code ec;
  if (!fs::is_regular_file(eval, ec))
    throw Error({.file = eval.string(),
                 .expected = "eval.jsonl with one line per evaluation run",
                 .found = "no such file"});
  std::ifstream eval_in(eval);
  run.latents = parse_eval_jsonl(eval_in, eval.string());
  if (fs::is_regular_file(traces, ec)) {
    std::ifstream traces_in(traces);
    run.traces = parse_trajectories_jsonl(traces_in, traces.string());
    run.has_traces = !run.traces.empty();
  }
  if (fs::is_regular_file(config, ec)) {
    // the header line names the hash the run was made with: it must be results.json's
    const std::string text = read_text(config, "the resolved config.toml");
    const std::string_view head = "# csro resolved config, hash ";
    const std::string first = text.substr(0, text.find('\n'));
    if (first.rfind(head, 0) == 0 && first.substr(head.size()) != run.results.config_hash)
      throw Error(
          {.file = config.string(),
           .line = 1,
           .key = "hash",
           .expected = run.results.config_hash + " (config_hash in " + results.string() + ")",
           .found = first.substr(head.size()),
           .message = "config.toml and results.json are of different runs"});
    run.config = config::load_text(text, config);
  }
  if (fs::is_regular_file(profile, ec)) {
    run.profile = parse_profile_json(read_text(profile, "profile.json"), profile.string());
    run.has_profile = true;
  }
  if (fs::is_regular_file(latents, ec)) {
    std::ifstream latents_in(latents);
    run.probe = parse_latents_jsonl(latents_in, latents.string());
    run.has_probe = true;
    if (run.probe.iteration != run.latents.iteration)
      throw Error({.file = latents.string(),
                   .key = "iteration",
                   .expected = fmt::format("{}, the last iteration of {}", run.latents.iteration,
                                           eval.string()),
                   .found = std::to_string(run.probe.iteration)});
    for (const TaskLatent& t : run.latents.tasks) {
      const auto it = std::find_if(run.probe.tasks.begin(), run.probe.tasks.end(),
                                   [&](const TaskDraws& d) { return d.task == t.task; });
      if (it == run.probe.tasks.end())
        throw Error({.file = latents.string(),
                     .key = "task",
                     .expected = fmt::format("an \"offline\" line for test task {} (in {})", t.task,
                                             eval.string()),
                     .found = "none"});
      if (it->offline.front().size() != t.z_np_online.size())
        throw Error(
            {.file = latents.string(),
             .key = "z",
             .expected = fmt::format("latents of {} numbers, as in {}", t.z_np_online.size(),
                                     eval.string()),
             .found = fmt::format("{} numbers (task {})", it->offline.front().size(), t.task)});
    }
  }
  return run;
}

bool is_run_dir(const fs::path& dir) {
  std::error_code ec;
  for (const char* name : {"results.json", "progress.csv", "eval.jsonl"})
    if (fs::is_regular_file(dir / name, ec)) return true;
  if (!fs::is_regular_file(dir / "config.toml", ec)) return false;
  std::ifstream in(dir / "config.toml");
  std::string first;
  std::getline(in, first);
  return first.rfind("# csro resolved config", 0) == 0;
}

std::vector<fs::path> find_run_dirs(const std::vector<fs::path>& inputs,
                                    std::vector<fs::path>* unfinished) {
  std::vector<fs::path> out;
  std::set<fs::path> seen;
  auto add = [&](const fs::path& p, std::vector<fs::path>& to) {
    std::error_code ec;
    const fs::path canon = fs::weakly_canonical(p, ec);
    if (seen.insert(ec ? p : canon).second) to.push_back(p);
  };
  for (const fs::path& input : inputs) {
    std::error_code ec;
    if (!fs::is_directory(input, ec))
      throw Error({.file = input.string(),
                   .expected = "a run directory or a directory of run directories",
                   .found = fs::exists(input, ec) ? "a file" : "nothing (no such directory)"});
    if (is_run_dir(input)) {
      add(input, out);
      continue;
    }
    std::vector<fs::path> found;
    fs::recursive_directory_iterator it(input, fs::directory_options::skip_permission_denied, ec),
        end;
    for (; !ec && it != end; it.increment(ec)) {
      if (!it->is_directory(ec) || it->is_symlink(ec)) continue;
      if (is_run_dir(it->path())) {
        found.push_back(it->path());
        it.disable_recursion_pending();  // a run's own subfolders hold no runs
      }
    }
    if (ec)
      throw Error({.file = input.string(),
                   .message = "cannot list the directory: " + ec.message(),
                   .exit_code = 1});
    if (found.empty())
      throw Error(
          {.file = input.string(),
           .expected = "a run directory (with results.json) or directories of runs below it",
           .found = "no run directory"});
    std::sort(found.begin(), found.end());
    for (const fs::path& p : found)
      add(p, unfinished && !fs::is_regular_file(p / "results.json", ec) ? *unfinished : out);
  }
  return out;
}

}  // namespace csro::report
