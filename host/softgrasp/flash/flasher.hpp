// The flashing procedure on top of the AN3155 client (stm32_bootloader.hpp):
//   sync (0x7F) -> Get (version, commands) -> Get ID (refuse another chip unless forced)
//   -> plan: the sectors the image touches (or a mass erase), the 256-byte write blocks
//   -> erase (a NACK: retried as a block is) -> write every block (a NACK or a lost byte: resync
//   and retry that block) -> read back every block and compare (a block that differs is read
//   again: a byte corrupted on the line is not a flash that differs) -> Go to the vector table.
// A port that hangs up (an unplugged adapter) ends the run at once with kIoError.
// Success means the read-back matched: nothing else returns FlashStatus::kOk.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "softgrasp/flash/chips.hpp"
#include "softgrasp/flash/image.hpp"
#include "softgrasp/flash/stm32_bootloader.hpp"

namespace softgrasp::flash {

struct WriteBlock {
  uint32_t address = 0;            // 4-aligned
  std::vector<uint8_t> data;       // <= 256 bytes, a multiple of 4, gaps of the image 0xFF
  std::vector<uint8_t> is_image;   // 1 where data[i] is an image byte (0: padding)
};

struct FlashPlan {
  bool mass_erase = false;
  std::vector<uint16_t> sectors;   // Extended Erase numbers, ascending
  std::vector<WriteBlock> blocks;  // ascending addresses, each within one 256-byte-aligned window
  uint32_t go_address = 0;         // the lowest image address: its vector table (SP, reset PC)
  int erase_timeout_ms = 0;        // sum of the datasheet worst cases + margin
  std::size_t image_bytes = 0;
};

// Throws InputError(image.path, ...) when a byte of the image lies outside the chip's flash.
FlashPlan plan_flash(const ChipInfo& chip, const FirmwareImage& image, bool mass_erase);

struct FlashOptions {
  bool mass_erase = false;
  bool force = false;          // flash a known chip other than expected_pid
  bool go = true;
  bool verify_only = false;    // no erase, no write: read back and compare only
  uint16_t expected_pid = kPidStm32F405;
  int block_retries = 3;       // per block and for the erase, after a NACK or a timeout
  int verify_reads = 3;        // reads of a block whose read-back differs, before judging it
  int erase_margin_ms = 2000;
};

enum class FlashStatus {
  kOk,
  kNoAnswer,        // no ACK to autobaud, or the device went silent
  kNack,            // a command NACKed beyond the retries
  kWrongChip,       // Get ID is not the expected part (and no --force)
  kUnknownChip,     // Get ID not in the chip table
  kTooLarge,        // the image does not fit the chip's flash (bad input)
  kDeviceReset,     // the device restarted in the middle (answers autobaud again)
  kVerifyMismatch,  // read-back differs, the same way on a second read
  kLineErrors,      // read-backs of one block disagree with each other: the line corrupts bytes
  kGoFailed,        // verified, but Go was refused
  kIoError,
};
const char* to_string(FlashStatus s);
int exit_code(FlashStatus s);  // 0 ok, 2 bad input (kTooLarge), 1 every device error

struct FlashResult {
  FlashStatus status = FlashStatus::kIoError;
  std::string message;  // what happened, naming the address/block and what to do
  uint16_t pid = 0;
  std::string chip_name;
  uint8_t bootloader_version = 0;
  std::vector<uint16_t> erased_sectors;
  std::size_t bytes_written = 0, bytes_verified = 0;
  int block_retries = 0;  // retried blocks (NACK or resync)
  int erase_retries = 0;  // erase requests sent again (NACK or resync)
  int verify_rereads = 0; // blocks read again because a read-back differed from the image
};

// phase: "erase" (units: sectors), "write", "verify" (units: bytes).
using FlashProgress = std::function<void(const char* phase, std::size_t done, std::size_t total)>;

FlashResult flash_image(Stm32Bootloader& bl, const FirmwareImage& image, const FlashOptions& opt,
                        const FlashProgress& progress = {});

}  // namespace softgrasp::flash
