// Firmware image loading: ELF32 program headers by physical address, raw BIN at a base, Intel HEX
// (types 00/01/02/04/05, checksums), and the errors that name the file and the line/offset.
// Expected bytes and addresses are written out by hand below; the built firmware is cross-checked
// between its three formats (three parsers, one image).
#include "sg_test.hpp"

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "softgrasp/common/error.hpp"
#include "softgrasp/flash/image.hpp"

using namespace softgrasp;
using namespace softgrasp::flash;

static std::string scratch() {
  static std::string dir;
  if (dir.empty()) {
    char tmpl[] = "/tmp/softgrasp-image-XXXXXX";
    dir = mkdtemp(tmpl);
  }
  return dir;
}

static std::string write_bytes(const std::string& name, const std::vector<uint8_t>& b) {
  const std::string p = scratch() + "/" + name;
  std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  return p;
}
static std::string write_text(const std::string& name, const std::string& t) {
  return write_bytes(name, std::vector<uint8_t>(t.begin(), t.end()));
}

// Runs load and checks the InputError: field = path, message contains words.
template <typename F>
static void expect_error(F&& load, const std::string& path, const char* words) {
  try {
    load();
  } catch (const InputError& e) {
    SG_ASSERT_TRUE_MSG(e.field() == path, "field '%s', expected '%s'", e.field().c_str(), path.c_str());
    SG_ASSERT_TRUE_MSG(std::string(e.what()).find(words) != std::string::npos, "message '%s' lacks '%s'", e.what(), words);
    return;
  }
  fail_msg("accepted %s (expected an error with '%s')", path.c_str(), words);
}

static void test_bin_at_default_and_given_base(void**) {
  const std::string p = write_bytes("a.bin", {1, 2, 3, 4, 5});
  FirmwareImage img = load_firmware_image(p);
  assert_int_equal(img.format, ImageFormat::kBin);
  assert_int_equal(img.segments.size(), 1);
  assert_int_equal(img.segments[0].address, 0x08000000u);
  assert_int_equal(img.size_bytes(), 5);
  img = load_firmware_image(p, 0x08004000u);
  assert_int_equal(img.lowest_address(), 0x08004000u);
  assert_int_equal(img.highest_end(), 0x08004005u);
  expect_error([&] { load_firmware_image(write_bytes("empty.bin", {})); }, scratch() + "/empty.bin", "empty");
  expect_error([&] { load_firmware_image(scratch() + "/missing.bin"); }, scratch() + "/missing.bin", "cannot read");
}

// A HEX file written by hand: 04 sets the upper address 0x0800, two data records with a gap,
// 02 moves to segment 0x1000 (address 0x10000 + offset), 05 gives the entry point.
// Checksums: two's complement of the sum of the record's bytes (computed by hand).
static const char* kHex =
    ":020000040800F2\n"
    ":0400000001020304F2\n"        // 0x08000000: 01 02 03 04
    ":02001000AABB89\n"            // 0x08000010: AA BB
    ":0400040005060708DE\n"        // 0x08000004: 05 06 07 08 (adjacent to the first: merged)
    ":020000021000EC\n"            // segment 0x1000 -> base 0x00010000
    ":01000200CC31\n"              // 0x00010002: CC
    ":040000050800018965\r\n"        // entry 0x08000189 (CRLF accepted)
    ":00000001FF\n";

static void test_hex_records(void**) {
  const std::string p = write_text("a.hex", kHex);
  const FirmwareImage img = load_firmware_image(p);
  assert_int_equal(img.format, ImageFormat::kHex);
  assert_int_equal(img.segments.size(), 3);
  assert_int_equal(img.segments[0].address, 0x00010002u);
  assert_int_equal(img.segments[0].data.size(), 1);
  assert_int_equal(img.segments[0].data[0], 0xCC);
  assert_int_equal(img.segments[1].address, 0x08000000u);
  const std::vector<uint8_t> first = {1, 2, 3, 4, 5, 6, 7, 8};
  assert_true(img.segments[1].data == first);
  assert_int_equal(img.segments[2].address, 0x08000010u);
  assert_int_equal(img.segments[2].data[1], 0xBB);
  assert_true(img.entry.has_value());
  assert_int_equal(*img.entry, 0x08000189u);
  assert_int_equal(img.size_bytes(), 11);
}

