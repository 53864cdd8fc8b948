#pragma once
// Reading RLPark's `.crtrlog` Critterbot logs (shared/data/critterbot/README.md describes the format).
//
// A log is a text file: a header line of column names separated by spaces, optionally prefixed by `#`
// (`# Time Command1 ...`), then one row of space-separated numbers per line, one value per column. The first
// column is the time in milliseconds (`LocalTime` in real logs). Trailing whitespace, CRLF line ends, a last
// line without a newline and blank lines at the end of the file are accepted.
//
// Three steps, each a plain function:
//   1. parse_crtrlog / read_crtrlog: text → crtrlog (column names + raw rows, time included, as double).
//      Strict by default: any malformed line throws nexting::invalid_input "NAME:LINE: what was wrong"; with
//      crtrlog_options::skip_malformed such lines are skipped and counted instead. Any input, binary junk
//      and huge lines included, either parses or throws invalid_input.
//   2. to_sensors: crtrlog → sensor_log, a T×53 matrix in the order of critterbot::sensors(), raw units,
//      with missing readings (RLPark's -1 "not received yet") as NaN.
//   3. resample_10hz: sensor_log → the paper's 10 Hz time step, on a uniform 100 ms grid.
//
// Time stamps. A row whose time is not after the previous one is one bad line: parse_crtrlog tells a row
// that jumped ahead from one that went back by the rows around them (see the rows loop), so one outlier
// costs one line, not the rest of the log.
//
// Missing values. RLPark writes -1 for a reading it has not received yet (the first row of a real log is all
// -1 apart from its time). In each column the leading run of exact -1 values is missing; in a column whose
// raw range cannot be negative (sensor_info::lo >= 0) every exact -1 is missing. Elsewhere -1 is a real value
// (RotationVel, Accel, MotorSpeed, motor commands and actions can be -1).
//
// Resampling rule. Sample k covers the times [t0 + 100k, t0 + 100(k+1)) ms, t0 being the first row's time,
// and takes, per sensor, the LAST non-missing value seen in that bin: the robot acts on its latest reading
// at the end of each 100 ms step, so the last value is what an agent running at 10 Hz would have seen (a
// mean would blur step changes and invent values the robot never reported, e.g. for the overheating flag
// and the last action). A sensor with no value in a bin holds its previous sample's value (counted in
// resampled_log::held), NaN while it has never had one. A bin without any row (a gap longer than 100 ms)
// holds every sensor in the same way (counted in resampled_log::empty_bins). A gap between two rows longer
// than resample_options::max_gap_ms (1 s) is an error naming the line after it, or with long_gap_policy::hold
// is cut to max_gap_ms: the rows after it are treated as that much earlier, so the held samples, and the
// memory, do not grow with the gap (times keeps the true times and jumps there).

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <istream>
#include <limits>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#if defined(__has_include)
#if __has_include(<version>)
#include <version>
#endif
#endif
#if defined(__cpp_lib_to_chars) && __cpp_lib_to_chars >= 201611L
#include <charconv>
#define NEXTING_CRTRLOG_FROM_CHARS 1
#else
#include <locale>
#endif

#include "nexting/core/check.hpp"
#include "nexting/critterbot/sensors.hpp"

namespace nexting::critterbot {

/// How parse_crtrlog / read_crtrlog treat malformed input.
struct crtrlog_options {
  /// false (default): the first malformed line throws invalid_input. true: malformed data lines (and blank
  /// lines followed by more data) are skipped and counted in crtrlog::skipped_lines. Errors in the header, an
  /// empty file, a line longer than max_line_length and read errors always throw.
  bool skip_malformed = false;
  /// With skip_malformed, this many rows in a row dropped for a time before the last kept row's stop the parse:
  /// the clock was set back, and skipping would drop the rest of the log (100: 1 s at 100 Hz).
  std::size_t max_out_of_order_rows = 100;
  /// How many skip reasons (full "NAME:LINE: ..." messages) crtrlog::skip_reasons keeps.
  std::size_t max_skip_reasons = 8;
  /// A line longer than this many bytes stops the parse, even with skip_malformed (a real row is about 500
  /// bytes); this bounds the memory and the time spent on an input without newlines, such as /dev/zero.
  std::size_t max_line_length = std::size_t{1} << 20;
};

/// A parsed .crtrlog file: column names and raw rows, in the file's units (time in ms, raw sensor counts).
struct crtrlog {
  /// The name used in error messages (the path for read_crtrlog).
  std::string source;
  /// The column names of the header, in file order; columns[0] is the time column.
  std::vector<std::string> columns;
  /// The rows, row-major: value (r, c) is values[r * columns.size() + c]. All finite; column 0 strictly
  /// increasing.
  std::vector<double> values;
  /// The number of rows kept.
  std::size_t rows = 0;
  /// The 1-based file line of each kept row (for messages about a row).
  std::vector<std::size_t> line_numbers;
  /// The number of lines skipped as malformed (only with crtrlog_options::skip_malformed).
  std::size_t skipped_lines = 0;
  /// The first crtrlog_options::max_skip_reasons reasons for skipping, each "NAME:LINE: what was wrong".
  std::vector<std::string> skip_reasons;

