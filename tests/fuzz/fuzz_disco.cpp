// libFuzzer target: the Disco frame reader and drop decoders, as a live link meets a stream. The bytes are
// fed in pieces whose sizes the first byte picks; every frame that comes out must be whole and within its
// declared bounds, a state or control drop of the right size must decode and re-encode to the same bytes,
// and anything else must be refused with nexting::invalid_input. A crash or another exception is a finding.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "nexting/critterbot/disco.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace disco = nexting::critterbot::disco;
  if (size == 0) return 0;
  const std::size_t piece = 1 + data[0] % 64;
  const char* bytes = reinterpret_cast<const char*>(data) + 1;
  const std::size_t n = size - 1;
  disco::frame_reader reader;
  disco::frame f;
  try {
    for (std::size_t at = 0; at < n; at += piece) {
      reader.feed(bytes + at, std::min(piece, n - at));
      while (reader.next(f)) {
        if (f.name.empty() || f.name.size() > disco::max_name_length || f.payload.size() > disco::max_payload_size)
          std::abort();
        try {
          if (f.name == disco::state_drop_name) {
            const auto s = disco::decode_state(f.payload);
            if (disco::encode_state(s) != disco::encode_frame(f.name, f.payload)) std::abort();
            if (disco::to_sensors(s, {0, 0, 0}).size() != 53) std::abort();
          } else if (f.name == disco::control_drop_name) {
            const auto c = disco::decode_control(f.payload);
            if (disco::encode_control(c) != disco::encode_frame(f.name, f.payload)) std::abort();
          }
        } catch (const nexting::invalid_input&) {  // a drop of the wrong size: skipped by a link
        }
      }
    }
    if (reader.pending() > n) std::abort();
  } catch (const nexting::invalid_input&) {  // the stream lost its framing: a link reconnects
  }
  return 0;
}
