#include "nexting/critterbot/crtrlog.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <cstddef>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

using Catch::Matchers::Contains;
using nexting::invalid_input;
using nexting::critterbot::crtrlog;
using nexting::critterbot::crtrlog_options;
using nexting::critterbot::parse_crtrlog;
using nexting::critterbot::read_crtrlog;
using nexting::critterbot::long_gap_policy;
using nexting::critterbot::resample_10hz;
using nexting::critterbot::resample_options;
using nexting::critterbot::resampled_log;
using nexting::critterbot::sensor_count;
using nexting::critterbot::sensor_index;
using nexting::critterbot::sensor_log;
using nexting::critterbot::to_sensors;

namespace {

const std::string data_dir = NEXTING_CRITTERBOT_DATA_DIR;
const std::string wandering_path = data_dir + "/wandering-first-50s.crtrlog";
const std::string unittesting_path = data_dir + "/unittesting01.crtrlog";

// The wandering log is parsed once for all the tests below.
const crtrlog& wandering() {
  static const crtrlog log = read_crtrlog(wandering_path);
  return log;
}
const sensor_log& wandering_sensors() {
  static const sensor_log log = to_sensors(wandering());
  return log;
}

crtrlog parse(const std::string& text, const crtrlog_options& options = {}) {
  std::istringstream in(text);
  return parse_crtrlog(in, "test.crtrlog", options);
}

// The message of the invalid_input that parsing text throws ("" and a failed check if it does not throw).
std::string parse_error(const std::string& text, const crtrlog_options& options = {}) {
  try {
    parse(text, options);
  } catch (const invalid_input& e) {
    return e.what();
  }
  FAIL_CHECK("no invalid_input for input: " << text.substr(0, 80));
  return "";
}

std::size_t col(const crtrlog& log, const char* name) {
  const std::size_t c = log.column_index(name);
  REQUIRE(c != crtrlog::npos);
  return c;
}

Eigen::Index sensor(const char* name) { return static_cast<Eigen::Index>(sensor_index(name)); }

// Invariants every successfully parsed log must satisfy.
void check_invariants(const crtrlog& log, bool skip_malformed) {
  REQUIRE(!log.columns.empty());
  REQUIRE(log.values.size() == log.rows * log.columns.size());
  REQUIRE(log.line_numbers.size() == log.rows);
  std::size_t bad = 0;
  for (double v : log.values) bad += std::isfinite(v) ? 0 : 1;
  for (std::size_t r = 1; r < log.rows; ++r) {
    bad += log.time(r) > log.time(r - 1) ? 0 : 1;
    bad += log.line_numbers[r] > log.line_numbers[r - 1] ? 0 : 1;
  }
  REQUIRE(bad == 0);
  if (!skip_malformed) REQUIRE(log.skipped_lines == 0);
}

}  // namespace

TEST_CASE("crtrlog: the wandering log has 64 columns and 5001 rows with the file's values", "[crtrlog]") {
  const crtrlog& log = wandering();
  CHECK(log.source == wandering_path);
  REQUIRE(log.column_count() == 64);
  CHECK(log.columns[0] == "LocalTime");
  CHECK(log.columns[25] == "RotationVel");
  CHECK(log.columns[63] == "optionIndex");
  REQUIRE(log.rows == 5001);
  CHECK(log.values.size() == 5001u * 64u);
  CHECK(log.skipped_lines == 0);
  CHECK(log.skip_reasons.empty());
  CHECK(log.line_numbers.front() == 2);
  CHECK(log.line_numbers[100] == 102);
  CHECK(log.line_numbers.back() == 5002);

  // Row 0: all -1 apart from its time and optionIndex (14).
  CHECK(log.time(0) == 1286293951252.0);
  std::size_t not_minus_one = 0;
  for (std::size_t c = 1; c < 63; ++c) not_minus_one += log.at(0, c) == -1.0 ? 0 : 1;
  CHECK(not_minus_one == 0);
  CHECK(log.at(0, 63) == 14.0);

  // Row 100 (file line 102), read off the file.
  CHECK(log.time(100) == 1286293952204.0);
  CHECK(log.at(100, col(log, "RotationVel")) == 273.0);
  CHECK(log.at(100, col(log, "IRDistance3")) == 7.0);
  CHECK(log.at(100, col(log, "Thermal5")) == 14815.0);
  CHECK(log.at(100, col(log, "AccelZ")) == 317.0);
  CHECK(log.at(100, col(log, "MotorCommand1")) == 20.0);
  // The last row.
  CHECK(log.time(5000) == 1286294001107.0);
  CHECK(log.at(5000, col(log, "IRDistance3")) == 103.0);
  CHECK(log.at(5000, col(log, "MotorCommand1")) == -20.0);

  check_invariants(log, false);  // times strictly increasing, all finite
}

