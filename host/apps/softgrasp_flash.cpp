// softgrasp-flash: flash the hand's firmware over the STM32 ROM bootloader (AN3155, UART 8E1).
//   softgrasp-flash [--port DEV] [--baud N] [--list] [--mass-erase] [--force] [--no-go]
//                   [--base ADDR] [--boot-seq dtr-rts|none] [--verify-only]
//                   [--autobaud-timeout-ms N] [--timeout-ms N] [--erase-margin-ms N] [--retries N] IMAGE
// Exit codes: 0 the image was written and its read-back matched (or, --verify-only, matched);
// 1 a device error (no answer, NACK, wrong or unknown chip, reset mid-write, verify mismatch,
// serial I/O); 2 bad input (unreadable image, image larger than the flash, bad arguments).
#include <CLI/CLI.hpp>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <thread>

#include "softgrasp/common/error.hpp"
#include "softgrasp/common/progress_bar.hpp"
#include "softgrasp/flash/flasher.hpp"
#include "softgrasp/flash/image.hpp"
#include "softgrasp/serial/serial_port.hpp"
#include "tool_main.hpp"

namespace {

using namespace softgrasp;
using namespace softgrasp::flash;

constexpr int kExitOk = 0, kExitDevice = 1, kExitBadInput = 2;

int list_ports() {
  const auto ports = list_serial_ports();
  if (ports.empty()) {
    std::printf("no serial ports found\n");
    return kExitOk;
  }
  for (const SerialPortInfo& p : ports) {
    if (p.transport == "usb" && p.usb_vid >= 0)
      std::printf("%-16s usb %04x:%04x  %s%s%s\n", p.name.c_str(), p.usb_vid, p.usb_pid, p.description.c_str(),
                  p.usb_serial.empty() ? "" : "  serial ", p.usb_serial.c_str());
    else
      std::printf("%-16s %-13s %s\n", p.name.c_str(), p.transport.c_str(), p.description.c_str());
  }
  return kExitOk;
}

uint32_t parse_address(const std::string& text) {
  try {
    std::size_t used = 0;
    const unsigned long long v = std::stoull(text, &used, 0);
    if (used != text.size() || v > 0xFFFFFFFFull) throw std::out_of_range("");
    return static_cast<uint32_t>(v);
  } catch (const std::exception&) {
    throw InputError("--base", "'" + text + "' is not a 32-bit address (e.g. 0x08000000)");
  }
}

void sleep_ms(int ms) { std::this_thread::sleep_for(std::chrono::milliseconds(ms)); }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Flash STM32 firmware over the ROM bootloader (AN3155 UART, 8E1).\n"
               "Exit codes: 0 written and read back identical; 1 device error (no answer, NACK, wrong chip, "
               "reset mid-write, verify mismatch); 2 bad input (unreadable image, too large, bad arguments)."};
  softgrasp::tool::prepare_app(app, "softgrasp-flash");
  std::string port, image_path, base_text = "0x08000000", boot_seq = "none";
  int baud = 115200;
  bool list = false, mass_erase = false, force = false, no_go = false, verify_only = false;
  app.add_option("--port", port, "serial port of the USB-UART adapter, e.g. /dev/ttyUSB0");
  // AN2606: the STM32F4's ROM bootloader autobauds its USART from 1200 to 115200 bit/s only.
  app.add_option("--baud", baud, "bit rate, 1200..115200 (the ROM bootloader autobauds within that range; default 115200)")
      ->check(CLI::Validator(
          [](std::string& v) {
            const long b = std::strtol(v.c_str(), nullptr, 10);
            return b >= 1200 && b <= 115200 ? std::string()
                                            : "the STM32 ROM bootloader's USART autobauds from 1200 to 115200 bit/s (AN2606), got " + v;
          },
          "1200..115200"));
  app.add_flag("--list", list, "list serial ports (USB vendor:product ids, descriptions) and exit");
  app.add_flag("--mass-erase", mass_erase, "erase the whole flash instead of only the sectors the image needs");
  app.add_flag("--force", force, "flash a known chip other than the STM32F405 the firmware is built for");
  app.add_flag("--no-go", no_go, "do not start the firmware after verifying it");
  CLI::Option* base_opt =
      app.add_option("--base", base_text, "load address of a raw .bin image (default 0x08000000; ELF and HEX carry their own)");
  BootloaderTimeouts timeouts;
  int retries = FlashOptions{}.block_retries, erase_margin_ms = FlashOptions{}.erase_margin_ms;
  app.add_option("--autobaud-timeout-ms", timeouts.autobaud_ms, "wait for the ACK of 0x7F [ms]")
      ->check(CLI::Range(1, 60000));
  app.add_option("--timeout-ms", timeouts.ack_ms,
                 "wait for each ACK, Read Memory data, Write Memory block and Go [ms] (slow adapters, long cables)")
      ->check(CLI::Range(1, 60000));
  app.add_option("--erase-margin-ms", erase_margin_ms,
                 "added to the datasheet worst-case erase time of the sectors erased [ms]")
      ->check(CLI::Range(0, 600000));
  app.add_option("--retries", retries, "attempts per 256-byte block after a NACK or timeout")->check(CLI::Range(0, 100));
  app.add_option("--boot-seq", boot_seq, "dtr-rts: RTS drives BOOT0, DTR drives NRST (reset into the bootloader first)")
      ->check(CLI::IsMember({"dtr-rts", "none"}));
  app.add_flag("--verify-only", verify_only, "only read back and compare, write nothing");
  app.add_option("IMAGE", image_path, "firmware image: ELF, BIN or Intel HEX");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return softgrasp::tool::parse_exit("softgrasp-flash", app, e);
  }
  if (list) return list_ports();
  try {
    if (image_path.empty()) throw InputError("IMAGE", "no firmware image given (softgrasp-flash --port DEV IMAGE)");
    if (port.empty()) throw InputError("--port", "no serial port given; `softgrasp-flash --list` shows the ports");
    const FirmwareImage image = load_firmware_image(image_path, parse_address(base_text));
    if (base_opt->count() > 0 && image.format != ImageFormat::kBin)
      throw InputError("--base", std::string("applies to a raw .bin image only; ") + image_path + " is " +
                                     to_string(image.format) + ", which carries its own load addresses: drop --base");
    timeouts.read_ms = timeouts.write_ms = timeouts.go_ms = timeouts.ack_ms;
    // Refuse an image that cannot fit the expected part before touching the device.
    (void)plan_flash(*find_chip(kPidStm32F405), image, mass_erase);

    SerialSettings settings;
    settings.baud = baud;
    settings.parity = Parity::kEven;  // AN3155: 8 data bits, even parity, 1 stop bit
    auto sp = open_serial_port(port, settings);
    if (boot_seq == "dtr-rts") {
      // BOOT0 high (RTS), pulse NRST low (DTR), give the ROM bootloader time to start.
      sp->set_rts(true);
      sp->set_dtr(true);
      sleep_ms(20);
      sp->set_dtr(false);
      sleep_ms(50);
    }
    Stm32Bootloader bl(*sp, timeouts);
    FlashOptions opt;
    opt.mass_erase = mass_erase;
    opt.force = force;
    opt.go = !no_go;
    opt.verify_only = verify_only;
    opt.block_retries = retries;
    opt.erase_margin_ms = erase_margin_ms;
    std::unique_ptr<ProgressBar> bar;
    std::string bar_phase;
    const bool tty = isatty(STDERR_FILENO) == 1;
    auto progress = [&](const char* phase, std::size_t done, std::size_t total) {
      if (!tty) return;
      if (bar_phase != phase) {
        if (bar) bar->finish();
        bar = std::make_unique<ProgressBar>(phase, total, true);
        bar_phase = phase;
      }
      const std::size_t have = bar->done_units();
      if (done > have) bar->add(done - have);
    };
    std::fprintf(stderr, "softgrasp-flash: %s (%s, %zu bytes at 0x%08X) -> %s at %d bit/s 8E1\n", image_path.c_str(),
                 to_string(image.format), image.size_bytes(), image.lowest_address(), port.c_str(), baud);
    const FlashResult r = flash_image(bl, image, opt, progress);
    if (bar) bar->finish();
    if (boot_seq == "dtr-rts") {
      // BOOT0 low again, so that the next reset starts the application; reset now if not started.
      sp->set_rts(false);
      if (no_go) {
        sp->set_dtr(true);
        sleep_ms(20);
        sp->set_dtr(false);
      }
    }
    if (r.status != FlashStatus::kOk) {
      std::fprintf(stderr, "softgrasp-flash: %s: %s: %s\n", port.c_str(), to_string(r.status), r.message.c_str());
      return exit_code(r.status);
    }
    std::printf("%s; erased sectors:", r.message.c_str());
    if (opt.verify_only) std::printf(" none (verify only)");
    else if (opt.mass_erase) std::printf(" (mass erase)");
    for (uint16_t n : r.erased_sectors) std::printf(" %u", n);
    std::printf("; retried blocks: %d; erase retries: %d; blocks read again: %d\n", r.block_retries, r.erase_retries, r.verify_rereads);
    return kExitOk;
  } catch (const InputError& e) {
    std::fprintf(stderr, "softgrasp-flash: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "softgrasp-flash: internal error: %s\n", e.what());
    return kExitDevice;
  }
}
