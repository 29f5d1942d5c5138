/* port_qemu.c - the port contract (port.h) on QEMU's netduinoplus2 (an emulated STM32F405;
 * docs/qemu.md). No clock set-up (the RCC model reads as zero: waiting for its
 * ready flags would spin forever), SysTick at 1 kHz from the 168 MHz core clock, no CAN
 * controller in QEMU: CAN frames travel as SLCAN lines (slcan.h) on USART1 (serial0), the
 * finger servo buses on USART2, USART3, UART4 (serial1..3). Reception by RXNE interrupt; the
 * idle loop sleeps in WFI (polling the status registers starves SysTick in the emulator).
 * Transmission writes DR after a bounded wait on TXE (QEMU sends synchronously).
 * The rates are lowered (ft poll, servo period, telemetry) because the emulated USARTs move
 * about 15-27 KiB/s; the timeouts are widened for the socket round trips. The independent
 * watchdog reads as zero in QEMU: the kick is a no-op here.
 */
#include <string.h>

#include "port_bounds.h"
#include "../stm32f4/stm32f4_regs.h"
#include "port.h"
#include "softgrasp_fw/hand.h"
#include "softgrasp_fw/sg_fifo.h"
#include "softgrasp_fw/slcan.h"

#if SG_PORT != SG_PORT_QEMU
#error "port_qemu.c is the QEMU port: build it with -DSG_PORT=SG_PORT_QEMU"
#endif

#define QEMU_SYSCLK_HZ 168000000u /* netduinoplus2's fixed SYSCLK */
#define TXE_TIMEOUT_LOOPS 10000u  /* TXE is always set in QEMU 7.2; the bound guards a stuck model */

static const uint32_t kServoBase[SG_NUM_FINGERS] = {USART2_BASE, USART3_BASE, UART4_BASE};

static struct {
  volatile uint32_t ms;
  sg_byte_fifo_t can_rx;                 /* SLCAN bytes from USART1 */
  sg_byte_fifo_t servo_rx[SG_NUM_FINGERS];
  uint32_t n_tx_timeouts;
} g;

static void uart_init(uint32_t base, unsigned irq) {
  USART_CR1(base) = USART_CR1_UE | USART_CR1_TE | USART_CR1_RE | USART_CR1_RXNEIE;
  sg_nvic_enable(irq);
}

static void uart_write(uint32_t base, const uint8_t *b, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    uint32_t loops = TXE_TIMEOUT_LOOPS;
    while (!(USART_SR(base) & USART_SR_TXE) && --loops) {}
    if (!loops) { g.n_tx_timeouts++; return; }
    USART_DR(base) = b[i];
  }
}

/* RX: reading DR clears RXNE, and QEMU may hand over the next byte during that read: loop
   while RXNE, and never clear RXNE by writing SR after the read (that would drop the byte
   just delivered - a race the emulator exposed). */
static void uart_rx_irq(uint32_t base, sg_byte_fifo_t *fifo) {
  for (unsigned guard = 0; guard < SG_BYTE_FIFO_CAP && (USART_SR(base) & USART_SR_RXNE); ++guard)
    (void)sg_byte_fifo_push(fifo, (uint8_t)USART_DR(base));
}

void SysTick_Handler(void);
void SysTick_Handler(void) { g.ms++; }
void USART1_IRQHandler(void);
void USART1_IRQHandler(void) { uart_rx_irq(USART1_BASE, &g.can_rx); }
void USART2_IRQHandler(void);
void USART2_IRQHandler(void) { uart_rx_irq(USART2_BASE, &g.servo_rx[0]); }
void USART3_IRQHandler(void);
void USART3_IRQHandler(void) { uart_rx_irq(USART3_BASE, &g.servo_rx[1]); }
void UART4_IRQHandler(void);
void UART4_IRQHandler(void) { uart_rx_irq(UART4_BASE, &g.servo_rx[2]); }

