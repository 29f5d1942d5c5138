// The STM32 parts softgrasp-flash knows: product id (AN3155 Get ID, the DBGMCU_IDCODE DEV_ID) ->
// name, flash base and size, and the erase units the bootloader's (Extended) Erase numbers.
// On STM32F4 the bootloader erases SECTORS (RM0090 3.3: 4 x 16 KiB, 1 x 64 KiB, 7 x 128 KiB in
// the 1 MiB parts); on STM32F1 PAGES of 1 or 2 KiB.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace softgrasp::flash {

struct FlashSector {
  uint16_t number;          // what Extended Erase takes
  uint32_t address;         // first byte
  uint32_t size_bytes;
  int erase_max_ms;         // datasheet worst case, bounds the erase timeout
};

struct ChipInfo {
  uint16_t pid = 0;
  std::string name;
  uint32_t flash_base = 0x08000000u;
  uint32_t flash_size_bytes = 0;
  std::vector<FlashSector> sectors;
  int mass_erase_max_ms = 0;
  uint32_t flash_end() const { return flash_base + flash_size_bytes; }  // one past the last byte
};

constexpr uint16_t kPidStm32F405 = 0x413;  // STM32F405/407/415/417 (RM0090 38.6.1 DEV_ID)

// The chip with this product id, or nullptr when the table does not know it.
const ChipInfo* find_chip(uint16_t pid);
const std::vector<ChipInfo>& known_chips();

// Index into chip.sectors of the sector holding address, or -1 outside the flash.
int sector_index_of(const ChipInfo& chip, uint32_t address);

}  // namespace softgrasp::flash
