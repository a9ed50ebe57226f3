#include "engine/config/schema.hpp"

#include <fmt/format.h>

#include "engine/learners/registry.hpp"
#include "envs/robots.hpp"

namespace csro::config {
namespace {

std::string bound(double v) {
  return fmt::format("{}", v);
}

std::string int_rule(const IntRange& r) {
  if (r.hi >= kBig) return fmt::format("integer >= {}", r.lo);
  return fmt::format("integer in [{}, {}]", r.lo, r.hi);
}

std::string real_rule(const RealRange& r) {
  if (r.hi >= 1e9) return fmt::format("number {} {}", r.lo_open ? ">" : ">=", bound(r.lo));
  return fmt::format("number in {}{}, {}]", r.lo_open ? "(" : "[", bound(r.lo), bound(r.hi));
}

std::string count(const Length& n, std::string_view what) {
  if (n.min == n.max) return fmt::format("array of {} {}", n.min, what);
  return fmt::format("array of {} to {} {}", n.min, n.max, what);
}

}  // namespace

OneOf env_names() {
  std::vector<std::string> names{""};
  for (const envs::RobotInfo& robot : envs::kRobotInfos) names.emplace_back(robot.name);
  return OneOf(std::move(names));
}

OneOf algo_names() {
  return OneOf(learners::names());
}

std::string Field::expected() const {
  switch (kind) {
    case Kind::int32:
    case Kind::int64:
      return int_rule(ints);
    case Kind::real:
      return real_rule(reals);
    case Kind::boolean:
      return "true or false";
    case Kind::string: {
      if (choices.empty()) return "a string";
      std::string out = "one of ";
      for (std::size_t i = 0; i < choices.size(); ++i)
        out += fmt::format("{}\"{}\"", i == 0 ? "" : ", ", choices[i]);
      return out;
    }
    case Kind::int_list:
      return count(length, "integers") + ", each an " + int_rule(ints);
    case Kind::real_list:
      return count(length, "numbers") + ", each a " + real_rule(reals);
  }
  return "?";
}

Field& FieldList::push(std::string_view name, Kind kind, void* target, Hash h) {
  Field& f = out_.emplace_back();
  f.key = table_ + "." + std::string(name);
  f.kind = kind;
  f.target = target;
  f.hashed = h != Hash::no;
  f.hashed_unless_default = h == Hash::unless_default;
  return f;
}

void FieldList::add(std::string_view name, int& v, IntRange r, Hash h) {
  push(name, Kind::int32, &v, h).ints = r;
}
void FieldList::add(std::string_view name, std::int64_t& v, IntRange r, Hash h) {
  push(name, Kind::int64, &v, h).ints = r;
}
void FieldList::add(std::string_view name, double& v, RealRange r, Hash h) {
  push(name, Kind::real, &v, h).reals = r;
}
void FieldList::add(std::string_view name, bool& v, Hash h) {
  push(name, Kind::boolean, &v, h);
}
void FieldList::add(std::string_view name, std::string& v, OneOf choices, Hash h) {
  push(name, Kind::string, &v, h).choices = std::move(choices.options);
}
void FieldList::add(std::string_view name, std::vector<std::int64_t>& v, Length n, IntRange r,
                    Hash h) {
  Field& f = push(name, Kind::int_list, &v, h);
  f.length = n;
  f.ints = r;
}
void FieldList::add(std::string_view name, std::vector<double>& v, Length n, RealRange r, Hash h) {
  Field& f = push(name, Kind::real_list, &v, h);
  f.length = n;
  f.reals = r;
}

std::vector<Field> fields_of(Config& c) {
  std::vector<Field> out;
  {
    FieldList f(out, "env");
    describe(c.env, f);
  }
  {
    FieldList f(out, "algo");
    describe(c.algo, f);
  }
  {
    FieldList f(out, "corro");
    describe(c.corro, f);
  }
  {
    FieldList f(out, "data");
    describe(c.data, f);
  }
  {
    FieldList f(out, "collect");
    describe(c.collect, f);
  }
  {
    FieldList f(out, "util");
    describe(c.util, f);
  }
  return out;
}

}  // namespace csro::config