bool port_can_send(const sg_can_frame_t *frame) {
  char line[SG_SLCAN_MAX_LINE];
  const size_t n = sg_slcan_encode(frame, line, sizeof line);
  if (!n) return false;
  uart_write(USART1_BASE, (const uint8_t *)line, n);
  return true;
}

bool port_servo_send(uint8_t finger, const uint8_t *bytes, size_t n) {
  if (finger >= SG_NUM_FINGERS) return false;
  uart_write(kServoBase[finger], bytes, n);
  return true;
}

void port_watchdog_kick(void) {}

uint32_t port_boot_flags(void) { return 0; }

int main(void) {
  static sg_hand_config_t cfg;
  static sg_hand_t hand;
  static sg_slcan_parser_t slcan;
  uart_init(USART1_BASE, IRQ_USART1);
  uart_init(USART2_BASE, IRQ_USART2);
  uart_init(USART3_BASE, IRQ_USART3);
  uart_init(UART4_BASE, IRQ_UART4);
  SYST_RVR = QEMU_SYSCLK_HZ / SG_TICK_HZ - 1u;
  SYST_CVR = 0;
  SYST_CSR = SYST_CSR_CLKSOURCE | SYST_CSR_TICKINT | SYST_CSR_ENABLE;
  sg_hand_default_config(&cfg);
  cfg.ft_poll_period_ticks = 30;   /* 33 Hz per sensor */
  cfg.servo_period_ticks = 10;     /* 100 Hz per finger bus */
  cfg.tlm_period_ms = 100;
  cfg.status_period_ms = 100;
  cfg.overrun_ms = 50;             /* emulator wall-clock jitter (+-3-30 % in QEMU 7.2) */
  /* The host refreshes COMMAND every 40 ms on this link (hil/qemu_target.hpp), not 10 ms: the
   * stale bounds keep the POSIX build's ratio to the period (HOLD after ~7 periods, RELEASE
   * after 5x that) rather than its 100 ms, which would be 2.5 periods here. */
  cfg.sup.stale_hold_ms = 300;
  cfg.sup.stale_release_ms = 1500;
  for (unsigned f = 0; f < SG_NUM_FINGERS; ++f) {
    cfg.finger[f].bus.reply_timeout_ms = SG_QEMU_SERVO_REPLY_TIMEOUT_MS;
    /* At 100 Hz servo updates and 33 Hz force readings the loop cannot damp the closing impact:
     * with the servos at full speed the apple's true peaks were 14-22 N (255-296 kPa against
     * its 290 kPa) for 5.2 N commanded. The servos cap the joint speed themselves instead:
     * 200 x 0.111 rpm = 2.3 rad/s (300: peaks 9-14.5 N, 226-261 kPa; 200: 11-14 N, at most
     * 260 kPa over the seven scenarios, with the HIL's QEMU force limit of 0.7). */
    cfg.finger[f].bus.moving_speed_units = 200;
    cfg.finger[f].ft.response_timeout_ms = 50;
    cfg.finger[f].ft.silent_ms = SG_QEMU_FT_SILENT_MS;
    cfg.finger[f].ft.tare_samples = 4;
  }
  sg_slcan_parser_reset(&slcan);
  sg_hand_init(&hand, &cfg, g.ms, port_boot_flags());
  uint32_t done = g.ms;
  for (;;) {
    while (g.ms == done) sg_wfi();
    const uint32_t now = g.ms;
    done = now;
    uint8_t b;
    sg_can_frame_t f;
    while (sg_byte_fifo_pop(&g.can_rx, &b))
      if (sg_slcan_feed(&slcan, b, &f) == SG_SLCAN_FRAME) sg_hand_can_rx(&hand, &f, now);
    for (uint8_t fi = 0; fi < SG_NUM_FINGERS; ++fi) {
      uint8_t buf[64];
      size_t n = 0;
      while (n < sizeof buf && sg_byte_fifo_pop(&g.servo_rx[fi], &buf[n])) n++;
      if (n) sg_hand_servo_rx(&hand, fi, buf, n);
    }
    sg_hand_tick(&hand, now);
  }
}
