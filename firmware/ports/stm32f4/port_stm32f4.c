/* port_stm32f4.c - the port contract (port.h) on a real STM32F405 (RM0090), no vendor HAL.
 *   clock   HSE 8 MHz -> PLL (M 8, N 336, P 2, Q 7) = 168 MHz SYSCLK, AHB 168, APB1 42, APB2 84;
 *           flash 5 wait states + prefetch/caches; every ready flag waited on with a bound; on
 *           a timeout the MCU stays on HSI 16 MHz, the peripherals are set up for the clock
 *           actually running, and SG_BOOT_CLOCK_FAULT is reported (-> SG_FAULT_CONFIG).
 *   CAN1    PA11 RX / PA12 TX (AF9), 1 Mbit/s, sample point 85.7 %; filters: bank 0 passes
 *           0x000-0x07F (F/T sensors), bank 1 0x100-0x17F (host), both to FIFO 0; FIFO 0
 *           message-pending interrupt; automatic bus-off management (ABOM), bus-off reported
 *           by the status-change interrupt; TX through three mailboxes + a software FIFO.
 *   servos  finger 0 USART1 PA9, finger 1 USART2 PA2, finger 2 USART6 PC6: single-wire
 *           half-duplex (HDSEL), 1 Mbit/s 8N1, TX pin AF open-drain with pull-up; the receiver
 *           is off while sending (no echo) and back on at transmission complete.
 *   SysTick 1 kHz from the core clock; IWDG: LSI 32 kHz / 32, reload 50 -> 50 ms.
 * Interrupt handlers only move bytes and frames through sg_fifo.h FIFOs and set flags.
 * Not tested on silicon yet (cross-compiled, the same core runs under QEMU: ports/qemu).
 */
#include <string.h>

#include "port.h"
#include "softgrasp_fw/hand.h"
#include "softgrasp_fw/sg_fifo.h"
#include "stm32f4_regs.h"

#if SG_PORT != SG_PORT_STM32F4
#error "port_stm32f4.c is the STM32F4 port: build it with -DSG_PORT=SG_PORT_STM32F4"
#endif

/* Bounds of the spin-waits, in loop iterations: HSE start-up is specified at 2 ms max for a
   crystal (datasheet tSU(HSE)); the loop takes >= 4 cycles at 16 MHz HSI, so 100 000 turns is
   >= 25 ms. PLL lock is 0.1 ms typ. bxCAN leaves/enters init after 11 recessive bits (11 us at
   1 Mbit/s) unless the bus is stuck dominant, so 100 000 turns (>= 2.4 ms at 168 MHz) is ample. */
#define HSE_TIMEOUT_LOOPS 100000u
#define PLL_TIMEOUT_LOOPS 100000u
#define CAN_INAK_TIMEOUT_LOOPS 100000u
#define USART_BAUD 1000000u

typedef struct servo_uart {
  uint32_t base;
  uint8_t tx[SG_DXL_TX_MAX];
  volatile uint8_t tx_len, tx_pos;
  volatile bool busy;
  sg_byte_fifo_t rx;
} servo_uart_t;

/* The port's state: hardware-facing, shared with the ISRs (file scope by necessity). */
static struct {
  volatile uint32_t ms;
  volatile uint32_t can_events;
  uint32_t boot_flags;
  uint32_t pclk1_hz, pclk2_hz, hclk_hz;
  sg_frame_fifo_t can_rx, can_tx;
  servo_uart_t servo[SG_NUM_FINGERS];
} g;

static bool wait_set(volatile uint32_t *reg, uint32_t mask, uint32_t value, uint32_t loops) {
  while (loops--)
    if ((*reg & mask) == value) return true;
  return false;
}