  /// The number of columns, time included.
  std::size_t column_count() const { return columns.size(); }
  /// The raw value of row r, column c (unchecked).
  double at(std::size_t r, std::size_t c) const { return values[r * columns.size() + c]; }
  /// The time in ms of row r (unchecked).
  double time(std::size_t r) const { return at(r, 0); }
  /// The index of the column with this name, or npos if there is none.
  std::size_t column_index(std::string_view name) const {
    for (std::size_t c = 0; c < columns.size(); ++c)
      if (columns[c] == name) return c;
    return npos;
  }
  /// Returned by column_index for a column that is not in the log.
  static constexpr std::size_t npos = static_cast<std::size_t>(-1);
};

namespace crtrlog_detail {

inline bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r'; }

/// A short, printable rendering of a field for error messages (binary junk as \xNN, long fields cut).
inline std::string quote(std::string_view field) {
  constexpr std::size_t limit = 24;
  static const char* hex = "0123456789abcdef";
  std::string out = "'";
  for (std::size_t i = 0; i < field.size() && i < limit; ++i) {
    const auto u = static_cast<unsigned char>(field[i]);
    if (u >= 0x20 && u < 0x7f && u != '\\') {
      out += static_cast<char>(u);
    } else {
      out += "\\x";
      out += hex[u >> 4];
      out += hex[u & 0xf];
    }
  }
  if (field.size() > limit) out += "...";
  out += "'";
  return out;
}

inline std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_space(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !is_space(line[i])) ++i;
    if (i > start) fields.push_back(line.substr(start, i - start));
  }
  return fields;
}

inline char lower(char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; }

inline bool equals_ignoring_case(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (lower(a[i]) != lower(b[i])) return false;
  return true;
}

/// True when the field is decimal number syntax: [+-]? (D+ (. D*)? | . D+) ([eE] [+-]? D+)?
inline bool is_decimal(std::string_view s) {
  std::size_t i = 0;
  const auto digits = [&] {
    const std::size_t start = i;
    while (i < s.size() && s[i] >= '0' && s[i] <= '9') ++i;
    return i - start;
  };
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
  std::size_t mantissa = digits();
  if (i < s.size() && s[i] == '.') {
    ++i;
    mantissa += digits();
  }
  if (mantissa == 0) return false;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    if (digits() == 0) return false;
  }
  return i == s.size();
}

/// Parses one field; on failure returns false and sets why.
inline bool parse_number(std::string_view field, double& value, std::string& why) {
  std::string_view body = field;
  if (!body.empty() && (body[0] == '+' || body[0] == '-')) body.remove_prefix(1);
  if (equals_ignoring_case(body, "nan") || equals_ignoring_case(body, "inf") ||
      equals_ignoring_case(body, "infinity")) {
    why = "is not finite (NaN or infinity is not allowed)";
    return false;
  }
  if (!is_decimal(field)) {
    why = "is not a number";
    return false;
  }
  std::string_view text = field[0] == '+' ? field.substr(1) : field;
#ifdef NEXTING_CRTRLOG_FROM_CHARS
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  const bool ok = ec == std::errc() && end == text.data() + text.size();
#else
  std::istringstream stream{std::string(text)};
  stream.imbue(std::locale::classic());
  stream >> value;
  const bool ok = !stream.fail() && stream.peek() == std::char_traits<char>::eof();
#endif
  if (!ok || !std::isfinite(value)) {
    why = "is out of the range of a double";
    return false;
  }
  return true;
}

/// Reads lines from a streambuf, keeping at most max_length bytes of each.
class line_reader {
 public:
  line_reader(std::istream& in, std::size_t max_length) : buffer_(in.rdbuf()), max_length_(max_length) {}