TEST_CASE("crtrlog: the wandering log maps to the 53 sensors, first row missing", "[crtrlog]") {
  const crtrlog& log = wandering();
  const sensor_log& s = wandering_sensors();
  REQUIRE(s.values.rows() == 5001);
  REQUIRE(s.values.cols() == static_cast<Eigen::Index>(sensor_count));
  REQUIRE(s.times.size() == 5001);
  CHECK(s.times[0] == log.time(0));
  CHECK(s.times[5000] == log.time(5000));

  // The all -1 first row is missing in every sensor, and nothing else is.
  CHECK(s.values.row(0).array().isNaN().all());
  for (std::size_t k = 0; k < sensor_count; ++k) {
    INFO("sensor " << nexting::critterbot::sensors()[k].name);
    CHECK(s.missing[k] == 1);
  }
  std::size_t nan_after_first_second = 0, rows_after_first_second = 0;
  for (Eigen::Index r = 0; r < s.values.rows(); ++r) {
    if (s.times[r] < s.times[0] + 1000.0) continue;
    ++rows_after_first_second;
    nan_after_first_second += static_cast<std::size_t>(s.values.row(r).array().isNaN().count());
  }
  CHECK(rows_after_first_second == 4896);
  CHECK(nan_after_first_second == 0);
  CHECK_FALSE(s.values.bottomRows(5000).array().isNaN().any());

  // MonitorState is 0 after the first row, so the overheating flag is 0.
  const Eigen::Index flag = sensor("OverheatingFlag");
  CHECK((s.values.col(flag).tail(5000).array() == 0.0).all());

  // The same values as the raw row, through each sensor's log column.
  CHECK(s.values(100, sensor("RotationalVelocity")) == 273.0);
  CHECK(s.values(100, sensor("IRDistance3")) == 7.0);
  CHECK(s.values(100, sensor("Thermal5")) == 14815.0);
  CHECK(s.values(100, sensor("AccelZ")) == 317.0);
  CHECK(s.values(100, sensor("MotorVoltage1")) == 20.0);
  CHECK(s.values(5000, sensor("MotorVoltage1")) == -20.0);
  std::size_t mismatches = 0;
  for (std::size_t k = 0; k < sensor_count; ++k) {
    if (k == nexting::critterbot::index::overheating_flag) continue;
    const std::size_t c = log.column_index(nexting::critterbot::sensors()[k].log_column);
    for (std::size_t r = 1; r < log.rows; ++r)
      mismatches +=
          s.values(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(k)) == log.at(r, c) ? 0 : 1;
  }
  CHECK(mismatches == 0);
}

TEST_CASE("crtrlog: the wandering log resamples to 499 samples of 100 ms, last value in each bin",
          "[crtrlog]") {
  const crtrlog& log = wandering();
  const sensor_log& s = wandering_sensors();
  const resampled_log out = resample_10hz(s);
  // (1286294001107 - 1286293951252) / 100 = 498.55 → bins 0..498.
  const double t0 = 1286293951252.0;
  REQUIRE(out.times.size() == 499);
  REQUIRE(out.values.rows() == 499);
  REQUIRE(out.values.cols() == static_cast<Eigen::Index>(sensor_count));
  std::size_t off_grid = 0;
  for (Eigen::Index k = 0; k < out.times.size(); ++k) off_grid += out.times[k] == t0 + 100.0 * k ? 0 : 1;
  CHECK(off_grid == 0);
  CHECK(out.times[1] - out.times[0] == 100.0);
  CHECK(out.empty_bins == 0);
  for (std::size_t k = 0; k < sensor_count; ++k) CHECK(out.held[k] == 0);
  CHECK_FALSE(out.values.array().isNaN().any());

  // Bin 123 = [t0 + 12300, t0 + 12400) holds rows 1238..1247; its last row (time t0 + 12392) wins, not the
  // first (IRDistance3 72, AccelX 62) nor the mean.
  CHECK(log.time(1237) < t0 + 12300.0);
  CHECK(log.time(1238) == t0 + 12304.0);
  CHECK(log.time(1247) == t0 + 12392.0);
  CHECK(log.time(1248) >= t0 + 12400.0);
  CHECK(out.values(123, sensor("IRDistance3")) == 5.0);
  CHECK(out.values(123, sensor("AccelX")) == 41.0);
  CHECK(out.values(123, sensor("Light2")) == 148.0);
  CHECK(out.values(123, sensor("Thermal5")) == 14848.0);

  // Every sample equals the last raw row of its bin (no bin is empty and only row 0 is missing).
  std::size_t mismatches = 0;
  Eigen::Index r = 0;
  for (Eigen::Index k = 0; k < out.values.rows(); ++k) {
    while (r + 1 < s.times.size() && s.times[r + 1] < t0 + 100.0 * (k + 1)) ++r;
    mismatches += out.values.row(k) == s.values.row(r) ? 0 : 1;
  }
  CHECK(mismatches == 0);

  // The crtrlog overload is the same as going through to_sensors.
  CHECK(resample_10hz(log).values == out.values);
}

