// libFuzzer target: the .crtrlog reader, then the mapping to sensors and the 10 Hz resampling. Any input
// must either parse into a consistent log or be refused with nexting::invalid_input; anything else (a
// crash, another exception, a broken invariant) is a finding.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "nexting/critterbot/crtrlog.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace cb = nexting::critterbot;
  if (size == 0) return 0;
  cb::crtrlog_options options;
  options.skip_malformed = data[0] & 1;  // the first byte picks the mode
  options.max_line_length = 4096;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data) + 1, size - 1));
  try {
    const cb::crtrlog log = cb::parse_crtrlog(in, "fuzz", options);
    if (log.values.size() != log.rows * log.column_count()) std::abort();
    for (std::size_t r = 0; r < log.rows; ++r) {
      for (std::size_t c = 0; c < log.column_count(); ++c)
        if (!std::isfinite(log.at(r, c))) std::abort();
      if (r > 0 && !(log.time(r) > log.time(r - 1))) std::abort();
    }
    const cb::resampled_log resampled = cb::resample_10hz(cb::to_sensors(log), 100000);
    if (resampled.values.cols() != static_cast<Eigen::Index>(cb::sensor_count)) std::abort();
  } catch (const nexting::invalid_input&) {
  }
  return 0;
}
