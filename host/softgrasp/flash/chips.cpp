#include "softgrasp/flash/chips.hpp"

namespace softgrasp::flash {
namespace {

// STM32F4 sector layout (RM0090 table 5 / RM0368 table 5): 16, 16, 16, 16, 64, then 128 KiB
// sectors up to the flash size. Worst-case erase times at x32 parallelism from the STM32F405
// datasheet (DS8626 table 40): 16 KiB 800 ms, 64 KiB 2.4 s, 128 KiB 4 s; mass erase 32 s.
ChipInfo f4(uint16_t pid, const char* name, uint32_t size_kib) {
  ChipInfo c;
  c.pid = pid;
  c.name = name;
  c.flash_size_bytes = size_kib * 1024u;
  uint32_t addr = c.flash_base;
  uint16_t n = 0;
  const uint32_t small[] = {16, 16, 16, 16, 64};
  for (uint32_t kib : small) {
    if (addr - c.flash_base >= c.flash_size_bytes) break;
    c.sectors.push_back({n++, addr, kib * 1024u, kib == 64 ? 2400 : 800});
    addr += kib * 1024u;
  }
  while (addr - c.flash_base < c.flash_size_bytes) {
    c.sectors.push_back({n++, addr, 128u * 1024u, 4000});
    addr += 128u * 1024u;
  }
  c.mass_erase_max_ms = 32000;
  return c;
}

// STM32F1 pages (RM0008 3.3.3): uniform pages; page erase max 40 ms, mass erase 40 ms (DS5319).
ChipInfo f1(uint16_t pid, const char* name, uint32_t size_kib, uint32_t page_bytes) {
  ChipInfo c;
  c.pid = pid;
  c.name = name;
  c.flash_size_bytes = size_kib * 1024u;
  for (uint32_t off = 0; off < c.flash_size_bytes; off += page_bytes)
    c.sectors.push_back({static_cast<uint16_t>(off / page_bytes), c.flash_base + off, page_bytes, 40});
  c.mass_erase_max_ms = 1000;
  return c;
}

}  // namespace

const std::vector<ChipInfo>& known_chips() {
  static const std::vector<ChipInfo> chips = {
      f4(kPidStm32F405, "STM32F405/407/415/417", 1024),
      f4(0x423, "STM32F401xB/C", 256),
      f4(0x433, "STM32F401xD/E", 512),
      f4(0x431, "STM32F411xC/E", 512),
      f1(0x410, "STM32F101/102/103 medium-density", 128, 1024),
  };
  return chips;
}

const ChipInfo* find_chip(uint16_t pid) {
  for (const ChipInfo& c : known_chips())
    if (c.pid == pid) return &c;
  return nullptr;
}

int sector_index_of(const ChipInfo& chip, uint32_t address) {
  for (std::size_t i = 0; i < chip.sectors.size(); ++i) {
    const FlashSector& s = chip.sectors[i];
    if (address >= s.address && address - s.address < s.size_bytes) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace softgrasp::flash
