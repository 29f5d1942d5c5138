// A firmware image as the flasher needs it: bytes at absolute addresses. Read from
//  - ELF32 little-endian ARM executables: the PT_LOAD program headers with file bytes, placed at
//    their PHYSICAL address (p_paddr, the load address: .data is stored in flash after .text);
//  - raw binaries, placed at a base address (default 0x08000000, the STM32 flash origin);
//  - Intel HEX, record types 00 data, 01 end of file, 02 extended segment address,
//    04 extended linear address, 05 start linear address; every record's checksum checked.
// Bad files throw InputError whose field is the file name and whose message names the line
// (HEX) or byte offset (ELF) and what is wrong.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace softgrasp::flash {

struct ImageSegment {
  uint32_t address = 0;
  std::vector<uint8_t> data;
  uint32_t end() const { return address + static_cast<uint32_t>(data.size()); }
};

enum class ImageFormat { kElf, kBin, kHex };
const char* to_string(ImageFormat f);

struct FirmwareImage {
  std::string path;
  ImageFormat format = ImageFormat::kBin;
  std::vector<ImageSegment> segments;  // sorted by address, non-overlapping, adjacent ones merged
  std::optional<uint32_t> entry;        // ELF e_entry or HEX record 05, when given
  std::size_t size_bytes() const;
  uint32_t lowest_address() const;      // segments must not be empty
  uint32_t highest_end() const;         // one past the last byte
};

constexpr uint32_t kDefaultBinBase = 0x08000000u;

// By extension (.elf, .bin, .hex/.ihex/.ihx), otherwise by content (ELF magic, ':' text).
FirmwareImage load_firmware_image(const std::string& path, uint32_t bin_base = kDefaultBinBase);

// The parsers, on bytes already read (path only names the source in messages).
FirmwareImage parse_elf(const std::string& path, const std::vector<uint8_t>& bytes);
FirmwareImage parse_bin(const std::string& path, const std::vector<uint8_t>& bytes, uint32_t base);
FirmwareImage parse_intel_hex(const std::string& path, const std::string& text);

// Sorts, rejects overlaps (InputError naming both ranges), merges adjacent segments.
void normalize_segments(const std::string& path, std::vector<ImageSegment>& segments);

}  // namespace softgrasp::flash
