// SPDX-License-Identifier: BSD-3-Clause
// The one CSV reader and the columns shared by the sweep files' writers and the report.
#include "flinq/io/csv.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "report_test_support.hpp"
#include "support/expect_invalid.hpp"

namespace flinq {
namespace {

using namespace flinq::report_testing;
using flinq::testing::ExpectInvalid;

TEST(CsvTest, EveryCommaSeparatesTwoFields) {
  using V = std::vector<std::string>;
  EXPECT_EQ(csv::SplitFields("a,b"), (V{"a", "b"}));
  EXPECT_EQ(csv::SplitFields("a,,b"), (V{"a", "", "b"}));
  // A trailing comma ends with an empty field (the writers' empty last column), for the
  // report and for `flinq merge` alike.
  EXPECT_EQ(csv::SplitFields("a,b,"), (V{"a", "b", ""}));
  EXPECT_EQ(csv::SplitFields(""), (V{""}));
  EXPECT_EQ(csv::HeaderLine(csv::SplitFields("x,,y,")), "x,,y,");
}

TEST(CsvTest, ColumnsAreTheDocumentedOnes) {
  EXPECT_EQ(csv::HeaderLine(csv::SweepColumns()),
            "game,solver,index,eta0,epsilon,status,iterations,solve_time_s,q,success");
  EXPECT_EQ(csv::HeaderLine(csv::MonteCarloColumns(2)),
            "game,solver,index,dpx_0,dpy_0,dtheta_0,dv_0,dpx_1,dpy_1,dtheta_1,dv_1,status,"
            "iterations,solve_time_s,cost_0,cost_1,min_distance_m,success");
  // The fixtures were written with these headers.
  EXPECT_EQ(csv::ReadTable((kFixtures / "toy" / "sweep.csv").string()).header, csv::SweepColumns());
  EXPECT_EQ(csv::ReadTable((kFixtures / "toy_monte_carlo" / "monte_carlo.csv").string()).header,
            csv::MonteCarloColumns(2));
}

TEST(CsvTest, ReadsRowsNamingFileLineAndColumn) {
  FixtureCopy copy(kToy);
  copy.Edit("sweep.csv", "toy,baseline,1,0.18,8.7,converged,88,0.94,0.43,1",
            "\ntoy,baseline,1,0.18,8.7,converged,88,0.94,,1\r");
  const csv::Table table = csv::ReadTable(copy.file("sweep.csv").string());
  std::vector<std::string> where;
  std::vector<double> q;
  csv::ForEachRow(table, {"q", "solver"}, [&](const csv::Row& row) {
    where.push_back(row.where());
    q.push_back(row.NumberOrNan("q"));
  });
  ASSERT_EQ(q.size(), 12u);
  EXPECT_TRUE(std::isnan(q[1]));  // empty: not finite, and '\r' is not part of the last field
  EXPECT_DOUBLE_EQ(q[2], 2.7);
  EXPECT_EQ(where[1], copy.file("sweep.csv").string() + ":4");  // the blank line 3 is skipped
  ExpectInvalid([&] { csv::ForEachRow(table, {"quality"}, [](const csv::Row&) {}); },
                std::vector<std::string>{"sweep.csv:1", "no column \"quality\""});
  copy.Edit("sweep.csv", "0.05,1", "0.05,1,");
  ExpectInvalid(
      [&] {
        csv::ForEachRow(csv::ReadTable(copy.file("sweep.csv").string()), {},
                        [](const csv::Row&) {});
      },
      std::vector<std::string>{"sweep.csv:", "expected 10 fields, got 11"});
  ExpectInvalid([&] { csv::ReadTable((copy.root() / "none.csv").string()); }, "no such file");
}

}  // namespace
}  // namespace flinq