  /// Reads the next line into line (without its '\n'). Returns false at the end of the input.
  bool next(std::string& line) {
    line.clear();
    too_long_ = false;
    newline_ = false;
    if (buffer_ == nullptr || done_) return false;
    using traits = std::char_traits<char>;
    bool any = false;
    for (;;) {
      const traits::int_type c = buffer_->sbumpc();
      if (traits::eq_int_type(c, traits::eof())) {
        done_ = true;
        break;
      }
      any = true;
      const char ch = traits::to_char_type(c);
      if (ch == '\n') {
        newline_ = true;
        break;
      }
      if (line.size() == max_length_) {  // stop here: an input without newlines (/dev/zero) never ends
        too_long_ = true;
        break;
      }
      line.push_back(ch);
    }
    if (!any) return false;
    ++number_;
    return true;
  }
  /// The 1-based number of the line last read.
  std::size_t number() const { return number_; }
  /// Whether the line last read was longer than the limit: reading stopped there, and the rest of the input
  /// is not read (the parser stops).
  bool too_long() const { return too_long_; }
  /// Whether the line last read ended with '\n' (false for a last line without one).
  bool had_newline() const { return newline_; }

 private:
  std::streambuf* buffer_;
  std::size_t max_length_;
  std::size_t number_ = 0;
  bool too_long_ = false, newline_ = false, done_ = false;
};

inline bool is_blank(std::string_view line) {
  for (char c : line)
    if (!is_space(c)) return false;
  return true;
}

}  // namespace crtrlog_detail

