// check_search_box: the box every optimizer's start() refuses.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>

#include "gainsched/error.hpp"
#include "gainsched/optimizer.hpp"

namespace gs {
namespace {

std::string error_of(const SearchBox& box) {
  try {
    check_search_box(box, "pso");
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(SearchBox, AcceptsAFiniteBox) {
  EXPECT_NO_THROW(check_search_box({{-1, 0}, {1, 0}}, "pso"));
}

TEST(SearchBox, RefusesBadBoxes) {
  EXPECT_EQ(error_of({{}, {}}), "pso: the box needs as many lower as upper bounds, at least one");
  EXPECT_EQ(error_of({{0, 1}, {1}}),
            "pso: the box needs as many lower as upper bounds, at least one");
  EXPECT_EQ(error_of({{0, 2}, {1, 1}}), "pso: bound 1 is [2, 1], expected finite lower <= upper");
  EXPECT_EQ(error_of({{-std::numeric_limits<double>::infinity()}, {1}}),
            "pso: bound 0 is [-inf, 1], expected finite lower <= upper");
}

}  // namespace
}  // namespace gs
