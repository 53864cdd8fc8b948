#pragma once
// Checkpoint files: a versioned binary container of named sections (a learner bank's state, a
// simulator's state, a run's progress), saved atomically and checked on load.
//
// Format, little-endian:
//   header   "NEXTCKPT"  magic, 8 bytes
//            u32         format version (checkpoint_format_version)
//            u32         scalar bytes of the bank (4 float, 8 double; 0 for none)
//            u64 u64     P (GVFs) and n (features)
//            u64         layout hash: FNV-1a of the configuration text (the questions, the tile-coder
//                        layout and seed), so a checkpoint is never loaded into another experiment
//            u64 u64     payload size, and the FNV-1a checksum of the header before it and the payload
//   payload  sections, each: u64 name length, name, u64 size, bytes
//
// Saving writes path + ".tmp", flushes and fsyncs it, renames it over path and fsyncs the folder: a crash
// or kill at any moment leaves either the old checkpoint or the new one, whole (POSIX rename is atomic).
// Loading reads the whole file, checks the magic, version, sizes and checksum, and the caller's expected
// header, before any section is used; every failure is an invalid_input naming the file and the reason.

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "nexting/core/check.hpp"
#include "nexting/io/binary.hpp"
#include "nexting/io/files.hpp"

namespace nexting::io {

inline constexpr std::uint32_t checkpoint_format_version = 4;
inline constexpr char checkpoint_magic[8] = {'N', 'E', 'X', 'T', 'C', 'K', 'P', 'T'};
inline constexpr std::size_t checkpoint_header_size = 8 + 4 + 4 + 8 * 5;

/// What a checkpoint is for: it must match on load.
struct checkpoint_header {
  std::uint32_t version = checkpoint_format_version;
  std::uint32_t scalar_bytes = 0;
  std::uint64_t gvf_count = 0;
  std::uint64_t feature_dimension = 0;
  std::uint64_t layout_hash = 0;

  friend bool operator==(const checkpoint_header& a, const checkpoint_header& b) {
    return a.version == b.version && a.scalar_bytes == b.scalar_bytes && a.gvf_count == b.gvf_count &&
           a.feature_dimension == b.feature_dimension && a.layout_hash == b.layout_hash;
  }
};

/// A checkpoint in memory: its header and its named sections.
class checkpoint {
 public:
  checkpoint() = default;
  explicit checkpoint(checkpoint_header header) : header_(header) {}

  const checkpoint_header& header() const noexcept { return header_; }
  void set(const std::string& name, std::string bytes) { sections_[name] = std::move(bytes); }
  bool has(const std::string& name) const { return sections_.count(name) > 0; }
  /// The bytes of a section; throws naming it when it is missing.
  const std::string& section(const std::string& name) const {
    const auto found = sections_.find(name);
    nexting::detail::require(found != sections_.end(), source_, ": the checkpoint has no section '", name, "'");
    return found->second;
  }
  const std::string& source() const noexcept { return source_; }

  /// Throws, naming the difference, unless the header is `expected` (scalar type, P, n and layout).
  void require_header(const checkpoint_header& e) const {
    const checkpoint_header& h = header_;
    nexting::detail::require(h.scalar_bytes == e.scalar_bytes, source_, ": the checkpoint holds ", scalar_name(h.scalar_bytes),
                    " weights, this run uses ", scalar_name(e.scalar_bytes));
    nexting::detail::require(h.gvf_count == e.gvf_count && h.feature_dimension == e.feature_dimension, source_,
                    ": the checkpoint is for ", h.gvf_count, " GVFs over ", h.feature_dimension,
                    " features, this run has ", e.gvf_count, " over ", e.feature_dimension);
    nexting::detail::require(h.layout_hash == e.layout_hash, source_,
                    ": the checkpoint was made with other questions or another tile-coder layout or seed");
  }

  /// The whole file as bytes.
  std::string serialise() const {
    std::vector<std::string> framing;
    std::string out;
    for (const std::string_view& piece : pieces(framing)) out += piece;
    return out;
  }