/// Parses a .crtrlog text from a stream. name_for_errors names the input in every error message
/// ("NAME:LINE: what was wrong", LINE 1-based). A header with no data rows is valid (rows == 0).
/// Throws invalid_input for: an empty input or one with only blank lines (no header), a header whose first
/// line holds numbers instead of names, an empty or duplicated column name, and (unless skip_malformed) a
/// data line with the wrong number of fields, a field that is not a finite decimal number (NaN/Inf text
/// included), a time stamp not strictly after the previous row's, or a blank line followed by more lines.
/// A line longer than max_line_length always throws: its end is never read.
inline crtrlog parse_crtrlog(std::istream& in, std::string_view name_for_errors,
                             const crtrlog_options& options = {}) {
  namespace impl = crtrlog_detail;
  crtrlog log;
  log.source = std::string(name_for_errors);
  const std::string& name = log.source;

  impl::line_reader reader(in, options.max_line_length);
  std::string line;
  std::size_t pending_blank = 0, first_pending_blank = 0;  // blank lines not yet known to be at the end

  const auto reject = [&](std::size_t line_number, const auto&... parts) {
    std::ostringstream message;
    message.precision(17);
    message << name << ':' << line_number << ": ";
    (message << ... << parts);
    if (!options.skip_malformed) throw invalid_input(message.str());
    ++log.skipped_lines;
    if (log.skip_reasons.size() < options.max_skip_reasons) log.skip_reasons.push_back(message.str());
  };
  // A non-blank line follows blank ones: those were not at the end of the file.
  const auto flush_blank_lines = [&] {
    for (std::size_t i = 0; i < pending_blank; ++i)
      reject(first_pending_blank + i,
             "blank line before more lines (only blank lines at the end are allowed)");
    pending_blank = 0;
  };

  // --- header
  bool have_header = false;
  while (!have_header && reader.next(line)) {
    if (impl::is_blank(line) && !reader.too_long()) {
      if (pending_blank++ == 0) first_pending_blank = reader.number();
      continue;
    }
    flush_blank_lines();
    detail::require(!reader.too_long(), name, ':', reader.number(), ": header line longer than ",
                    options.max_line_length, " bytes");
    std::string_view text = line;
    while (!text.empty() && impl::is_space(text.front())) text.remove_prefix(1);
    if (!text.empty() && text.front() == '#') text.remove_prefix(1);
    const std::vector<std::string_view> names = impl::split(text);
    detail::require(!names.empty(), name, ':', reader.number(), ": missing header: '#' without column names");
    bool all_numbers = true;
    for (std::string_view n : names) all_numbers = all_numbers && impl::is_decimal(n);
    detail::require(!all_numbers, name, ':', reader.number(),
                    ": missing header: the first line holds numbers, not column names");
    for (std::string_view n : names)
      for (char c : n)
        detail::require(static_cast<unsigned char>(c) > 0x20 && static_cast<unsigned char>(c) < 0x7f, name,
                        ':', reader.number(), ": column name ", impl::quote(n),
                        " is not printable ASCII (is this a .crtrlog file?)");
    std::vector<std::string_view> sorted = names;
    std::sort(sorted.begin(), sorted.end());
    const auto duplicate = std::adjacent_find(sorted.begin(), sorted.end());
    detail::require(duplicate == sorted.end(), name, ':', reader.number(), ": duplicate column name ",
                    duplicate == sorted.end() ? std::string() : impl::quote(*duplicate));
    for (std::string_view n : names) log.columns.emplace_back(n);
    have_header = true;
  }
  detail::require(have_header, name, ":1: missing header: the file is empty or blank");

  // --- rows
  // Time order. Say the kept rows end with q, p and row r is not after p. If r is not after q, or r == p,
  // r is the bad line. If q < r < p, either p jumped ahead (an outlier) or r went back, and the next good
  // row n decides: drop p if only that leaves the times increasing (n <= p), drop r if only that does
  // (n <= r), and if both do, the one whose dropping leaves the smaller largest step. With no next row, r is
  // dropped. So one bad time stamp costs one line, not the rest of the log.
  const std::size_t width = log.columns.size();
  std::vector<double> row(width), pending(width);
  std::size_t pending_line = 0;  // the line of r while q < r < p waits for the next row; 0: none
  std::size_t behind = 0, behind_line = 0;  // rows dropped for their time since the last kept row
  double behind_time = 0.0;
  std::string why;
  const auto last = [&](std::size_t back) { return log.time(log.rows - 1 - back); };
  const auto keep = [&](const std::vector<double>& values, std::size_t number) {
    log.values.insert(log.values.end(), values.begin(), values.end());
    log.line_numbers.push_back(number);
    ++log.rows;
    behind = 0;
  };
  const auto drop_behind = [&](std::size_t number, double time) {
    reject(number, "time ", time, " is not after the previous row's time ", last(0), " (line ",
           log.line_numbers.back(), "; time stamps must increase strictly)");
    if (behind++ == 0) {
      behind_line = number;
      behind_time = time;
    }
    // A clock set back for good is not a bad line: skipping would silently drop the rest of the log.
    detail::require(behind < options.max_out_of_order_rows, name, ':', behind_line, ": the time goes back to ",
                    behind_time, " after ", last(0), " (line ", log.line_numbers.back(), ") and is still behind it ",
                    behind, " rows later: the clock jumped back, which is not a bad line to skip");
  };
  const auto drop_last_kept = [&](double next_time, std::size_t next_line) {
    std::ostringstream around;
    around.precision(17);
    if (log.rows >= 2) around << "line " << log.line_numbers[log.rows - 2] << " has " << last(1) << ", ";
    around << "line " << next_line << " has " << next_time;
    const std::size_t number = log.line_numbers.back();
    const double time = last(0);
    log.values.resize(log.values.size() - width);
    log.line_numbers.pop_back();
    --log.rows;
    reject(number, "time ", time, " is out of line with the rows around it (", around.str(),
           "): a time stamp that jumped ahead");
  };
  // Decides a waiting row r against p, given the next good row's time (nullptr: none).
  const auto resolve = [&](const double* next_time) {
    if (pending_line == 0) return;
    const std::size_t r_line = pending_line;
    pending_line = 0;
    const double r = pending[0], p = last(0);
    const bool drop_r_works = next_time && *next_time > p, drop_p_works = next_time && *next_time > r;
    bool drop_p = drop_p_works;
    if (drop_p_works && drop_r_works) {
      const double q = log.rows >= 2 ? last(1) : r;  // no row before p: no step from it
      drop_p = std::max(r - q, *next_time - r) < std::max(log.rows >= 2 ? p - q : 0.0, *next_time - p);
    }
    if (drop_p) {
      drop_last_kept(r, r_line);
      keep(pending, r_line);
    } else {
      drop_behind(r_line, r);
    }
  };
  // Strict mode reports the first bad line: a waiting row is decided before a later line's error.
  const auto settle = [&] {
    if (!options.skip_malformed) resolve(nullptr);
  };

  while (reader.next(line)) {
    const std::size_t number = reader.number();
    if (impl::is_blank(line) && !reader.too_long()) {
      if (pending_blank++ == 0) first_pending_blank = number;
      continue;
    }
    if (pending_blank > 0) settle();
    flush_blank_lines();
    // Not skippable: the line's end was not read, so there is no next line to go on with.
    if (reader.too_long()) settle();
    detail::require(!reader.too_long(), name, ':', number, ": line longer than ", options.max_line_length,
                    " bytes (no line end within the bound; is this a .crtrlog file?)");
    const std::vector<std::string_view> fields = impl::split(line);
    if (fields.size() != width) {
      const bool truncated = fields.size() < width && !reader.had_newline();
      settle();
      reject(number, "expected ", width, " values, got ", fields.size(),
             truncated ? " (truncated last line: no newline at the end)" : "");
      continue;
    }
    bool good = true;
    for (std::size_t c = 0; c < width && good; ++c) {
      if (!impl::parse_number(fields[c], row[c], why)) {
        settle();
        reject(number, "field ", c + 1, " (", log.columns[c], ") ", impl::quote(fields[c]), ' ', why);
        good = false;
      }
    }
    if (!good) continue;
    resolve(&row[0]);
    if (log.rows == 0 || row[0] > last(0)) {
      keep(row, number);
    } else if (row[0] == last(0) || (log.rows >= 2 && row[0] <= last(1))) {
      drop_behind(number, row[0]);
    } else {
      pending.swap(row);  // q < r < p: the next row decides
      pending_line = number;
    }
  }
  resolve(nullptr);
  // Blank lines still pending are at the end of the file: allowed.
  return log;
}