static void clock_init(void) {
  g.hclk_hz = g.pclk1_hz = g.pclk2_hz = 16000000u; /* HSI after reset */
  RCC_CR |= RCC_CR_HSEON;
  if (!wait_set(&RCC_CR, RCC_CR_HSERDY, RCC_CR_HSERDY, HSE_TIMEOUT_LOOPS)) goto fail;
  RCC_PLLCFGR = 8u | (336u << 6) | (0u << 16) | RCC_PLLCFGR_PLLSRC_HSE | (7u << 24);
  RCC_CR |= RCC_CR_PLLON;
  if (!wait_set(&RCC_CR, RCC_CR_PLLRDY, RCC_CR_PLLRDY, PLL_TIMEOUT_LOOPS)) goto fail;
  FLASH_ACR = FLASH_ACR_LATENCY_5WS | FLASH_ACR_PRFTEN | FLASH_ACR_ICEN | FLASH_ACR_DCEN;
  RCC_CFGR = RCC_CFGR_PPRE1_DIV4 | RCC_CFGR_PPRE2_DIV2 | RCC_CFGR_SW_PLL;
  if (!wait_set(&RCC_CFGR, RCC_CFGR_SWS_MASK, RCC_CFGR_SWS_PLL, PLL_TIMEOUT_LOOPS)) goto fail;
  g.hclk_hz = 168000000u; g.pclk1_hz = 42000000u; g.pclk2_hz = 84000000u;
  return;
fail:
  RCC_CFGR = 0; /* back to HSI, no prescalers */
  RCC_CR &= ~(RCC_CR_PLLON | RCC_CR_HSEON);
  g.boot_flags |= SG_BOOT_CLOCK_FAULT;
}

static void gpio_af(uint32_t port, unsigned pin, unsigned af, bool open_drain, bool pull_up) {
  GPIO_MODER(port) = (GPIO_MODER(port) & ~(3u << (2 * pin))) | (2u << (2 * pin));
  GPIO_OSPEEDR(port) |= 3u << (2 * pin);
  if (open_drain) GPIO_OTYPER(port) |= 1u << pin;
  if (pull_up) GPIO_PUPDR(port) = (GPIO_PUPDR(port) & ~(3u << (2 * pin))) | (1u << (2 * pin));
  volatile uint32_t *afr = pin < 8 ? &GPIO_AFRL(port) : &GPIO_AFRH(port);
  const unsigned sh = 4u * (pin & 7u);
  *afr = (*afr & ~(0xFu << sh)) | (af << sh);
}

static void can_init(void) {
  RCC_APB1ENR |= RCC_APB1ENR_CAN1EN;
  gpio_af(GPIOA_BASE, 11, 9, false, true);
  gpio_af(GPIOA_BASE, 12, 9, false, false);
  CAN_MCR = (CAN_MCR & ~CAN_MCR_SLEEP) | CAN_MCR_INRQ;
  wait_set(&CAN_MSR, CAN_MSR_INAK, CAN_MSR_INAK, CAN_INAK_TIMEOUT_LOOPS);
  CAN_MCR = CAN_MCR_INRQ | CAN_MCR_ABOM | CAN_MCR_TXFP;
  /* bit time = (1 + TS1 + TS2) tq, tq = (BRP + 1) / PCLK1; 42 MHz: BRP 3, 1 + 11 + 2 = 14 tq;
     16 MHz (HSI fallback): BRP 1, 1 + 13 + 2 = 16 tq. Register fields hold value - 1. */
  const uint32_t tq = 1u + (g.pclk1_hz == 42000000u ? 13u : 15u);
  const uint32_t ts2 = 2u, ts1 = tq - 1u - ts2, brp = g.pclk1_hz / (SG_CAN_BITRATE_BPS * tq);
  CAN_BTR = (brp - 1u) | ((ts1 - 1u) << 16) | ((ts2 - 1u) << 20) | (0u << 24);
  /* filters: 32-bit mask mode, STID in bits 31:21 */
  CAN_FMR |= CAN_FMR_FINIT;
  CAN_FM1R &= ~3u;
  CAN_FS1R |= 3u;
  CAN_FFA1R &= ~3u;
  /* the filter set of hand_protocol.h (sg_can_hand_accepts); the mask's IDE bit: IDE must be 0 */
  CAN_FR1(0) = SG_CAN_FILTER_SENSORS_ID << 21; CAN_FR2(0) = (SG_CAN_FILTER_SENSORS_MASK << 21) | 0x4u;
  CAN_FR1(1) = SG_CAN_FILTER_HOST_ID << 21; CAN_FR2(1) = (SG_CAN_FILTER_HOST_MASK << 21) | 0x4u;
  CAN_FA1R |= 3u;
  CAN_FMR &= ~CAN_FMR_FINIT;
  CAN_IER = CAN_IER_FMPIE0 | CAN_IER_TMEIE | CAN_IER_BOFIE | CAN_IER_ERRIE;
  CAN_MCR &= ~CAN_MCR_INRQ;
  wait_set(&CAN_MSR, CAN_MSR_INAK, 0, CAN_INAK_TIMEOUT_LOOPS);
  sg_nvic_enable(IRQ_CAN1_TX);
  sg_nvic_enable(IRQ_CAN1_RX0);
  sg_nvic_enable(IRQ_CAN1_SCE);
}