TEST_CASE("crtrlog: resampling holds values through empty bins and missing readings", "[crtrlog]") {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  sensor_log s;
  s.times.resize(6);
  s.times << 1000, 1030, 1099, 1100, 1250, 1460;  // bins 0, 0, 0, 1, 2, 4; bin 3 empty
  s.values = Eigen::MatrixXd::Constant(6, static_cast<Eigen::Index>(sensor_count), nan);
  s.values.col(0) << 1, 2, 3, 4, 5, 6;
  s.values.col(1) << nan, nan, nan, nan, 7, nan;
  s.values.col(2) << 1, 2, nan, nan, nan, 8;
  const resampled_log out = resample_10hz(s);
  REQUIRE(out.times.size() == 5);
  CHECK(out.times[0] == 1000.0);
  CHECK(out.times[4] == 1400.0);
  CHECK(out.empty_bins == 1);

  Eigen::VectorXd expected0(5), expected2(5);
  expected0 << 3, 4, 5, 5, 6;  // last in bin 0 is 3; bin 3 holds 5
  expected2 << 2, 2, 2, 2, 8;  // the NaN of row 2 does not override 2
  CHECK(out.values.col(0) == expected0);
  CHECK(out.values.col(2) == expected2);
  CHECK(std::isnan(out.values(0, 1)));
  CHECK(std::isnan(out.values(1, 1)));
  CHECK(out.values(2, 1) == 7.0);
  CHECK(out.values(3, 1) == 7.0);
  CHECK(out.values(4, 1) == 7.0);
  CHECK(out.values.col(3).array().isNaN().all());
  CHECK(out.held[0] == 1);
  CHECK(out.held[1] == 4);
  CHECK(out.held[2] == 3);
  CHECK(out.held[3] == 5);

  SECTION("an empty log gives no samples") {
    sensor_log empty;
    empty.values.resize(0, static_cast<Eigen::Index>(sensor_count));
    const resampled_log none = resample_10hz(empty);
    CHECK(none.times.size() == 0);
    CHECK(none.values.rows() == 0);
    CHECK(none.values.cols() == static_cast<Eigen::Index>(sensor_count));
  }
  SECTION("bad inputs throw") {
    sensor_log bad = s;
    bad.times[3] = 1099;
    CHECK_THROWS_WITH(resample_10hz(bad), Contains("not after"));
    bad = s;
    bad.times[5] = 1e15;
    CHECK_THROWS_WITH(resample_10hz(bad), Contains("gap of"));
    CHECK_THROWS_AS(resample_10hz(s, 4), invalid_input);
    CHECK(resample_10hz(s, 5).times.size() == 5);
    bad = s;
    bad.values.resize(6, 3);
    CHECK_THROWS_AS(resample_10hz(bad), invalid_input);
  }
}