static std::string replace_line(std::string text, int line_no, const std::string& with) {
  std::size_t pos = 0;
  for (int i = 1; i < line_no; ++i) pos = text.find('\n', pos) + 1;
  const std::size_t end = text.find('\n', pos);
  return text.replace(pos, end - pos, with);
}

static void test_hex_errors_name_the_line(void**) {
  struct Case {
    int line;
    const char* record;
    const char* words;
  } cases[] = {
      {3, ":02001000AABB88", "line 3: checksum 0x88 is wrong (the record's bytes give 0x89)"},
      {2, ":04000000010203G4F2", "line 2: 'G4'"},
      {2, "04000000010203F2", "line 2: does not start with ':'"},
      {4, ":0500040005060708DE", "line 4: byte count 5"},
      {5, ":020000031000EB", "line 5: record type 03 is not supported"},
  };
  for (const Case& c : cases) {
    const std::string p = write_text("bad.hex", replace_line(kHex, c.line, c.record));
    expect_error([&] { load_firmware_image(p); }, p, c.words);
  }
  const std::string truncated = write_text("trunc.hex", ":020000040800F2\n:0400000001020304F2\n");
  expect_error([&] { load_firmware_image(truncated); }, truncated, "no end-of-file record");
  const std::string overlap = write_text("overlap.hex", ":0400000001020304F2\n:0400020005060708E0\n:00000001FF\n");
  expect_error([&] { load_firmware_image(overlap); }, overlap, "overlaps");
  const std::string after = write_text("after.hex", ":0400000001020304F2\n:00000001FF\n:0400000001020304F2\n");
  expect_error([&] { load_firmware_image(after); }, after, "line 3: record after the end-of-file");
}

// A minimal ELF32 ARM executable assembled by hand: header (52 bytes), three program headers
// (32 bytes each) at offset 52, then the segment bytes.
//   PT_LOAD  .text: vaddr = paddr 0x08000000, 8 bytes at file offset 148
//   PT_LOAD  .data: vaddr 0x20000000, paddr 0x08000008 (stored in flash), 4 bytes at offset 156
//   PT_LOAD  .bss : vaddr 0x20000004, filesz 0 (nothing in flash)
static std::vector<uint8_t> tiny_elf() {
  std::vector<uint8_t> b(160, 0);
  auto put16 = [&](std::size_t o, uint16_t v) { b[o] = uint8_t(v); b[o + 1] = uint8_t(v >> 8); };
  auto put32 = [&](std::size_t o, uint32_t v) { for (int i = 0; i < 4; ++i) b[o + i] = uint8_t(v >> (8 * i)); };
  b[0] = 0x7f; b[1] = 'E'; b[2] = 'L'; b[3] = 'F'; b[4] = 1; b[5] = 1; b[6] = 1;
  put16(16, 2);            // ET_EXEC
  put16(18, 40);           // EM_ARM
  put32(20, 1);
  put32(24, 0x08000005);   // entry (Thumb)
  put32(28, 52);           // e_phoff
  put16(40, 52);           // e_ehsize
  put16(42, 32);           // e_phentsize
  put16(44, 3);            // e_phnum
  auto ph = [&](int i, uint32_t off, uint32_t vaddr, uint32_t paddr, uint32_t filesz, uint32_t memsz) {
    const std::size_t h = 52 + 32 * std::size_t(i);
    put32(h, 1); put32(h + 4, off); put32(h + 8, vaddr); put32(h + 12, paddr); put32(h + 16, filesz); put32(h + 20, memsz);
  };
  ph(0, 148, 0x08000000, 0x08000000, 8, 8);
  ph(1, 156, 0x20000000, 0x08000008, 4, 4);
  ph(2, 160, 0x20000004, 0x0800000C, 0, 64);
  for (int i = 0; i < 8; ++i) b[148 + i] = uint8_t(0x10 + i);
  for (int i = 0; i < 4; ++i) b[156 + i] = uint8_t(0xD0 + i);
  return b;
}

