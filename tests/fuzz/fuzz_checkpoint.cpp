// libFuzzer target: the checkpoint loader and a learner bank's restore_state. Odd first byte: the rest is
// a whole file. Even first byte: the rest is a payload, wrapped in a valid header with the right checksum,
// so that the section parser and the bank's state reader are reached too. Any input must load and keep
// stepping safely, or be refused with nexting::invalid_input.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_bank.hpp"
#include "nexting/io/checkpoint.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using nexting::io::checkpoint;
  if (size == 0) return 0;
  const std::string rest(reinterpret_cast<const char*>(data) + 1, size - 1);
  std::string file = rest;
  if ((data[0] & 1) == 0) {
    // A valid header over the fuzzed payload: serialise an empty checkpoint, then swap in the payload.
    const nexting::io::checkpoint_header header = nexting::fuzz::bank_header();
    nexting::io::byte_writer out;
    out.bytes() = checkpoint(header).serialise().substr(0, nexting::io::checkpoint_header_size - 16);
    out.put<std::uint64_t>(rest.size());
    out.put(nexting::io::fnv1a(rest.data(), rest.size(), nexting::io::fnv1a(out.bytes())));
    file = out.bytes() + rest;
  }
  try {
    const nexting::io::checkpoint_header expected = nexting::fuzz::bank_header();
    const checkpoint c = checkpoint::parse(file, "fuzz", &expected);
    auto bank = nexting::fuzz::make_bank();
    bank.restore_state(c.section("bank"));
    nexting::fuzz::exercise(bank);  // a restored bank must step safely
  } catch (const nexting::invalid_input&) {
  } catch (const nexting::divergence_error&) {  // restored weights may be huge: reported, not propagated
  }
  return 0;
}