TEST_CASE("crtrlog: a long gap is an error naming its line, or held and cut short", "[crtrlog]") {
  sensor_log s;
  s.source = "gap.crtrlog";
  s.times.resize(6);
  s.times << 1000, 1100, 1200, 999001200, 999001300, 999001400;  // a gap of 999,000,000 ms after the third row
  s.values = Eigen::MatrixXd::Zero(6, static_cast<Eigen::Index>(sensor_count));
  s.values.col(0) << 1, 2, 3, 4, 5, 6;
  s.line_numbers = {2, 3, 4, 6, 7, 8};
  CHECK_THROWS_WITH(resample_10hz(s), Contains("gap.crtrlog:6: a gap of 999000000 ms after line 4") &&
                                          Contains("longer than 1000 ms") && Contains("hold"));
  s.line_numbers.clear();  // without line numbers, the row is named
  CHECK_THROWS_WITH(resample_10hz(s), Contains("gap.crtrlog: row 3: a gap of 999000000 ms after row 2"));

  resample_options hold;
  hold.long_gaps = long_gap_policy::hold;
  const resampled_log out = resample_10hz(s, hold);
  // The gap is cut to 1000 ms: nine held samples between 1200 and the row after the gap, not ten million.
  REQUIRE(out.times.size() == 15);
  CHECK(out.long_gaps == 1);
  CHECK(out.cut_ms == 999000000.0 - 1000.0);
  CHECK(out.empty_bins == 9);
  CHECK(out.times[2] == 1200.0);
  CHECK(out.times[3] == 1300.0);
  CHECK(out.times[12] == 999001200.0);  // true times after the gap
  CHECK(out.times[14] - out.times[12] == 200.0);
  Eigen::VectorXd expected(15);
  expected << 1, 2, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3, 4, 5, 6;
  CHECK(out.values.col(0) == expected);

  // A gap of exactly the limit is an ordinary gap, and the limit can be set.
  s.times << 1000, 1100, 1200, 2200, 2300, 2400;
  CHECK(resample_10hz(s).long_gaps == 0);
  resample_options tight;
  tight.max_gap_ms = 500;
  CHECK_THROWS_WITH(resample_10hz(s, tight), Contains("longer than 500 ms"));
  tight.max_gap_ms = 50;
  CHECK_THROWS_WITH(resample_10hz(s, tight), Contains("max_gap_ms"));
}

TEST_CASE("crtrlog: unittesting01 parses generically but has no sensor columns", "[crtrlog]") {
  const crtrlog log = read_crtrlog(unittesting_path);
  CHECK(log.columns == std::vector<std::string>{"Time", "Command1", "Data1", "Command2", "Data2", "Data3"});
  REQUIRE(log.rows == 5);
  const std::vector<double> expected = {22000, 1, 2, 3,     4, 5, 22010, 2, 2, 3,     4, 5, 22020, 1, 2,
                                        3,     4, 5, 22030, 2, 2, 3,     4, 5, 22040, 3, 2, 3,     4, 5};
  CHECK(log.values == expected);
  CHECK(log.line_numbers == std::vector<std::size_t>{2, 3, 4, 5, 6});
  CHECK_THROWS_AS(to_sensors(log), invalid_input);
  CHECK_THROWS_WITH(to_sensors(log),
                    Contains("unittesting01.crtrlog") && Contains("no column 'IRDistance0'"));
}

TEST_CASE("crtrlog: headers with and without '#'", "[crtrlog]") {
  CHECK(parse("Time A B\n1 2 3\n").columns == std::vector<std::string>{"Time", "A", "B"});
  CHECK(parse("# Time A B\n1 2 3\n").columns == std::vector<std::string>{"Time", "A", "B"});
  CHECK(parse("#Time A\n1 2\n").columns == std::vector<std::string>{"Time", "A"});
  // Header only: valid, no rows.
  const crtrlog header_only = parse("# Time A B\n");
  CHECK(header_only.column_count() == 3);
  CHECK(header_only.rows == 0);
  CHECK(header_only.values.empty());
  CHECK(parse("Time A B").rows == 0);  // no newline either

  // A missing column is named when mapping to sensors: the first one in sensors() order.
  std::string header = "LocalTime";
  for (const auto& info : nexting::critterbot::sensors())
    if (info.log_column != "Light2") header += " " + std::string(info.log_column);
  const crtrlog no_light2 = parse(header + "\n");
  CHECK_THROWS_WITH(to_sensors(no_light2), Contains("test.crtrlog") && Contains("no column 'Light2'"));
  const sensor_log empty = to_sensors(parse(header + " Light2\n"));
  CHECK(empty.values.rows() == 0);
  CHECK(empty.values.cols() == static_cast<Eigen::Index>(sensor_count));
}

