// The learners by algo.name. Learners are templates over compile-time sizes, so "by name" means a
// compile-time list of registrations plus a lookup that hands the caller the matching one:
//
//   learners::visit(cfg.algo.name, [&]<class R>(std::type_identity<R>) {
//     using Learner = typename R::template Learner<Dims>;
//     Learner l(R::configure(cfg), seed);
//   });
//
// Adding a learner = a folder engine/learners/<name>/ with its class (the MetaLearner concept of
// learner.hpp) and one registration below: its name, a one-line summary (CLI help, errors), the
// class template, and what it fixes in the config (identity for most).
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "engine/config/schema.hpp"
#include "engine/learners/corro/corro_learner.hpp"
#include "engine/learners/csro/csro_learner.hpp"
#include "engine/learners/offpearl/offpearl_learner.hpp"

namespace csro::learners {

struct CsroRegistration {
  static constexpr std::string_view kName = "csro", kSummary = "CSRO (max-MI + CLUB min-MI)";
  template <class D>
  using Learner = CsroLearner<D>;
  static config::Config configure(config::Config c) { return c; }
};
// FOCAL is CSRO without the min-MI term, whatever algo.use_club says, so the two are compared on
// identical data and seeds (baselines.md section 1).
struct FocalRegistration {
  static constexpr std::string_view kName = "focal", kSummary = "FOCAL (CSRO without CLUB)";
  template <class D>
  using Learner = CsroLearner<D>;
  static config::Config configure(config::Config c) {
    c.algo.use_club = false;
    return c;
  }
};
struct OffPearlRegistration {
  static constexpr std::string_view kName = "offpearl", kSummary = "Offline PEARL";
  template <class D>
  using Learner = OffPearlLearner<D>;
  static config::Config configure(config::Config c) { return c; }
};

struct CorroRegistration {
  static constexpr std::string_view kName = "corro", kSummary = "CORRO (CVAE negatives, InfoNCE)";
  template <class D>
  using Learner = CorroLearner<D>;
  static config::Config configure(config::Config c) { return c; }
};

template <class... R>
struct Registrations {};
using Registered =
    Registrations<CsroRegistration, FocalRegistration, OffPearlRegistration, CorroRegistration>;

// Calls f(std::type_identity<R>{}) for the registration named `name`; false when there is none.
template <class F>
bool visit(std::string_view name, F&& f) {
  return [&]<class... R>(Registrations<R...>) {
    return ((R::kName == name ? (f(std::type_identity<R>{}), true) : false) || ...);
  }(Registered{});
}

// every registered name, in registration order
inline std::vector<std::string> names() {
  return []<class... R>(Registrations<R...>) {
    return std::vector<std::string>{std::string(R::kName)...};
  }(Registered{});
}

// "csro, focal, offpearl", for errors and help
inline std::string known_names() {
  std::string out;
  for (const std::string& n : names()) out += (out.empty() ? "" : ", ") + n;
  return out;
}

}  // namespace csro::learners