/// Reads a .crtrlog file; error messages name it by path. Throws invalid_input if it cannot be opened or
/// read, and for every error parse_crtrlog reports.
inline crtrlog read_crtrlog(const std::string& path, const crtrlog_options& options = {}) {
  std::ifstream file(path, std::ios::binary);
  detail::require(file.is_open(), "cannot open crtrlog file '", path, "'");
  try {
    crtrlog log = parse_crtrlog(file, path, options);
    detail::require(!file.bad(), path, ": read error");
    return log;
  } catch (const std::ios_base::failure& e) {  // libstdc++ throws this for a folder (EISDIR)
    detail::fail(path, ": read error (", e.code().message(), ")");
  }
}

/// The 53 sensors of a log in raw units, one row per log row.
struct sensor_log {
  /// Where it came from (crtrlog::source).
  std::string source;
  /// The time of each row in ms (the log's first column).
  Eigen::VectorXd times;
  /// T×53 readings in the order of critterbot::sensors(), raw units; NaN where missing.
  Eigen::MatrixXd values;
  /// Per sensor, how many rows have it missing (NaN).
  std::array<std::size_t, sensor_count> missing{};
  /// The 1-based file line of each row (crtrlog::line_numbers), for messages; may be empty.
  std::vector<std::size_t> line_numbers;
};

/// Maps a log's columns to the 53 sensors, using each sensor's log_column; the OverheatingFlag is bit 0x1 of
/// MonitorState (0 or 1). Missing values (see the header comment: a column's leading -1s, and any -1 in a
/// column whose sensor cannot be negative) become NaN. Throws invalid_input naming the first missing column
/// (in sensors() order), and for a MonitorState that is not an integer.
inline sensor_log to_sensors(const crtrlog& log) {
  const std::size_t width = log.columns.size();
  detail::require(width > 0 && log.values.size() == log.rows * width, log.source,
                  ": crtrlog is inconsistent: ", log.values.size(), " values for ", log.rows, " rows of ",
                  width, " columns");
  std::array<std::size_t, sensor_count> column{};
  for (std::size_t s = 0; s < sensor_count; ++s) {
    const sensor_info& info = sensors()[s];
    column[s] = log.column_index(info.log_column);
    detail::require(column[s] != crtrlog::npos, log.source, ": no column '", info.log_column,
                    "' (needed for sensor ", info.name, ")");
  }

  const auto rows = static_cast<Eigen::Index>(log.rows);
  sensor_log out;
  out.source = log.source;
  out.line_numbers = log.line_numbers;
  out.times.resize(rows);
  out.values.resize(rows, static_cast<Eigen::Index>(sensor_count));
  for (Eigen::Index r = 0; r < rows; ++r) out.times[r] = log.time(static_cast<std::size_t>(r));

  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t s = 0; s < sensor_count; ++s) {
    const sensor_info& info = sensors()[s];
    const bool never_negative = info.lo >= 0.0;
    const bool is_flag = s == index::overheating_flag;
    bool leading = true;  // still in the column's leading run of -1
    for (std::size_t r = 0; r < log.rows; ++r) {
      const double raw = log.at(r, column[s]);
      const bool minus_one = raw == -1.0;
      if (!minus_one) leading = false;
      double value = raw;
      if (minus_one && (leading || never_negative)) {
        value = nan;
        ++out.missing[s];
      } else if (is_flag) {
        detail::require(std::floor(raw) == raw && std::abs(raw) < 9007199254740992.0, log.source, ':',
                        r < log.line_numbers.size() ? log.line_numbers[r] : r + 2, ": ", info.log_column,
                        " must be an integer bit field, got ", raw);
        value = std::fmod(std::abs(raw), 2.0) == 1.0 ? 1.0 : 0.0;  // bit 0x1 (two's complement for negatives)
      }
      out.values(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(s)) = value;
    }
  }
  return out;
}