TEST_CASE("crtrlog: the missing-value rule and the overheating bit", "[crtrlog]") {
  // Columns in sensors() order after the time; -1 everywhere, then per-row overrides.
  std::string header = "LocalTime";
  for (const auto& info : nexting::critterbot::sensors()) header += " " + std::string(info.log_column);
  const auto row = [](double time, double ir0, double rot, double monitor) {
    std::string line = std::to_string(static_cast<long long>(time));
    for (std::size_t k = 0; k < sensor_count; ++k) {
      double v = -1;
      if (k == 0) v = ir0;
      if (k == 30) v = rot;
      if (k == 49) v = monitor;
      std::ostringstream field;
      field << v;
      line += " " + field.str();
    }
    return line + "\n";
  };
  const crtrlog log = parse(header + "\n" + row(0, -1, -1, -1) + row(10, 5, -1, 2) + row(20, -1, 3, 3) +
                            row(30, 7, -1, -1) + row(40, 8, -1, 1));
  const sensor_log s = to_sensors(log);
  REQUIRE(s.values.rows() == 5);
  // IRDistance0 (cannot be negative): every -1 is missing.
  CHECK(std::isnan(s.values(0, 0)));
  CHECK(s.values(1, 0) == 5.0);
  CHECK(std::isnan(s.values(2, 0)));
  CHECK(s.values(3, 0) == 7.0);
  CHECK(s.missing[0] == 2);
  // RotationalVelocity (signed): only the leading run of -1 is missing.
  CHECK(std::isnan(s.values(0, 30)));
  CHECK(std::isnan(s.values(1, 30)));
  CHECK(s.values(2, 30) == 3.0);
  CHECK(s.values(3, 30) == -1.0);
  CHECK(s.values(4, 30) == -1.0);
  CHECK(s.missing[30] == 2);
  // OverheatingFlag = bit 0x1 of MonitorState (2 → 0, 3 → 1, 1 → 1); -1 is missing.
  CHECK(std::isnan(s.values(0, 49)));
  CHECK(s.values(1, 49) == 0.0);
  CHECK(s.values(2, 49) == 1.0);
  CHECK(std::isnan(s.values(3, 49)));
  CHECK(s.values(4, 49) == 1.0);
  CHECK(s.missing[49] == 2);
  // A signed column that is -1 throughout is missing throughout.
  CHECK(s.values.col(31 + 3).array().isNaN().all());  // AccelX
  CHECK(s.missing[34] == 5);

  const crtrlog fractional = parse(header + "\n" + row(0, 1, 1, 0) + row(10, 1, 1, 2.5));
  CHECK_THROWS_WITH(to_sensors(fractional), Contains("test.crtrlog:3") && Contains("MonitorState"));
}

TEST_CASE("crtrlog: tolerated whitespace, CRLF and blank lines at the end", "[crtrlog]") {
  const crtrlog log = parse("Time A  \r\n1 2  \r\n 2\t3\t\r\n\r\n\n   \n");
  REQUIRE(log.rows == 2);
  CHECK(log.values == std::vector<double>{1, 2, 2, 3});
  CHECK(parse("Time A\n1 2\n2 3").values == std::vector<double>{1, 2, 2, 3});  // no final newline
  // Accepted number syntax.
  const crtrlog numbers = parse("T a b c d e f\n1 -1.0 1.5E3 +2 .5 5. -2e-1\n");
  CHECK(numbers.values == std::vector<double>{1, -1, 1500, 2, 0.5, 5, -0.2});
}