static void servo_uart_init(unsigned f, uint32_t base, uint32_t pclk, uint32_t gpio, unsigned pin, unsigned af, unsigned irq) {
  g.servo[f].base = base;
  gpio_af(gpio, pin, af, true, true);
  USART_BRR(base) = pclk / USART_BAUD; /* OVER8 = 0: BRR = f_ck / baud (84 -> 5.25, 42 -> 2.625) */
  USART_CR3(base) = USART_CR3_HDSEL;
  USART_CR1(base) = USART_CR1_UE | USART_CR1_TE | USART_CR1_RE | USART_CR1_RXNEIE;
  sg_nvic_enable(irq);
}

static void watchdog_init(void) {
  IWDG_KR = IWDG_KEY_START; /* starts LSI too */
  IWDG_KR = IWDG_KEY_UNLOCK;
  IWDG_PR = 3u;   /* /32: 1 kHz from the 32 kHz LSI */
  IWDG_RLR = 50u; /* 50 ms: 50 missed ticks */
  IWDG_KR = IWDG_KEY_RELOAD;
}

/* ---- interrupt handlers (FIFOs and flags only) ------------------------------------------ */
void SysTick_Handler(void);
void SysTick_Handler(void) { g.ms++; }

static void can_load_mailboxes(void) {
  sg_can_frame_t f;
  while ((CAN_TSR & CAN_TSR_TME_ANY) && sg_frame_fifo_pop(&g.can_tx, &f)) {
    const unsigned mb = (CAN_TSR >> CAN_TSR_CODE_SHIFT) & 3u; /* next empty mailbox */
    uint32_t lo = 0, hi = 0;
    for (unsigned i = 0; i < 4; ++i) { lo |= (uint32_t)f.data[i] << (8 * i); hi |= (uint32_t)f.data[4 + i] << (8 * i); }
    CAN_TDTR(mb) = f.dlc & 0xFu;
    CAN_TDLR(mb) = lo;
    CAN_TDHR(mb) = hi;
    CAN_TIR(mb) = ((uint32_t)f.id << 21) | CAN_TIR_TXRQ;
  }
}

void CAN1_TX_IRQHandler(void);
void CAN1_TX_IRQHandler(void) {
  CAN_TSR = CAN_TSR_RQCP0 | CAN_TSR_RQCP1 | CAN_TSR_RQCP2; /* rc_w1 */
  can_load_mailboxes();
}

void CAN1_RX0_IRQHandler(void);
void CAN1_RX0_IRQHandler(void) {
  while (CAN_RF0R & CAN_RF0R_FMP0) {
    sg_can_frame_t f;
    const uint32_t ri = CAN_RI0R, lo = CAN_RDL0R, hi = CAN_RDH0R;
    f.id = (uint16_t)(ri >> 21);
    f.dlc = (uint8_t)(CAN_RDT0R & 0xFu);
    for (unsigned i = 0; i < 4; ++i) { f.data[i] = (uint8_t)(lo >> (8 * i)); f.data[4 + i] = (uint8_t)(hi >> (8 * i)); }
    CAN_RF0R = CAN_RF0R_RFOM0;
    if (!sg_frame_fifo_push(&g.can_rx, &f)) g.can_events |= SG_CAN_EVENT_RX_OVERFLOW;
  }
  if (CAN_RF0R & CAN_RF0R_FOVR0) { CAN_RF0R = CAN_RF0R_FOVR0; g.can_events |= SG_CAN_EVENT_RX_OVERFLOW; }
}

void CAN1_SCE_IRQHandler(void);
void CAN1_SCE_IRQHandler(void) {
  if (CAN_ESR & CAN_ESR_BOFF) g.can_events |= SG_CAN_EVENT_BUS_OFF; /* ABOM recovers by itself */
  CAN_MSR = CAN_MSR_ERRI;
}