/// The paper's time step in ms (10 Hz).
inline constexpr double resample_period_ms = 100.0;

/// What resample_10hz does with a gap between two rows longer than resample_options::max_gap_ms.
enum class long_gap_policy {
  error,  ///< throw invalid_input naming the line after the gap and its length (the default)
  hold,   ///< hold the readings over the gap cut to max_gap_ms: the rows after it are moved earlier
};

struct resample_options {
  /// The longest gap between two rows that is resampled as it is (held over its empty bins); at least 100.
  double max_gap_ms = 1000.0;
  long_gap_policy long_gaps = long_gap_policy::error;
  /// More samples than this is an error (10,000,000 samples of 53 doubles are 4.2 GB).
  std::size_t max_samples = 10'000'000;
};

/// A sensor_log resampled to 10 Hz (see the header comment for the rule).
struct resampled_log {
  /// Sample k's time in ms: the start of its 100 ms bin, t0 + 100k plus the time cut out of long gaps before
  /// it (so uniform, except for a jump at each long gap held with long_gap_policy::hold).
  Eigen::VectorXd times;
  /// K×53 samples in the order of critterbot::sensors(), raw units; NaN until a sensor's first value.
  Eigen::MatrixXd values;
  /// Per sensor, how many samples had no fresh value in their bin and held the previous sample's value (or
  /// stayed NaN, before the sensor's first value).
  std::array<std::size_t, sensor_count> held{};
  /// How many bins contained no row at all (gaps longer than 100 ms).
  std::size_t empty_bins = 0;
  /// How many gaps longer than max_gap_ms were cut to it (long_gap_policy::hold), and the ms cut out.
  std::size_t long_gaps = 0;
  double cut_ms = 0.0;
};

