#include "softgrasp/flash/flasher.hpp"

#include <algorithm>
#include <cstdio>
#include <map>

#include "softgrasp/common/error.hpp"

namespace softgrasp::flash {
namespace {

std::string hex32(uint32_t v) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%08X", v);
  return b;
}
std::string hex_pid(uint16_t v) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%03X", v);
  return b;
}

FlashResult fail(FlashResult r, FlashStatus s, const std::string& msg) {
  r.status = s;
  r.message = msg;
  return r;
}

FlashStatus status_of(BlStatus s) {
  switch (s) {
    case BlStatus::kNack: return FlashStatus::kNack;
    case BlStatus::kIoError: return FlashStatus::kIoError;
    default: return FlashStatus::kNoAnswer;
  }
}

}  // namespace

const char* to_string(FlashStatus s) {
  switch (s) {
    case FlashStatus::kOk: return "ok";
    case FlashStatus::kNoAnswer: return "no answer";
    case FlashStatus::kNack: return "NACK";
    case FlashStatus::kWrongChip: return "wrong chip";
    case FlashStatus::kUnknownChip: return "unknown chip";
    case FlashStatus::kTooLarge: return "image larger than flash";
    case FlashStatus::kDeviceReset: return "device reset";
    case FlashStatus::kVerifyMismatch: return "verify mismatch";
    case FlashStatus::kGoFailed: return "go failed";
    case FlashStatus::kIoError: return "serial I/O error";
  }
  return "?";
}

int exit_code(FlashStatus s) {
  if (s == FlashStatus::kOk) return 0;
  if (s == FlashStatus::kTooLarge) return 2;
  return 1;
}

FlashPlan plan_flash(const ChipInfo& chip, const FirmwareImage& image, bool mass_erase) {
  if (image.segments.empty()) throw InputError(image.path, "the image holds no bytes to flash");
  for (const ImageSegment& s : image.segments) {
    if (s.address < chip.flash_base || uint64_t(s.address) + s.data.size() > chip.flash_end())
      throw InputError(image.path, "image bytes at " + hex32(s.address) + ".." + hex32(s.end() - 1) + " (" +
                                       std::to_string(image.size_bytes()) + " bytes in all) lie outside the " +
                                       std::to_string(chip.flash_size_bytes / 1024) + " KiB flash of " + chip.name + " (" +
                                       hex32(chip.flash_base) + ".." + hex32(chip.flash_end() - 1) +
                                       "): the image is larger than the flash or linked for another address (--base for a .bin)");
  }
  FlashPlan plan;
  plan.mass_erase = mass_erase;
  plan.image_bytes = image.size_bytes();
  plan.go_address = image.lowest_address();
  // Sectors touched by any byte.
  std::vector<bool> touched(chip.sectors.size(), false);
  for (const ImageSegment& s : image.segments) {
    const int first = sector_index_of(chip, s.address), last = sector_index_of(chip, s.end() - 1);
    for (int i = first; i <= last; ++i) touched[std::size_t(i)] = true;
  }
  int erase_ms = 0;
  for (std::size_t i = 0; i < touched.size(); ++i)
    if (touched[i]) {
      plan.sectors.push_back(chip.sectors[i].number);
      erase_ms += chip.sectors[i].erase_max_ms;
    }
  plan.erase_timeout_ms = mass_erase ? chip.mass_erase_max_ms : erase_ms;
  // 256-byte-aligned windows, each written from its first to its last image byte (4-aligned).
  struct Window {
    std::vector<uint8_t> bytes = std::vector<uint8_t>(kMaxBlockBytes, 0xFF);
    std::vector<uint8_t> mask = std::vector<uint8_t>(kMaxBlockBytes, 0);
  };
  std::map<uint32_t, Window> windows;
  for (const ImageSegment& s : image.segments)
    for (std::size_t i = 0; i < s.data.size(); ++i) {
      const uint32_t a = s.address + static_cast<uint32_t>(i);
      Window& w = windows[a & ~uint32_t(kMaxBlockBytes - 1)];
      w.bytes[a & (kMaxBlockBytes - 1)] = s.data[i];
      w.mask[a & (kMaxBlockBytes - 1)] = 1;
    }
  for (auto& [base, w] : windows) {
    std::size_t first = 0, last = kMaxBlockBytes - 1;
    while (!w.mask[first]) ++first;
    while (!w.mask[last]) --last;
    first &= ~std::size_t(3);
    const std::size_t end = (last + 4) & ~std::size_t(3);
    WriteBlock b;
    b.address = base + static_cast<uint32_t>(first);
    b.data.assign(w.bytes.begin() + first, w.bytes.begin() + end);
    b.is_image.assign(w.mask.begin() + first, w.mask.begin() + end);
    plan.blocks.push_back(std::move(b));
  }
  return plan;
}