  /// Parses and checks a whole file's bytes; `source` names it in errors. With `expected`, the header
  /// must equal it (the same format version, scalar type, P, n and layout).
  static checkpoint parse(const std::string& bytes, const std::string& source,
                          const checkpoint_header* expected = nullptr) {
    nexting::detail::require(bytes.size() >= checkpoint_header_size, source, ": not a nexting checkpoint (", bytes.size(),
                    " bytes, shorter than the ", checkpoint_header_size, "-byte header)");
    nexting::detail::require(std::memcmp(bytes.data(), checkpoint_magic, sizeof checkpoint_magic) == 0, source,
                    ": not a nexting checkpoint (wrong magic)");
    byte_reader in(bytes.data() + sizeof checkpoint_magic, bytes.size() - sizeof checkpoint_magic, source);
    checkpoint result;
    result.source_ = source;
    checkpoint_header& h = result.header_;
    h.version = in.get<std::uint32_t>("the format version");
    nexting::detail::require(h.version == checkpoint_format_version, source, ": checkpoint format version ", h.version,
                    "; this build reads version ", checkpoint_format_version);
    h.scalar_bytes = in.get<std::uint32_t>("the scalar size");
    h.gvf_count = in.get<std::uint64_t>("P");
    h.feature_dimension = in.get<std::uint64_t>("n");
    h.layout_hash = in.get<std::uint64_t>("the layout hash");
    const auto size = in.get<std::uint64_t>("the payload size");
    const auto checksum = in.get<std::uint64_t>("the checksum");
    nexting::detail::require(size == in.remaining(), source, ": the checkpoint is truncated or has trailing bytes (payload ",
                    in.remaining(), " bytes, the header says ", size, ")");
    const char* payload = bytes.data() + checkpoint_header_size;
    const std::uint64_t header_hash = fnv1a(bytes.data(), checkpoint_header_size - sizeof(std::uint64_t));
    nexting::detail::require(fnv1a(payload, size, header_hash) == checksum, source,
                    ": the checkpoint is corrupt (checksum mismatch)");
    if (expected) result.require_header(*expected);
    byte_reader sections(payload, size, source);
    while (sections.remaining() > 0) {
      std::string name = sections.get_string(256, "a section name");
      nexting::detail::require(!result.has(name), source, ": section '", name, "' appears twice");
      result.sections_[name] = sections.get_string(size, "a section");
    }
    return result;
  }

  /// Saves atomically: the previous file at path survives any crash before the rename completes.
  void save(const std::string& path) const {
    std::vector<std::string> framing;
    write_file_atomically(path, pieces(framing));  // the sections are written from where they are, not copied
  }

  /// Reads and checks a checkpoint file (see parse).
  static checkpoint load(const std::string& path, const checkpoint_header* expected = nullptr) {
    // Not a device or a pipe: /dev/zero would be read until memory runs out.
    struct stat info {};
    nexting::detail::require(::stat(path.c_str(), &info) == 0, path, ": cannot open the checkpoint (",
                             std::strerror(errno), ")");
    nexting::detail::require(S_ISREG(info.st_mode), path, " is not a regular file, so it is not a checkpoint");
    std::ifstream file(path, std::ios::binary);
    nexting::detail::require(static_cast<bool>(file), path, ": cannot open the checkpoint");
    const std::string bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
    nexting::detail::require(!file.bad(), path, ": read error");
    return parse(bytes, path, expected);
  }

 private:
  /// The file as pieces, in order: the header, then each section's framing (its name and size, kept in
  /// `framing`) and its bytes, viewed where they are held.
  std::vector<std::string_view> pieces(std::vector<std::string>& framing) const {
    framing.clear();
    framing.reserve(1 + sections_.size());
    std::uint64_t payload_size = 0;
    for (const auto& [name, bytes] : sections_) {
      byte_writer frame;
      frame.put_string(name);
      frame.put<std::uint64_t>(bytes.size());
      framing.push_back(std::move(frame.bytes()));
      payload_size += framing.back().size() + bytes.size();
    }
    byte_writer header;
    header.bytes().append(checkpoint_magic, sizeof checkpoint_magic);
    header.put(header_.version);
    header.put(header_.scalar_bytes);
    header.put(header_.gvf_count);
    header.put(header_.feature_dimension);
    header.put(header_.layout_hash);
    header.put(payload_size);
    std::uint64_t checksum = fnv1a(header.bytes());
    std::size_t k = 0;
    for (const auto& [name, bytes] : sections_) {
      checksum = fnv1a(framing[k].data(), framing[k].size(), checksum);
      checksum = fnv1a(bytes.data(), bytes.size(), checksum);
      ++k;
    }
    header.put(checksum);
    framing.insert(framing.begin(), std::move(header.bytes()));
    std::vector<std::string_view> out{framing[0]};
    k = 1;
    for (const auto& [name, bytes] : sections_) {
      out.emplace_back(framing[k++]);
      out.emplace_back(bytes);
    }
    return out;
  }

  static const char* scalar_name(std::uint32_t bytes) {
    return bytes == 4 ? "float32" : bytes == 8 ? "float64" : bytes == 0 ? "no" : "unknown";
  }


  checkpoint_header header_;
  std::map<std::string, std::string> sections_;
  std::string source_ = "checkpoint";
};

}  // namespace nexting::io