static void test_elf_load_addresses(void**) {
  const std::string p = write_bytes("tiny.elf", tiny_elf());
  const FirmwareImage img = load_firmware_image(p);
  assert_int_equal(img.format, ImageFormat::kElf);
  assert_int_equal(img.segments.size(), 1);  // .text and .data (at its LMA) are adjacent: merged
  assert_int_equal(img.segments[0].address, 0x08000000u);
  assert_int_equal(img.segments[0].data.size(), 12);
  assert_int_equal(img.segments[0].data[7], 0x17);
  assert_int_equal(img.segments[0].data[8], 0xD0);
  assert_int_equal(*img.entry, 0x08000005u);

  std::vector<uint8_t> bad = tiny_elf();
  bad[18] = 3;  // EM_386
  std::string q = write_bytes("x86.elf", bad);
  expect_error([&] { load_firmware_image(q); }, q, "offset 0x00000012: e_machine 3 is not ARM");
  bad = tiny_elf();
  bad[4] = 2;
  q = write_bytes("elf64.elf", bad);
  expect_error([&] { load_firmware_image(q); }, q, "not a 32-bit ELF");
  bad = tiny_elf();
  bad.resize(150);  // .text cut short
  q = write_bytes("cut.elf", bad);
  expect_error([&] { load_firmware_image(q); }, q, "run past the end of the file (150 bytes)");
  q = write_bytes("text.elf", {'h', 'e', 'l', 'l', 'o'});
  expect_error([&] { load_firmware_image(q); }, q, "not an ELF file");
}

// The firmware `make firmware` builds, in its three formats: the same bytes at the same address.
static void test_built_firmware_formats_agree(void**) {
  const std::string dir = std::string(SOFTGRASP_BUILD_DIR) + "/firmware/softgrasp-stm32f4.";
  if (access((dir + "elf").c_str(), R_OK) != 0 || access((dir + "hex").c_str(), R_OK) != 0) {
    std::printf("[  SKIPPED ] %s{elf,hex} not built (make firmware); the three-format check did not run\n", dir.c_str());
    skip();
  }
  const FirmwareImage elf = load_firmware_image(dir + "elf");
  const FirmwareImage bin = load_firmware_image(dir + "bin");
  const FirmwareImage hex = load_firmware_image(dir + "hex");
  assert_int_equal(elf.lowest_address(), 0x08000000u);  // the flash origin of firmware/ports/stm32f4/stm32f405.ld
  assert_int_equal(bin.segments.size(), 1);
  // ELF and HEX: the same segments; BIN: the same bytes with objcopy's 0x00 in any gap.
  assert_int_equal(elf.segments.size(), hex.segments.size());
  std::vector<uint8_t> flat(bin.segments[0].data.size(), 0x00);
  for (std::size_t i = 0; i < elf.segments.size(); ++i) {
    assert_int_equal(elf.segments[i].address, hex.segments[i].address);
    assert_true(elf.segments[i].data == hex.segments[i].data);
    assert_true(elf.segments[i].end() <= bin.highest_end());
    std::copy(elf.segments[i].data.begin(), elf.segments[i].data.end(), flat.begin() + (elf.segments[i].address - bin.lowest_address()));
  }
  assert_int_equal(elf.highest_end(), bin.highest_end());
  assert_true(flat == bin.segments[0].data);
}

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_bin_at_default_and_given_base),
      cmocka_unit_test(test_hex_records),
      cmocka_unit_test(test_hex_errors_name_the_line),
      cmocka_unit_test(test_elf_load_addresses),
      cmocka_unit_test(test_built_firmware_formats_agree),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
