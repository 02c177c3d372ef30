#pragma once
// A binary file that says what it is and proves it is whole: a header of a magic word, the
// kind's format version, the payload's length and its 64-bit FNV-1a checksum, then the payload.
// A file of another kind or version, cut short or with a single bit changed is rejected whole
// with an InputError naming it, before any of its payload is used (checkpoints).

#include <cstdint>
#include <string>

namespace gi::io {

// Writes through AtomicFile: the file appears under its name only when complete.
void write_checked_file(const std::string& path, std::uint64_t magic, std::uint32_t version,
                        const std::string& payload);

// The payload of a file written by write_checked_file with this magic and version.
std::string read_checked_file(const std::string& path, std::uint64_t magic, std::uint32_t version);

}  // namespace gi::io
