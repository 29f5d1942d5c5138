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

// to_string(s), with the port's own reason for an I/O error ("the port hung up ...").
std::string why(const Stm32Bootloader& bl, BlStatus s) {
  std::string w = to_string(s);
  if (s == BlStatus::kIoError && !bl.port_error().empty()) w += ": " + bl.port_error();
  return w;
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
    case FlashStatus::kLineErrors: return "unreliable serial line";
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
    return fail(r, status_of(s), std::string("no answer to autobaud (0x7F, twice): ") + why(bl, s) +
                                      "; is the board in its bootloader (BOOT0 high, then reset)?");
  BootloaderInfo info;
  if ((s = bl.get(info)) != BlStatus::kOk) return fail(r, status_of(s), std::string("Get (0x00): ") + why(bl, s));
  r.bootloader_version = info.version;
  if ((s = bl.get_id(r.pid)) != BlStatus::kOk) return fail(r, status_of(s), std::string("Get ID (0x02): ") + why(bl, s));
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
      msg = std::string(what) + " at " + hex32(address) + ": " + why(bl, st);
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
    const std::string erase_what = plan.mass_erase ? "mass erase" : "erase of sectors";
    for (int attempt = 0;; ++attempt) {
      s = plan.mass_erase ? bl.mass_erase(timeout, legacy) : bl.erase_pages(plan.sectors, timeout, legacy);
      if (s == BlStatus::kOk) break;
      if (attempt == opt.block_retries)
        return fail(r, status_of(s), erase_what + " failed " + std::to_string(attempt + 1) + " times (" + why(bl, s) + ")" +
                                         (s == BlStatus::kNack ? "; is the flash write-protected or read-protected?" : ""));
      if (s == BlStatus::kIoError) return fail(r, FlashStatus::kIoError, erase_what + ": " + why(bl, s));
      FlashStatus st = FlashStatus::kOk;
      std::string msg;
      if (!recover(s, plan.go_address, erase_what.c_str(), st, msg)) return fail(r, st, msg);
      ++r.erase_retries;
    }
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
  std::vector<uint8_t> back(kMaxBlockBytes), first_read(kMaxBlockBytes);
  // One Read Memory of block b into out, with the retries of a block; false with r failed.
  auto read_block = [&](const WriteBlock& b, uint8_t* out, FlashResult& res) -> bool {
    BlStatus last = BlStatus::kOk;
    int attempt = 0;
    for (; attempt <= opt.block_retries; ++attempt) {
      last = bl.read_memory(b.address, out, b.data.size());
      if (last == BlStatus::kOk) return true;
      ++res.block_retries;
      FlashStatus st = FlashStatus::kOk;
      std::string msg;
      if (!recover(last, b.address, "read-back", st, msg)) {
        res = fail(res, st, msg);
        return false;
      }
    }
    res = fail(res, status_of(last), "reading back " + hex32(b.address) + " failed " + std::to_string(attempt) + " times (" +
                                         why(bl, last) + "); is the flash read-protected?");
    return false;
  };
  auto differing = [](const WriteBlock& b, const uint8_t* got, std::size_t* first) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < b.data.size(); ++i)
      if (b.is_image[i] && got[i] != b.data[i] && n++ == 0) *first = i;
    return n;
  };
  for (const WriteBlock& b : plan.blocks) {
    if (!read_block(b, back.data(), r)) return r;
    std::size_t first = 0, differ = differing(b, back.data(), &first);
    // A block that differs is read again before it is judged (AN3155 reads carry no checksum: a
    // byte corrupted on the line looks like a byte wrong in flash). The same bytes twice: the
    // flash holds them. A read that matches: the line corrupted the first. Reads that disagree
    // with each other every time: the line is unreliable.
    bool confirmed = false;
    for (int again = 1; differ && again < opt.verify_reads; ++again) {
      std::copy(back.begin(), back.begin() + static_cast<long>(b.data.size()), first_read.begin());
      ++r.verify_rereads;
      if (!read_block(b, back.data(), r)) return r;
      differ = differing(b, back.data(), &first);
      if (differ && std::equal(back.begin(), back.begin() + static_cast<long>(b.data.size()), first_read.begin())) {
        confirmed = true;
        break;
      }
    }
    if (differ && !confirmed)
      return fail(r, FlashStatus::kLineErrors,
                  "the block at " + hex32(b.address) + " read back differently on each of " + std::to_string(opt.verify_reads) +
                      " reads: bytes are corrupted on the serial line (a lower --baud, a shorter cable, a common ground?)");
    if (differ) {
      char msg[240];
      std::snprintf(msg, sizeof msg, "verify failed at 0x%08X: expected 0x%02X, read back 0x%02X twice (%zu of %zu bytes differ in the block at 0x%08X)",
                    b.address + static_cast<uint32_t>(first), b.data[first], back[first], differ, b.data.size(), b.address);
      return fail(r, FlashStatus::kVerifyMismatch,
                  std::string(msg) + (opt.verify_only ? "" : "; the flash does not hold the image: run softgrasp-flash again"));
    }
    done += b.data.size();
    r.bytes_verified = done;
    report("verify", done, total);
  }
  if (opt.go && (s = bl.go(plan.go_address)) != BlStatus::kOk)
    return fail(r, FlashStatus::kGoFailed, "the image is written and verified, but Go " + hex32(plan.go_address) + ": " + why(bl, s));
  r.status = FlashStatus::kOk;
  char msg[200];
  std::snprintf(msg, sizeof msg, "%s %zu bytes verified on %s (bootloader v%u.%u)%s", opt.verify_only ? "verify only:" : "flashed",
                plan.image_bytes, chip->name.c_str(), info.version >> 4, info.version & 0xF, opt.go ? ", started" : "");
  r.message = msg;
  return r;
}

}  // namespace softgrasp::flash
