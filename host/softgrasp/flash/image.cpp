#include "softgrasp/flash/image.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <fstream>
#include <iterator>

#include "softgrasp/common/error.hpp"

namespace softgrasp::flash {
namespace {

std::string hex32(uint64_t v) {
  char b[24];
  std::snprintf(b, sizeof b, "0x%08llx", static_cast<unsigned long long>(v));
  return b;
}

std::string lower_ext(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string e = path.substr(dot + 1);
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

uint32_t le32(const std::vector<uint8_t>& b, std::size_t off) {
  return uint32_t(b[off]) | uint32_t(b[off + 1]) << 8 | uint32_t(b[off + 2]) << 16 | uint32_t(b[off + 3]) << 24;
}
uint16_t le16(const std::vector<uint8_t>& b, std::size_t off) { return uint16_t(b[off] | b[off + 1] << 8); }

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

const char* to_string(ImageFormat f) {
  switch (f) {
    case ImageFormat::kElf: return "ELF";
    case ImageFormat::kBin: return "BIN";
    case ImageFormat::kHex: return "Intel HEX";
  }
  return "?";
}

std::size_t FirmwareImage::size_bytes() const {
  std::size_t n = 0;
  for (const auto& s : segments) n += s.data.size();
  return n;
}
uint32_t FirmwareImage::lowest_address() const { return segments.front().address; }
uint32_t FirmwareImage::highest_end() const { return segments.back().end(); }

void normalize_segments(const std::string& path, std::vector<ImageSegment>& segs) {
  segs.erase(std::remove_if(segs.begin(), segs.end(), [](const ImageSegment& s) { return s.data.empty(); }), segs.end());
  std::stable_sort(segs.begin(), segs.end(), [](const ImageSegment& a, const ImageSegment& b) { return a.address < b.address; });
  std::vector<ImageSegment> out;
  for (auto& s : segs) {
    if (uint64_t(s.address) + s.data.size() > 0x100000000ull)
      throw InputError(path, "data at " + hex32(s.address) + " runs past the 4 GiB address space");
    if (!out.empty() && s.address < out.back().end())
      throw InputError(path, "data at " + hex32(s.address) + ".." + hex32(uint64_t(s.end()) - 1) + " overlaps " +
                                 hex32(out.back().address) + ".." + hex32(uint64_t(out.back().end()) - 1));
    if (!out.empty() && s.address == out.back().end())
      out.back().data.insert(out.back().data.end(), s.data.begin(), s.data.end());
    else
      out.push_back(std::move(s));
  }
  segs = std::move(out);
}

FirmwareImage parse_bin(const std::string& path, const std::vector<uint8_t>& bytes, uint32_t base) {
  if (bytes.empty()) throw InputError(path, "empty binary image: nothing to flash");
  FirmwareImage img;
  img.path = path;
  img.format = ImageFormat::kBin;
  img.segments.push_back({base, bytes});
  normalize_segments(path, img.segments);
  return img;
}

FirmwareImage parse_elf(const std::string& path, const std::vector<uint8_t>& b) {
  auto bad = [&](std::size_t off, const std::string& msg) { return InputError(path, "offset " + hex32(off) + ": " + msg); };
  if (b.size() < 52 || b[0] != 0x7f || b[1] != 'E' || b[2] != 'L' || b[3] != 'F')
    throw bad(0, "not an ELF file (no 0x7F 'ELF' magic in a 52-byte header)");
  if (b[4] != 1) throw bad(4, "not a 32-bit ELF (EI_CLASS " + std::to_string(b[4]) + "); STM32 images are ELF32");
  if (b[5] != 1) throw bad(5, "not little-endian (EI_DATA " + std::to_string(b[5]) + ")");
  const uint16_t machine = le16(b, 18);
  if (machine != 40) throw bad(18, "e_machine " + std::to_string(machine) + " is not ARM (40)");
  FirmwareImage img;
  img.path = path;
  img.format = ImageFormat::kElf;
  img.entry = le32(b, 24);
  const uint32_t phoff = le32(b, 28);
  const uint16_t phentsize = le16(b, 42), phnum = le16(b, 44);
  if (phnum == 0) throw bad(44, "no program headers (e_phnum 0): link the image, do not flash an object file");
  if (phentsize < 32) throw bad(42, "program header size " + std::to_string(phentsize) + " < 32");
  if (uint64_t(phoff) + uint64_t(phnum) * phentsize > b.size())
    throw bad(28, "program headers (" + std::to_string(phnum) + " at " + hex32(phoff) + ") run past the end of the file (" +
                      std::to_string(b.size()) + " bytes)");
  for (uint16_t i = 0; i < phnum; ++i) {
    const std::size_t h = phoff + std::size_t(i) * phentsize;
    if (le32(b, h) != 1) continue;  // PT_LOAD only
    const uint32_t offset = le32(b, h + 4), paddr = le32(b, h + 12), filesz = le32(b, h + 16);
    if (filesz == 0) continue;  // .bss-like: nothing stored in flash
    if (uint64_t(offset) + filesz > b.size())
      throw bad(h, "program header " + std::to_string(i) + ": " + std::to_string(filesz) + " bytes at file offset " +
                       hex32(offset) + " run past the end of the file (" + std::to_string(b.size()) + " bytes)");
    img.segments.push_back({paddr, std::vector<uint8_t>(b.begin() + offset, b.begin() + offset + filesz)});
  }
  if (img.segments.empty()) throw bad(phoff, "no PT_LOAD program header with file bytes: nothing to flash");
  normalize_segments(path, img.segments);
  return img;
}

FirmwareImage parse_intel_hex(const std::string& path, const std::string& text) {
  FirmwareImage img;
  img.path = path;
  img.format = ImageFormat::kHex;
  uint32_t upper = 0;  // from record 02 (segment << 4) or 04 (linear << 16)
  bool eof = false;
  std::size_t line_no = 0, pos = 0;
  while (pos < text.size()) {
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) nl = text.size();
    std::string line = text.substr(pos, nl - pos);
    pos = nl + 1;
    ++line_no;
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t')) line.pop_back();
    if (line.empty()) continue;
    auto bad = [&](const std::string& msg) { return InputError(path, "line " + std::to_string(line_no) + ": " + msg); };
    if (eof) throw bad("record after the end-of-file record (type 01)");
    if (line[0] != ':') throw bad("does not start with ':' (not an Intel HEX record)");
    if ((line.size() - 1) % 2 != 0 || line.size() < 11) throw bad("record too short or odd number of hex digits");
    std::vector<uint8_t> rec;
    for (std::size_t i = 1; i + 1 < line.size(); i += 2) {
      const int hi = hex_digit(line[i]), lo = hex_digit(line[i + 1]);
      if (hi < 0 || lo < 0) throw bad("'" + line.substr(i, 2) + "' at column " + std::to_string(i + 1) + " is not a hex byte");
      rec.push_back(static_cast<uint8_t>(hi << 4 | lo));
    }
    const std::size_t len = rec[0];
    if (rec.size() != len + 5)
      throw bad("byte count " + std::to_string(len) + " but the record holds " + std::to_string(rec.size() - 5) + " data bytes");
    uint8_t sum = 0;
    for (uint8_t v : rec) sum = static_cast<uint8_t>(sum + v);
    if (sum != 0) {
      uint8_t expect = 0;
      for (std::size_t i = 0; i + 1 < rec.size(); ++i) expect = static_cast<uint8_t>(expect + rec[i]);
      expect = static_cast<uint8_t>(-expect);
      char msg[96];
      std::snprintf(msg, sizeof msg, "checksum 0x%02X is wrong (the record's bytes give 0x%02X)", rec.back(), expect);
      throw bad(msg);
    }
    const uint16_t offset = static_cast<uint16_t>(rec[1] << 8 | rec[2]);
    const uint8_t type = rec[3];
    const uint8_t* data = rec.data() + 4;
    switch (type) {
      case 0x00:
        if (len) img.segments.push_back({upper + offset, std::vector<uint8_t>(data, data + len)});
        break;
      case 0x01:
        eof = true;
        break;
      case 0x02:
        if (len != 2) throw bad("extended segment address record (02) must hold 2 bytes");
        upper = uint32_t(data[0] << 8 | data[1]) << 4;
        break;
      case 0x04:
        if (len != 2) throw bad("extended linear address record (04) must hold 2 bytes");
        upper = uint32_t(data[0] << 8 | data[1]) << 16;
        break;
      case 0x05:
        if (len != 4) throw bad("start linear address record (05) must hold 4 bytes");
        img.entry = uint32_t(data[0]) << 24 | uint32_t(data[1]) << 16 | uint32_t(data[2]) << 8 | data[3];
        break;
      default: {
        char msg[96];
        std::snprintf(msg, sizeof msg, "record type %02X is not supported (00, 01, 02, 04, 05 are)", type);
        throw bad(msg);
      }
    }
  }
  if (!eof) throw InputError(path, "line " + std::to_string(line_no) + ": no end-of-file record (:00000001FF): the file is truncated");
  if (img.segments.empty()) throw InputError(path, "no data records: nothing to flash");
  normalize_segments(path, img.segments);
  return img;
}

FirmwareImage load_firmware_image(const std::string& path, uint32_t bin_base) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot read the firmware image (missing file or no permission)");
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError(path, "read error");
  if (bytes.empty()) throw InputError(path, "empty file: nothing to flash");
  const std::string ext = lower_ext(path);
  const bool elf_magic = bytes.size() >= 4 && bytes[0] == 0x7f && bytes[1] == 'E' && bytes[2] == 'L' && bytes[3] == 'F';
  if (ext == "elf" || ext == "axf" || (ext != "bin" && ext != "hex" && ext != "ihex" && ext != "ihx" && elf_magic))
    return parse_elf(path, bytes);
  std::size_t first = 0;
  while (first < bytes.size() && (bytes[first] == ' ' || bytes[first] == '\r' || bytes[first] == '\n' || bytes[first] == '\t')) ++first;
  if (ext == "hex" || ext == "ihex" || ext == "ihx" || (ext != "bin" && first < bytes.size() && bytes[first] == ':'))
    return parse_intel_hex(path, std::string(bytes.begin(), bytes.end()));
  return parse_bin(path, bytes, bin_base);
}

}  // namespace softgrasp::flash