TEST_CASE("crtrlog: malformed inputs throw naming the file and line", "[crtrlog]") {
  CHECK_THAT(parse_error(""), Contains("test.crtrlog:1:") && Contains("missing header"));
  CHECK_THAT(parse_error("\n  \n\r\n"), Contains("test.crtrlog:1:") && Contains("missing header"));
  CHECK_THAT(parse_error("1 2 3\n4 5 6\n"), Contains("test.crtrlog:1:") && Contains("missing header"));
  CHECK_THAT(parse_error("#\n1 2\n"), Contains("test.crtrlog:1:") && Contains("missing header"));
  CHECK_THAT(parse_error("Time A B A\n"),
             Contains("test.crtrlog:1:") && Contains("duplicate column name 'A'"));
  CHECK_THAT(parse_error("Time \x01\x02\n"), Contains("test.crtrlog:1:") && Contains("\\x01\\x02"));

  const std::string head = "Time A B\n1 2 3\n";
  CHECK_THAT(parse_error(head + "2 5\n3 4 5\n"), Contains("test.crtrlog:3: expected 3 values, got 2"));
  CHECK_THAT(parse_error(head + "2 5 6 7\n"), Contains("test.crtrlog:3: expected 3 values, got 4"));
  CHECK_THAT(parse_error(head + "2 5 6\n3 x1 6\n"),
             Contains("test.crtrlog:4:") && Contains("field 2 (A) 'x1' is not a number"));
  CHECK_THAT(parse_error(head + "2 5 6\n3 4"),
             Contains("test.crtrlog:4: expected 3 values, got 2") && Contains("truncated"));
  CHECK_THAT(parse_error(head + "2 NaN 6\n"), Contains("test.crtrlog:3:") && Contains("not finite"));
  CHECK_THAT(parse_error(head + "2 5 -Infinity\n"), Contains("test.crtrlog:3:") && Contains("not finite"));
  CHECK_THAT(parse_error(head + "inf 5 6\n"), Contains("test.crtrlog:3:") && Contains("not finite"));
  CHECK_THAT(parse_error(head + "2 1e999 6\n"), Contains("test.crtrlog:3:") && Contains("out of the range"));
  for (const char* junk : {"1e", "--1", "0x10", "1,5", "1.2.3", ".", "e5", "1e+", "+"})
    CHECK_THAT(parse_error(head + "2 " + junk + " 6\n"),
               Contains("test.crtrlog:3:") && Contains("not a number"));
  CHECK_THAT(parse_error(head + "2 \x01\xff 6\n"), Contains("test.crtrlog:3:") && Contains("'\\x01\\xff'"));
  CHECK_THAT(parse_error(head + "5 5 6\n4 5 6\n"),
             Contains("test.crtrlog:4: time 4 is not after the previous row's time 5"));
  CHECK_THAT(parse_error(head + "1 5 6\n"), Contains("test.crtrlog:3: time 1 is not after"));
  CHECK_THAT(parse_error(head + "\n2 5 6\n"), Contains("test.crtrlog:3: blank line"));
  CHECK_THAT(parse_error("\nTime A\n"), Contains("test.crtrlog:1: blank line"));

  // Huge lines are cut at max_line_length and reported, not kept.
  std::string huge = head;
  for (int i = 0; i < 600000; ++i) huge += "1 ";
  huge += "\n";
  CHECK_THAT(parse_error(huge), Contains("test.crtrlog:3: line longer than 1048576 bytes"));
  crtrlog_options small;
  small.max_line_length = 8;
  CHECK_THAT(parse_error(head + "2 5 6\n3 444444 6\n", small),
             Contains("test.crtrlog:4: line longer than 8"));
  CHECK_THAT(parse_error("Time A B C D\n", small), Contains("test.crtrlog:1: header line longer than 8"));

  // A file that cannot be opened names the path.
  const std::string missing = data_dir + "/no-such-file.crtrlog";
  CHECK_THROWS_WITH(read_crtrlog(missing), Contains(missing) && Contains("cannot open"));
  // A folder opens but cannot be read: an invalid_input naming it.
  CHECK_THROWS_AS(read_crtrlog(data_dir), invalid_input);
  CHECK_THROWS_WITH(read_crtrlog(data_dir), Contains(data_dir) && Contains("read error"));
}

namespace {
// An endless input (like /dev/zero): `fill` bytes forever after `prefix`; counts what the parser took.
class endless_buffer : public std::streambuf {
 public:
  endless_buffer(std::string prefix, char fill) : prefix_(std::move(prefix)), chunk_(4096, fill) {}
  std::size_t taken() const { return taken_; }

 protected:
  int_type underflow() override {
    if (taken_ > (std::size_t{64} << 20)) return traits_type::eof();  // a bound for the test itself
    std::string& next = taken_ < prefix_.size() ? prefix_ : chunk_;
    setg(next.data(), next.data(), next.data() + next.size());
    taken_ += next.size();
    return traits_type::to_int_type(next[0]);
  }

 private:
  std::string prefix_, chunk_;
  std::size_t taken_ = 0;
};
}  // namespace

TEST_CASE("crtrlog: a line without an end stops at the length bound, naming the line", "[crtrlog]") {
  for (const bool skip_malformed : {false, true}) {
    crtrlog_options options;
    options.skip_malformed = skip_malformed;
    endless_buffer zeros("", '\0');
    std::istream header(&zeros);
    CHECK_THROWS_WITH(parse_crtrlog(header, "zero", options),
                      Contains("zero:1: header line longer than 1048576 bytes"));
    CHECK(zeros.taken() < (std::size_t{2} << 20));
    endless_buffer digits("Time A\n1 2\n", '7');
    std::istream row(&digits);
    CHECK_THROWS_WITH(parse_crtrlog(row, "digits", options), Contains("digits:3: line longer than 1048576 bytes"));
    CHECK(digits.taken() < (std::size_t{2} << 20));
  }
}