/// Resamples to a uniform 100 ms grid starting at the first row's time: sample k takes, per sensor, the last
/// non-missing value in its bin, else holds the previous sample's value. A gap between rows longer than
/// options.max_gap_ms throws invalid_input naming the line after it, or (long_gap_policy::hold) is cut to
/// max_gap_ms, so the samples held over it, and the memory, stay bounded whatever its length. Without long
/// gaps the number of samples is floor((t_last - t0) / 100) + 1 (0 for an empty log). Throws invalid_input
/// if the times are not strictly increasing and finite, if the shapes disagree, or if there would be more
/// than options.max_samples samples.
inline resampled_log resample_10hz(const sensor_log& log, const resample_options& options) {
  const Eigen::Index rows = log.times.size();
  const auto width = static_cast<Eigen::Index>(sensor_count);
  detail::require(log.values.rows() == rows && log.values.cols() == width, log.source,
                  ": sensor_log is inconsistent: ", log.times.size(), " times for a ", log.values.rows(), "x",
                  log.values.cols(), " matrix (expected ", sensor_count, " columns)");
  detail::require(log.line_numbers.empty() || log.line_numbers.size() == static_cast<std::size_t>(rows),
                  log.source, ": sensor_log has ", log.line_numbers.size(), " line numbers for ", rows, " rows");
  detail::require(options.max_gap_ms >= resample_period_ms && std::isfinite(options.max_gap_ms), log.source,
                  ": resample_options::max_gap_ms must be at least ", resample_period_ms, ", got ",
                  options.max_gap_ms);
  // "NAME:LINE" or "NAME: row R" (0-based), for messages about one row.
  const auto where = [&](Eigen::Index r) {
    std::ostringstream text;
    if (log.line_numbers.empty())
      text << log.source << ": row " << r;
    else
      text << log.source << ':' << log.line_numbers[static_cast<std::size_t>(r)];
    return text.str();
  };
  const auto which = [&](Eigen::Index r) {
    return log.line_numbers.empty() ? "row " + std::to_string(r)
                                    : "line " + std::to_string(log.line_numbers[static_cast<std::size_t>(r)]);
  };
  resampled_log out;
  if (rows == 0) {
    out.values.resize(0, width);
    return out;
  }
  // First pass: check the times and gaps, and find the span once long gaps are cut.
  double cut = 0.0;
  for (Eigen::Index r = 0; r < rows; ++r) {
    detail::require(std::isfinite(log.times[r]), where(r), ": time ", log.times[r], " is not finite");
    if (r == 0) continue;
    const double gap = log.times[r] - log.times[r - 1];
    if (!(gap > 0.0))
      detail::fail(where(r), ": time ", log.times[r], " is not after the previous row's time ", log.times[r - 1]);
    if (gap > options.max_gap_ms) {
      std::ostringstream text;
      text.precision(17);
      text << where(r) << ": a gap of " << gap << " ms after " << which(r - 1) << " (time " << log.times[r - 1]
           << "): longer than " << options.max_gap_ms
           << " ms; to hold the readings across it, cut to that length: --long-gaps hold (critterbot_nexting), "
              "long_gaps=\"hold\" (Python), long_gap_policy::hold (C++)";
      if (options.long_gaps == long_gap_policy::error) throw invalid_input(text.str());
      cut += gap - options.max_gap_ms;
      ++out.long_gaps;
    }
  }
  out.cut_ms = cut;
  const double t0 = log.times[0];
  const double span = (log.times[rows - 1] - cut - t0) / resample_period_ms;
  detail::require(std::isfinite(span) && span < static_cast<double>(options.max_samples), log.source,
                  ": resampling ", log.times[rows - 1] - cut - t0, " ms at 100 ms would give more than ",
                  options.max_samples, " samples");
  const auto samples = static_cast<Eigen::Index>(std::floor(span)) + 1;

  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  out.times.resize(samples);
  out.values.resize(samples, width);
  Eigen::Matrix<double, 1, Eigen::Dynamic> previous =
      Eigen::Matrix<double, 1, Eigen::Dynamic>::Constant(width, nan);
  std::array<bool, sensor_count> fresh{};
  Eigen::Index r = 0;
  double shift = 0.0;  // the time cut out of the long gaps up to the last row taken
  for (Eigen::Index k = 0; k < samples; ++k) {
    fresh.fill(false);
    bool any_row = false;
    // Row r belongs to bin floor((t_r - the time cut before it - t0) / 100); the bins are visited in order.
    while (r < rows) {
      const double gap = r > 0 ? log.times[r] - log.times[r - 1] : 0.0;
      const double row_shift = gap > options.max_gap_ms ? shift + (gap - options.max_gap_ms) : shift;
      if (std::floor((log.times[r] - row_shift - t0) / resample_period_ms) > static_cast<double>(k)) break;
      shift = row_shift;
      any_row = true;
      for (Eigen::Index s = 0; s < width; ++s) {
        const double v = log.values(r, s);
        if (!std::isnan(v)) {
          previous[s] = v;  // later rows overwrite: the last value in the bin wins
          fresh[static_cast<std::size_t>(s)] = true;
        }
      }
      ++r;
    }
    out.times[k] = t0 + resample_period_ms * static_cast<double>(k) + shift;
    if (!any_row) ++out.empty_bins;
    for (std::size_t s = 0; s < sensor_count; ++s)
      if (!fresh[s]) ++out.held[s];
    out.values.row(k) = previous;
  }
  return out;
}

/// resample_10hz with the default options, and at most max_samples samples.
inline resampled_log resample_10hz(const sensor_log& log, std::size_t max_samples = 10'000'000) {
  resample_options options;
  options.max_samples = max_samples;
  return resample_10hz(log, options);
}

/// Convenience: resample_10hz(to_sensors(log)).
inline resampled_log resample_10hz(const crtrlog& log, std::size_t max_samples = 10'000'000) {
  return resample_10hz(to_sensors(log), max_samples);
}

}  // namespace nexting::critterbot

#undef NEXTING_CRTRLOG_FROM_CHARS
