// The probe's statistics (stages.csv, corro_probe.hpp) against fixtures worked out by hand.
#include <cmath>

#include <doctest/doctest.h>

#include "engine/learners/corro/corro_probe.hpp"

namespace P = csro::learners::corro_probe;

TEST_SUITE("unit") {
  TEST_CASE("corro probe fixture: the negatives' gaps to their query and their spread over u") {
    // S = 1, A = 1: rows [s, a, r, s']. Query (0, 0, r = 1, s' = 2); negatives r~ = 0, 3 and
    // s'~ = 2, 4: |r~ - r| = (1 + 2) / 2 = 1.5, |s'~ - s'| = (0 + 2) / 2 = 1; the sample sd of
    // (0, 3) is 3 / sqrt 2 and of (2, 4) is sqrt 2
    const float queries[] = {0.0f, 0.0f, 1.0f, 2.0f};
    const float negatives[] = {0.0f, 0.0f, 0.0f, 2.0f, 0.0f, 0.0f, 3.0f, 4.0f};
    const P::NegativeGaps g = P::negative_gaps(1, 2, 1, 1, queries, negatives);
    CHECK(g.reward_gap == doctest::Approx(1.5));
    CHECK(g.next_obs_gap == doctest::Approx(1.0));
    CHECK(g.reward_sd == doctest::Approx(3.0 / std::sqrt(2.0)));
    CHECK(g.next_obs_sd == doctest::Approx(std::sqrt(2.0)));
    // negatives that copy their query: no gap, no spread (a decoder that ignores u)
    const float copies[] = {0.0f, 0.0f, 1.0f, 2.0f, 0.0f, 0.0f, 1.0f, 2.0f};
    const P::NegativeGaps c = P::negative_gaps(1, 2, 1, 1, queries, copies);
    CHECK(c.reward_gap == 0.0);
    CHECK(c.reward_sd == 0.0);
  }

  TEST_CASE("corro probe fixture: active dims are the posterior means that vary over the rows") {
    // Z = 2, rows (m_0, m_1, log v_0, log v_1): m_0 = -1, 1, 0 (variance 1 > 0.01) is active,
    // m_1 = 0.05, 0, -0.05 (variance 0.0025) is not; log v plays no part
    const float enc[] = {-1.0f, 0.05f, 5.0f, 5.0f,   1.0f, 0.0f,
                         -5.0f, 5.0f,  0.0f, -0.05f, 0.0f, 0.0f};
    CHECK(P::active_dims(3, 2, enc) == 1);
  }

  TEST_CASE("corro probe fixture: the mean cosine of unit rows") {
    // a_0 = (1, 0) against b_0 = (1, 0), b_1 = (0, 1): (1 + 0) / 2; a_1 = (0, 1) against
    // b_2 = (0, -1), b_3 = (0, 1): (-1 + 1) / 2; the mean over all four is 0.25
    const float a[] = {1.0f, 0.0f, 0.0f, 1.0f};
    const float b[] = {1.0f, 0.0f, 0.0f, 1.0f, 0.0f, -1.0f, 0.0f, 1.0f};
    CHECK(P::mean_cosine(2, 2, 2, a, b) == doctest::Approx(0.25));
    CHECK(P::mean_cosine(1, 1, 2, a, a + 2) == doctest::Approx(0.0));  // a_0 . a_1
  }
}