TEST_CASE("crtrlog: skip_malformed keeps the good rows and counts the bad lines", "[crtrlog]") {
  crtrlog_options skip;
  skip.skip_malformed = true;
  const std::string text =
      "# Time A B\n"  // 1
      "10 1 2\n"      // 2 good
      "20 3\n"        // 3 short
      "20 3 4\n"      // 4 good
      "30 x 4\n"      // 5 not a number
      "\n"            // 6 blank before more data
      "5 5 6\n"       // 7 decreasing time (before the rows around it)
      "20 5 6\n"      // 8 equal to the last kept time
      "40 NaN 6\n"    // 9 NaN
      "50 7 8\r\n"    // 10 good
      "60 9";         // 11 truncated
  const crtrlog log = parse(text, skip);
  REQUIRE(log.rows == 3);
  CHECK(log.values == std::vector<double>{10, 1, 2, 20, 3, 4, 50, 7, 8});
  CHECK(log.line_numbers == std::vector<std::size_t>{2, 4, 10});
  CHECK(log.skipped_lines == 7);
  REQUIRE(log.skip_reasons.size() == 7);
  CHECK_THAT(log.skip_reasons[0], Contains("test.crtrlog:3: expected 3 values, got 2"));
  CHECK_THAT(log.skip_reasons[1], Contains("test.crtrlog:5:") && Contains("not a number"));
  CHECK_THAT(log.skip_reasons[2], Contains("test.crtrlog:6: blank line"));
  CHECK_THAT(log.skip_reasons[3], Contains("test.crtrlog:7: time 5 is not after"));
  CHECK_THAT(log.skip_reasons[4], Contains("test.crtrlog:8: time 20 is not after"));
  CHECK_THAT(log.skip_reasons[5], Contains("test.crtrlog:9:") && Contains("not finite"));
  CHECK_THAT(log.skip_reasons[6], Contains("test.crtrlog:11:") && Contains("truncated"));

  skip.max_skip_reasons = 2;
  const crtrlog few = parse(text, skip);
  CHECK(few.skipped_lines == 7);
  CHECK(few.skip_reasons.size() == 2);
  CHECK(few.values == log.values);

  // Header problems are not skippable.
  CHECK_THAT(parse_error("", skip), Contains("missing header"));
  CHECK_THAT(parse_error("1 2\n3 4\n", skip), Contains("missing header"));
  // Without skipping, the same text stops at its first bad line.
  CHECK_THAT(parse_error(text), Contains("test.crtrlog:3:"));
}

TEST_CASE("crtrlog: a time-stamp outlier is the one line skipped or reported", "[crtrlog]") {
  crtrlog_options skip;
  skip.skip_malformed = true;
  // Rows at these times, lines 2, 3, ... after the header.
  const auto text = [](std::vector<double> times) {
    std::ostringstream out;
    out.precision(17);
    out << "Time A\n";
    for (double t : times) out << t << " 1\n";
    return out.str();
  };
  const auto times = [](const crtrlog& log) {
    std::vector<double> t;
    for (std::size_t r = 0; r < log.rows; ++r) t.push_back(log.time(r));
    return t;
  };

  SECTION("a row far ahead, then the sequence goes on: that row is the outlier") {
    const std::string log = text({10, 20, 1000020, 30, 40, 50});
    CHECK_THAT(parse_error(log), Contains("test.crtrlog:4: time 1000020 is out of line"));
    const crtrlog kept = parse(log, skip);
    CHECK(times(kept) == std::vector<double>{10, 20, 30, 40, 50});
    CHECK(kept.line_numbers == std::vector<std::size_t>{2, 3, 5, 6, 7});
    REQUIRE(kept.skipped_lines == 1);
    CHECK_THAT(kept.skip_reasons[0], Contains("test.crtrlog:4:"));
  }
  SECTION("the first row far ahead") {
    const crtrlog kept = parse(text({1000000, 10, 20, 30}), skip);
    CHECK(times(kept) == std::vector<double>{10, 20, 30});
    CHECK(kept.skipped_lines == 1);
    CHECK_THAT(parse_error(text({1000000, 10, 20, 30})), Contains("test.crtrlog:2:"));
  }
  SECTION("a row that goes back is the outlier when the next row goes on after the one before it") {
    CHECK(times(parse(text({10, 20, 30, 5, 40}), skip)) == std::vector<double>{10, 20, 30, 40});
    CHECK_THAT(parse_error(text({10, 20, 30, 5, 40})), Contains("test.crtrlog:5: time 5 is not after"));
    // 25 fits between 20 and 30: dropping 25 leaves the more regular steps (10, 10) than dropping 30 (5, 15).
    CHECK(times(parse(text({10, 20, 30, 25, 40, 50}), skip)) == std::vector<double>{10, 20, 30, 40, 50});
    CHECK_THAT(parse_error(text({10, 20, 30, 25, 40, 50})), Contains("test.crtrlog:5: time 25 is not after"));
    // A repeated time: the second row is dropped. At the end of the file the last row is the one dropped.
    CHECK(times(parse(text({10, 20, 20, 30}), skip)) == std::vector<double>{10, 20, 30});
    CHECK(times(parse(text({10, 20, 30, 25}), skip)) == std::vector<double>{10, 20, 30});
  }
  SECTION("two bad rows are two lines") {
    const crtrlog kept = parse(text({10, 20, 1000020, 15, 30, 40}), skip);
    CHECK(times(kept) == std::vector<double>{10, 20, 30, 40});
    CHECK(kept.skipped_lines == 2);
  }
  SECTION("a clock that goes back for good is an error, not lines to skip") {
    std::vector<double> t{100000, 100010, 100020};
    for (int k = 0; k < 150; ++k) t.push_back(10.0 * k);
    CHECK_THAT(parse_error(text(t), skip),
               Contains("test.crtrlog:5: the time goes back") && Contains("100 rows later"));
    skip.max_out_of_order_rows = 1000;
    CHECK(parse(text(t), skip).rows == 3);
  }
}