FlashResult flash_image(Stm32Bootloader& bl, const FirmwareImage& image, const FlashOptions& opt,
                        const FlashProgress& progress) {
  FlashResult r;
  auto report = [&](const char* phase, std::size_t done, std::size_t total) {
    if (progress) progress(phase, done, total);
  };
  BlStatus s = bl.sync();
  if (s != BlStatus::kOk)
    return fail(r, status_of(s), std::string("no answer to autobaud (0x7F, twice): ") + to_string(s) +
                                      "; is the board in its bootloader (BOOT0 high, then reset)?");
  BootloaderInfo info;
  if ((s = bl.get(info)) != BlStatus::kOk) return fail(r, status_of(s), std::string("Get (0x00): ") + to_string(s));
  r.bootloader_version = info.version;
  if ((s = bl.get_id(r.pid)) != BlStatus::kOk) return fail(r, status_of(s), std::string("Get ID (0x02): ") + to_string(s));
  const ChipInfo* chip = find_chip(r.pid);
  const ChipInfo* expected = find_chip(opt.expected_pid);
  const std::string expected_name = expected ? expected->name : "the expected part";
  if (!chip)
    return fail(r, FlashStatus::kUnknownChip, "the device's product id " + hex_pid(r.pid) +
                                                  " is not in the chip table (host/softgrasp/flash/chips.cpp): its flash layout is unknown");
  r.chip_name = chip->name;
  if (r.pid != opt.expected_pid && !opt.force)
    return fail(r, FlashStatus::kWrongChip, "the device is " + chip->name + " (product id " + hex_pid(r.pid) +
                                                "), the firmware is for " + expected_name + " (" + hex_pid(opt.expected_pid) +
                                                "): refusing; --force flashes it anyway");
  FlashPlan plan;
  try {
    plan = plan_flash(*chip, image, opt.mass_erase);
  } catch (const InputError& e) {
    return fail(r, FlashStatus::kTooLarge, e.what());
  }
  const bool legacy = !info.supports(kCmdExtendedErase);
  if (legacy && !info.supports(kCmdErase))
    return fail(r, FlashStatus::kNack, "the bootloader lists neither Erase (0x43) nor Extended Erase (0x44)");

  // A block that failed: resync when the device may be mid-command, then decide.
  auto recover = [&](BlStatus st, uint32_t address, const char* what, FlashStatus& out, std::string& msg) -> bool {
    if (st == BlStatus::kNack) return true;  // the device is waiting for a command again
    if (st == BlStatus::kIoError) {
      out = FlashStatus::kIoError;
      msg = std::string(what) + " at " + hex32(address) + ": serial I/O error";
      return false;
    }
    if (bl.resync() == BlStatus::kOk) return true;
    // Silent to every filler: either gone, or reset and waiting for autobaud.
    if (bl.sync() == BlStatus::kOk) {
      out = FlashStatus::kDeviceReset;
      msg = std::string("the device reset during the ") + what + " at " + hex32(address) +
            " (it answers autobaud again: the bootloader restarted); the flash holds an incomplete image: run softgrasp-flash again";
    } else {
      out = FlashStatus::kNoAnswer;
      msg = std::string("the device stopped answering during the ") + what + " at " + hex32(address);
    }
    return false;
  };

  if (!opt.verify_only) {
    report("erase", 0, plan.mass_erase ? 1 : plan.sectors.size());
    const int timeout = plan.erase_timeout_ms + opt.erase_margin_ms;
    s = plan.mass_erase ? bl.mass_erase(timeout, legacy) : bl.erase_pages(plan.sectors, timeout, legacy);
    if (s != BlStatus::kOk)
      return fail(r, status_of(s), std::string(plan.mass_erase ? "mass erase" : "erase of sectors") + ": " + to_string(s) +
                                       (s == BlStatus::kNack ? " (write-protected or read-protected flash?)" : ""));
    r.erased_sectors = plan.sectors;
    if (plan.mass_erase) {
      r.erased_sectors.clear();
      for (const FlashSector& sec : chip->sectors) r.erased_sectors.push_back(sec.number);
    }
    report("erase", plan.mass_erase ? 1 : plan.sectors.size(), plan.mass_erase ? 1 : plan.sectors.size());

    std::size_t done = 0;
    for (const WriteBlock& b : plan.blocks) {
      BlStatus last = BlStatus::kOk;
      int attempt = 0;
      for (; attempt <= opt.block_retries; ++attempt) {
        last = bl.write_memory(b.address, b.data.data(), b.data.size());
        if (last == BlStatus::kOk) break;
        ++r.block_retries;
        FlashStatus st = FlashStatus::kOk;
        std::string msg;
        if (!recover(last, b.address, "write", st, msg)) return fail(r, st, msg);
      }
      if (last != BlStatus::kOk)
        return fail(r, status_of(last), "the write of " + std::to_string(b.data.size()) + " bytes at " + hex32(b.address) + " failed " +
                                            std::to_string(attempt) + " times (" + to_string(last) +
                                            "); is the flash write-protected?");
      done += b.data.size();
      r.bytes_written = done;
      report("write", done, plan.image_bytes > done ? plan.image_bytes : done);
    }
  }

  // Read back and compare every block.
  std::size_t done = 0, total = 0;
  for (const WriteBlock& b : plan.blocks) total += b.data.size();
  std::vector<uint8_t> back(kMaxBlockBytes);
  for (const WriteBlock& b : plan.blocks) {
    BlStatus last = BlStatus::kOk;
    int attempt = 0;
    for (; attempt <= opt.block_retries; ++attempt) {
      last = bl.read_memory(b.address, back.data(), b.data.size());
      if (last == BlStatus::kOk) break;
      ++r.block_retries;
      FlashStatus st = FlashStatus::kOk;
      std::string msg;
      if (!recover(last, b.address, "read-back", st, msg)) return fail(r, st, msg);
    }
    if (last != BlStatus::kOk)
      return fail(r, status_of(last), "reading back " + hex32(b.address) + " failed " + std::to_string(attempt) + " times (" +
                                          to_string(last) + "); is the flash read-protected?");
    std::size_t differ = 0, first = 0;
    for (std::size_t i = 0; i < b.data.size(); ++i)
      if (b.is_image[i] && back[i] != b.data[i]) {
        if (differ++ == 0) first = i;
      }
    if (differ) {
      char msg[200];
      std::snprintf(msg, sizeof msg, "verify failed at 0x%08X: expected 0x%02X, read back 0x%02X (%zu of %zu bytes differ in the block at 0x%08X)",
                    b.address + static_cast<uint32_t>(first), b.data[first], back[first], differ, b.data.size(), b.address);
      return fail(r, FlashStatus::kVerifyMismatch,
                  std::string(msg) + (opt.verify_only ? "" : "; the flash does not hold the image: run softgrasp-flash again"));
    }
    done += b.data.size();
    r.bytes_verified = done;
    report("verify", done, total);
  }
  if (opt.go && (s = bl.go(plan.go_address)) != BlStatus::kOk)
    return fail(r, FlashStatus::kGoFailed, "the image is written and verified, but Go " + hex32(plan.go_address) + ": " + to_string(s));
  r.status = FlashStatus::kOk;
  char msg[200];
  std::snprintf(msg, sizeof msg, "%s %zu bytes verified on %s (bootloader v%u.%u)%s", opt.verify_only ? "verify only:" : "flashed",
                plan.image_bytes, chip->name.c_str(), info.version >> 4, info.version & 0xF, opt.go ? ", started" : "");
  r.message = msg;
  return r;
}

}  // namespace softgrasp::flash