static void servo_irq(servo_uart_t *u) {
  const uint32_t b = u->base, sr = USART_SR(b), cr1 = USART_CR1(b);
  if (sr & (USART_SR_RXNE | USART_SR_ORE)) (void)sg_byte_fifo_push(&u->rx, (uint8_t)USART_DR(b));
  if ((cr1 & USART_CR1_TXEIE) && (sr & USART_SR_TXE)) {
    if (u->tx_pos < u->tx_len) USART_DR(b) = u->tx[u->tx_pos++];
    if (u->tx_pos >= u->tx_len) USART_CR1(b) = (cr1 & ~USART_CR1_TXEIE) | USART_CR1_TCIE;
  } else if ((cr1 & USART_CR1_TCIE) && (sr & USART_SR_TC)) {
    USART_CR1(b) = (cr1 & ~USART_CR1_TCIE) | USART_CR1_RE; /* line free: listen for the reply */
    u->busy = false;
  }
}
void USART1_IRQHandler(void);
void USART1_IRQHandler(void) { servo_irq(&g.servo[0]); }
void USART2_IRQHandler(void);
void USART2_IRQHandler(void) { servo_irq(&g.servo[1]); }
void USART6_IRQHandler(void);
void USART6_IRQHandler(void) { servo_irq(&g.servo[2]); }

/* ---- the port contract ------------------------------------------------------------------ */
bool port_can_send(const sg_can_frame_t *frame) {
  const uint32_t p = sg_irq_save(); /* the TX ISR also pops: one consumer at a time */
  const bool ok = sg_frame_fifo_push(&g.can_tx, frame);
  can_load_mailboxes();
  sg_irq_restore(p);
  return ok;
}

bool port_servo_send(uint8_t finger, const uint8_t *bytes, size_t n) {
  if (finger >= SG_NUM_FINGERS || n > SG_DXL_TX_MAX) return false;
  servo_uart_t *u = &g.servo[finger];
  if (u->busy) return false;
  memcpy(u->tx, bytes, n);
  u->tx_len = (uint8_t)n;
  u->tx_pos = 0;
  u->busy = true;
  USART_CR1(u->base) = (USART_CR1(u->base) & ~USART_CR1_RE) | USART_CR1_TXEIE; /* echo off */
  return true;
}

void port_watchdog_kick(void) { IWDG_KR = IWDG_KEY_RELOAD; }

uint32_t port_boot_flags(void) { return g.boot_flags; }

int main(void) {
  static sg_hand_config_t cfg;
  static sg_hand_t hand;
  if (RCC_CSR & RCC_CSR_IWDGRSTF) g.boot_flags |= SG_BOOT_WATCHDOG_RESET;
  RCC_CSR |= RCC_CSR_RMVF;
  clock_init();
  RCC_AHB1ENR |= RCC_AHB1ENR_GPIOAEN | RCC_AHB1ENR_GPIOCEN;
  RCC_APB2ENR |= RCC_APB2ENR_USART1EN | RCC_APB2ENR_USART6EN;
  RCC_APB1ENR |= RCC_APB1ENR_USART2EN;
  can_init();
  servo_uart_init(0, USART1_BASE, g.pclk2_hz, GPIOA_BASE, 9, 7, IRQ_USART1);
  servo_uart_init(1, USART2_BASE, g.pclk1_hz, GPIOA_BASE, 2, 7, IRQ_USART2);
  servo_uart_init(2, USART6_BASE, g.pclk2_hz, GPIOC_BASE, 6, 8, IRQ_USART6);
  SYST_RVR = g.hclk_hz / SG_TICK_HZ - 1u;
  SYST_CVR = 0;
  SYST_CSR = SYST_CSR_CLKSOURCE | SYST_CSR_TICKINT | SYST_CSR_ENABLE;
  watchdog_init();
  sg_hand_default_config(&cfg);
  sg_hand_init(&hand, &cfg, g.ms, port_boot_flags());
  uint32_t done = g.ms;
  for (;;) {
    while (g.ms == done) sg_wfi();
    const uint32_t now = g.ms; /* a jump > 1 is an overrun: the core sees it */
    done = now;
    sg_can_frame_t f;
    while (sg_frame_fifo_pop(&g.can_rx, &f)) sg_hand_can_rx(&hand, &f, now);
    const uint32_t p = sg_irq_save();
    const uint32_t ev = g.can_events;
    g.can_events = 0;
    sg_irq_restore(p);
    if (ev) sg_hand_can_event(&hand, ev);
    for (uint8_t fi = 0; fi < SG_NUM_FINGERS; ++fi) {
      uint8_t buf[64];
      size_t n = 0;
      while (n < sizeof buf && sg_byte_fifo_pop(&g.servo[fi].rx, &buf[n])) n++;
      if (n) sg_hand_servo_rx(&hand, fi, buf, n);
    }
    sg_hand_tick(&hand, now);
  }
}