TEST_CASE("crtrlog: random and mutated bytes parse or throw invalid_input, never crash", "[crtrlog]") {
  // A base with every sensor column, so mapping and resampling run on the mutants too.
  std::string base;
  {
    std::ifstream file(wandering_path, std::ios::binary);
    std::string line;
    for (int i = 0; i < 12 && std::getline(file, line); ++i) base += line + "\n";
    REQUIRE(base.size() > 4000);
  }
  std::mt19937 rng(20240611u);
  std::uniform_int_distribution<int> byte(0, 255);
  const std::string alphabet = "0123456789 .-+eE\n\r\t#naNIf";
  std::size_t parsed = 0, rejected = 0, mapped = 0;
  for (int trial = 0; trial < 400; ++trial) {
    std::string text;
    if (trial % 4 == 0) {  // pure random bytes
      const int length = std::uniform_int_distribution<int>(0, 300)(rng);
      for (int i = 0; i < length; ++i) text += static_cast<char>(byte(rng));
    } else if (trial % 4 == 1) {  // random number-like characters after a small header
      text = "Time A B\n";
      const int length = std::uniform_int_distribution<int>(0, 300)(rng);
      for (int i = 0; i < length; ++i)
        text += alphabet[std::uniform_int_distribution<std::size_t>(0, alphabet.size() - 1)(rng)];
    } else {  // a few mutations of the real log's first lines, maybe truncated
      text = base;
      const int edits = std::uniform_int_distribution<int>(1, 6)(rng);
      for (int e = 0; e < edits; ++e) {
        const std::size_t at = std::uniform_int_distribution<std::size_t>(0, text.size() - 1)(rng);
        const int kind = std::uniform_int_distribution<int>(0, 3)(rng);
        const char c =
            (byte(rng) & 1)
                ? static_cast<char>(byte(rng))
                : alphabet[std::uniform_int_distribution<std::size_t>(0, alphabet.size() - 1)(rng)];
        if (kind == 0) text[at] = c;
        if (kind == 1) text.insert(text.begin() + static_cast<std::ptrdiff_t>(at), c);
        if (kind == 2) text.erase(at, 1);
        if (kind == 3 && text.size() > 1) text.resize(at + 1);
      }
    }
    for (const bool skip_malformed : {false, true}) {
      crtrlog_options options;
      options.skip_malformed = skip_malformed;
      try {
        const crtrlog log = parse(text, options);
        ++parsed;
        check_invariants(log, skip_malformed);
        try {
          const sensor_log s = to_sensors(log);
          const resampled_log out = resample_10hz(s);
          REQUIRE(s.values.rows() == static_cast<Eigen::Index>(log.rows));
          REQUIRE(out.times.size() == out.values.rows());
          ++mapped;
        } catch (const invalid_input&) {
        }
      } catch (const invalid_input&) {
        ++rejected;
      }
    }
  }
  CHECK(parsed + rejected == 800);
  // The generator must exercise both outcomes, and the mapping on parsed mutants.
  CHECK(parsed > 50);
  CHECK(rejected > 50);
  CHECK(mapped > 20);
}
