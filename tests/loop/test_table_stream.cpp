// The streamed DCAL table: the planner's TableSource computes exactly the table the in-process
// loop builds, the controller's TableWindow holds a bounded ring of it at the rows' real size and
// returns every row bit for bit, and the plan both ends derive from the QoS profile keeps the
// look-ahead inside the writer's history.
#include <gtest/gtest.h>

#include "loop/table_stream.hpp"
#include "service_fixtures.hpp"

namespace dcalnet {
namespace {

using loop::TableWindow;

void expect_same_row(const TableRow& a, const TableRow& b, std::uint64_t k) {
  // Exact: DCAL's torque must not depend on how the row travelled or was stored.
  ASSERT_EQ(a.t, b.t) << "row " << k;
  ASSERT_EQ(a.xd, b.xd) << "row " << k;
  ASSERT_EQ(a.vd, b.vd) << "row " << k;
  ASSERT_EQ(a.ad, b.ad) << "row " << k;
  ASSERT_EQ(a.Wd, b.Wd) << "row " << k;
}

dds::QosProfile keep_last(int depth) {
  dds::QosProfile q;
  q.history = dds::QosProfile::History::KeepLast;
  q.history_depth = depth;
  return q;
}

TEST(TableSource, RowsAreBitIdenticalToBuildDcalTable) {
  const auto s = test::short_case1(2.5);  // 2500 rows: moves, dwells, the payload ramp not yet
  const auto table = test::table_of(s);
  const loop::TableSource src(s, 300);
  ASSERT_EQ(src.total_rows(), table.rows.size());
  EXPECT_EQ(src.total_chunks(), 9u);  // ceil(2500 / 300)
  EXPECT_EQ(src.table_id(), loop::table_id_for(s));
  dds::TableChunkMsg c;
  std::uint64_t k = 0;
  for (std::uint64_t i = 0; i < src.total_chunks(); ++i) {
    src.chunk(i, c);
    EXPECT_EQ(c.first_row, k);
    EXPECT_EQ(c.total_rows, table.rows.size());
    EXPECT_EQ(loop::check_chunk(c), "");
    for (const auto& row : c.rows) {
      expect_same_row(row, table.rows[k], k);
      ++k;
    }
  }
  EXPECT_EQ(k, table.rows.size());
  EXPECT_EQ(c.rows.size(), 100u);  // the last chunk is the rest
  EXPECT_THROW(src.chunk(src.total_chunks(), c), std::out_of_range);
}

TEST(TableWindow, HoldsARingOfRowsAtTheirRealSizeAndReturnsThemExactly) {
  const auto s = test::short_case1(2.0);
  const auto table = test::table_of(s);
  const loop::TableSource src(s, 100);
  TableWindow w(src.table_id(), 500);  // 5 chunks of 100 rows
  dds::TableChunkMsg c;
  TableRow row;
  for (std::uint64_t i = 0; i < src.total_chunks(); ++i) {
    src.chunk(i, c);
    ASSERT_EQ(w.add(c), TableWindow::Result::Added) << w.last_error();
    // The ring keeps the newest 500 rows.
    EXPECT_EQ(w.end(), (i + 1) * 100);
    EXPECT_EQ(w.begin(), w.end() > 500 ? w.end() - 500 : 0);
    for (std::uint64_t k = w.begin(); k < w.end(); k += 37) {
      w.row(k, row);
      expect_same_row(row, table.rows[k], k);
    }
  }
  // 3n + n·r doubles a row (n = 2, r = 3: 12, 96 B) — not a bounded TableRow's ~1 KB.
  EXPECT_EQ(w.bytes(), 500u * 12u * sizeof(double));
  EXPECT_EQ(w.evicted(), 2000u - 500u);
  EXPECT_EQ(w.gaps(), 0u);
  EXPECT_THROW(w.row(w.begin() - 1, row), std::out_of_range);
}

TEST(TableWindow, ReleasedRowsMakeRoomWithoutEviction) {
  const auto s = test::short_case1(1.0);
  const loop::TableSource src(s, 100);
  TableWindow w(src.table_id(), 300);
  dds::TableChunkMsg c;
  for (std::uint64_t i = 0; i < src.total_chunks(); ++i) {
    src.chunk(i, c);
    ASSERT_EQ(w.add(c), TableWindow::Result::Added);
    w.release_before(w.end() - 150);  // the consumer keeps up: at most 250 rows held
  }
  EXPECT_EQ(w.evicted(), 0u);
  EXPECT_EQ(w.end(), 1000u);
  w.release_before(5000);  // past the end: only the newest row is kept (the nearest for later states)
  EXPECT_EQ(w.begin(), 999u);
  EXPECT_EQ(w.end(), 1000u);
}

// The late joiner's race ("table row 1999 is not in the window", a restarted controller with
// 1000-row chunks): Ready with the history's first chunks, states of the current step arrive
// before the rest of the history. Each state looks its row up, then releases the rows before it:
// a release past the window's end used to empty it, and the next state's "nearest row" (end − 1)
// was outside. Now every such state gets the newest row (counted by the caller), and the window
// goes on as the chunks come.
TEST(TableWindow, StatesAheadOfTheChunksGetTheNearestRowAndNeverAnEmptyWindow) {
  const auto s = test::short_case1(8.0);
  const auto table = test::table_of(s);
  const loop::TableSource src(s, 1000);
  TableWindow w(src.table_id(), 32000);
  dds::TableChunkMsg c;
  for (std::uint64_t i = 0; i < 2; ++i) {  // ready_rows: two chunks
    src.chunk(i, c);
    ASSERT_EQ(w.add(c), TableWindow::Result::Added);
  }
  TableRow row;
  std::uint64_t nearest = 0;
  for (std::uint64_t k = 3500; k < 3510; ++k) {  // the plant is at step 3500
    if (!w.row_or_nearest(k, row)) ++nearest;
    expect_same_row(row, table.rows[1999], 1999);
    w.release_before(k);
  }
  EXPECT_EQ(nearest, 10u);
  EXPECT_TRUE(w.has(1999));
  for (std::uint64_t i = 2; i < 5; ++i) {  // the rest of the history arrives
    src.chunk(i, c);
    ASSERT_EQ(w.add(c), TableWindow::Result::Added) << w.last_error();
  }
  EXPECT_EQ(w.gaps(), 0u);
  ASSERT_TRUE(w.row_or_nearest(3510, row));
  expect_same_row(row, table.rows[3510], 3510);
  w.release_before(3510);
  EXPECT_EQ(w.begin(), 3510u);
  EXPECT_TRUE(w.row_or_nearest(200, row) == false);  // before the window: its first row
  expect_same_row(row, table.rows[3510], 3510);
}

TEST(TableWindow, RepeatsAreIgnoredAndAGapRestartsTheWindow) {
  const auto s = test::short_case1(1.0);
  const auto table = test::table_of(s);
  const loop::TableSource src(s, 100);
  TableWindow w(src.table_id(), 0);  // the whole table
  dds::TableChunkMsg c;
  src.chunk(0, c);
  ASSERT_EQ(w.add(c), TableWindow::Result::Added);
  EXPECT_EQ(w.add(c), TableWindow::Result::Duplicate);
  EXPECT_EQ(w.capacity(), 1000u);
  // A late joiner's first chunk need not be chunk 0; a jump forward is rows that never come.
  src.chunk(3, c);
  ASSERT_EQ(w.add(c), TableWindow::Result::Added);
  EXPECT_EQ(w.gaps(), 1u);
  EXPECT_NE(w.last_error().find("rows 100..299 never arrived"), std::string::npos) << w.last_error();
  EXPECT_EQ(w.begin(), 300u);
  EXPECT_EQ(w.end(), 400u);
  src.chunk(2, c);  // older than the window now
  EXPECT_EQ(w.add(c), TableWindow::Result::Duplicate);
  TableRow row;
  w.row(350, row);
  expect_same_row(row, table.rows[350], 350);
}

TEST(TableWindow, RejectsOtherTablesAndMalformedChunksNamingThem) {
  const auto s = test::short_case1(0.5);
  const loop::TableSource src(s, 100);
  TableWindow w(src.table_id(), 0);
  dds::TableChunkMsg c;
  src.chunk(0, c);
  dds::TableChunkMsg other = c;
  other.table_id = src.table_id() + 1;
  EXPECT_EQ(w.add(other), TableWindow::Result::OtherTable);
  dds::TableChunkMsg bad = c;
  bad.rows[3].xd(0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(w.add(bad), TableWindow::Result::Invalid);
  EXPECT_NE(w.last_error().find("row 3 is not finite"), std::string::npos) << w.last_error();
  ASSERT_EQ(w.add(c), TableWindow::Result::Added);
  src.chunk(1, bad);
  bad.total_rows += 1;  // a different table shape under the same id
  EXPECT_EQ(w.add(bad), TableWindow::Result::Invalid);
  EXPECT_NE(w.last_error().find("differs from the first chunk"), std::string::npos) << w.last_error();
}

TEST(TableStreamPlan, LookAheadStaysInsideTheHistory) {
  // keep-last H: H − 2 chunks ahead of the controller, one in use, one behind (table_stream.hpp).
  const auto p = loop::TableStreamPlan::make(3'600'000, 1000, keep_last(32));
  EXPECT_TRUE(p.streamed());
  EXPECT_EQ(p.total_chunks, 3600u);
  EXPECT_EQ(p.history_chunks, 32u);
  EXPECT_EQ(p.look_ahead_chunks, 30u);
  EXPECT_EQ(p.window_rows(), 32'000u);
  // A table shorter than the look-ahead goes whole.
  const auto small = loop::TableStreamPlan::make(20'000, 1000, keep_last(32));
  EXPECT_FALSE(small.streamed());
  EXPECT_EQ(small.look_ahead_chunks, 20u);
  // keep-all: everything at once, the window holds it all.
  dds::QosProfile all;
  all.history = dds::QosProfile::History::KeepAll;
  const auto whole = loop::TableStreamPlan::make(60'000, 500, all);
  EXPECT_FALSE(whole.streamed());
  EXPECT_EQ(whole.window_rows(), 60'000u);
  // Ready waits for two chunks and at least 2 s of rows from its first row, not the whole window.
  EXPECT_EQ(p.ready_rows(1e-3), 2000u);
  EXPECT_EQ(loop::TableStreamPlan::make(3'600'000, 100, keep_last(32)).ready_rows(1e-3), 2000u);
  EXPECT_EQ(loop::TableStreamPlan::make(3'600'000, 5000, keep_last(32)).ready_rows(1e-3), 10'000u);
  EXPECT_EQ(loop::TableStreamPlan::make(500, 100, keep_last(32)).ready_rows(1e-3), 500u);  // the table
  EXPECT_THROW(loop::TableStreamPlan::make(60'000, 500, keep_last(2)), std::invalid_argument);
  EXPECT_THROW(loop::TableStreamPlan::make(60'000, 0, keep_last(32)), std::invalid_argument);
}

}  // namespace
}  // namespace dcalnet
