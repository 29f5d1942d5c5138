/* fuzz_targets.c - the fuzz targets (see fuzz_targets.h). The host target links the whole
 * hand, so this file also implements the port contract as no-op stubs. */
#include "fuzz_targets.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "port.h"
#include "softgrasp_fw/dynamixel.h"
#include "softgrasp_fw/ft_sensor.h"
#include "softgrasp_fw/hand.h"
#include "softgrasp_fw/slcan.h"

#define CHECK(c) do { if (!(c)) abort(); } while (0)

static const sg_fuzz_sink_t *sink;
void sg_fuzz_set_sink(const sg_fuzz_sink_t *s) { sink = s; }

bool port_can_send(const sg_can_frame_t *frame) {
  CHECK(frame->dlc <= 8 && frame->id <= 0x7FF);
  if (sink) sink->can(sink->ctx, frame);
  return true;
}
bool port_servo_send(uint8_t finger, const uint8_t *bytes, size_t n) {
  CHECK(finger < SG_NUM_FINGERS && n <= SG_DXL_TX_MAX);
  /* every packet the driver sends must carry a valid checksum */
  size_t i = 0;
  while (i + 6 <= n) {
    const size_t len = bytes[i + 3];
    CHECK(bytes[i] == 0xFF && bytes[i + 1] == 0xFF && i + len + 4 <= n);
    CHECK(sg_dxl_checksum(&bytes[i + 2], len + 1) == bytes[i + len + 3]);
    i += len + 4;
  }
  CHECK(i == n);
  if (sink) sink->servo(sink->ctx, finger, bytes, n);
  return true;
}
void port_watchdog_kick(void) {}
uint32_t port_boot_flags(void) { return 0; }

/* Reads a frame record: [op/sel][dlc][8 data]; returns false at the end. */
static bool next_frame(const uint8_t **p, size_t *n, uint8_t *ctl, sg_can_frame_t *f) {
  if (*n < 2) return false;
  *ctl = (*p)[0];
  memset(f, 0, sizeof *f);
  f->dlc = (*p)[1] & 0x0F; /* up to 15: the drivers must reject DLC > 8 */
  *p += 2; *n -= 2;
  const size_t k = *n < 8 ? *n : 8;
  memcpy(f->data, *p, k);
  *p += k; *n -= k;
  return true;
}

int sg_fuzz_ft_sensor(const uint8_t *data, size_t n) {
  static const sg_ft_cfg_t cfg = {.base_id = 3, .response_timeout_ms = 3, .silent_ms = 10, .reset_wait_ms = 2, .tare_samples = 2};
  sg_ft_t ft;
  uint32_t now = 100;
  sg_ft_init(&ft, now);
  uint8_t ctl;
  sg_can_frame_t f;
  while (next_frame(&data, &n, &ctl, &f)) {
    f.id = (uint16_t)((ctl & 0x80) ? ((ctl & 0x7F) << 4 | (ctl & 0xF)) : (cfg.base_id << 4 | (ctl & 0xF)));
    if (ctl & 0x40) {
      sg_can_frame_t rq;
      if (sg_ft_poll(&ft, &cfg, now, &rq)) CHECK(rq.dlc <= 1 && (rq.id >> 4) == cfg.base_id);
      now += ctl & 0x7;
    }
    const bool mine = sg_ft_on_frame(&ft, &cfg, &f, now);
    CHECK(mine == ((f.id >> 4) == cfg.base_id));
    CHECK(ft.phase <= SG_FT_FAILED && ft.axis <= 6 && ft.part_mask <= 7 && ft.data_mask <= 3);
    if (ft.phase == SG_FT_RUN) CHECK(ft.counts_per_force && ft.counts_per_torque);
    (void)sg_ft_is_silent(&ft, &cfg, now);
  }
  return 0;
}

int sg_fuzz_dynamixel(const uint8_t *data, size_t n) {
  sg_dxl_parser_t p;
  sg_dxl_parser_reset(&p);
  sg_dxl_status_t st;
  for (size_t i = 0; i < n; ++i) {
    if (sg_dxl_parse_byte(&p, data[i], &st) == SG_DXL_RX_PACKET) {
      CHECK(st.n_params <= SG_DXL_MAX_PARAMS && st.id != 0xFF);
      /* round trip: the same status packet re-encoded parses to the same content */
      uint8_t b[SG_DXL_MAX_PACKET];
      const size_t m = sg_dxl_build(b, sizeof b, st.id, st.error, st.params, st.n_params);
      CHECK(m == st.n_params + 6u);
      sg_dxl_parser_t q;
      sg_dxl_parser_reset(&q);
      sg_dxl_status_t st2;
      sg_dxl_rx_t r = SG_DXL_RX_NONE;
      for (size_t k = 0; k < m; ++k) r = sg_dxl_parse_byte(&q, b[k], &st2);
      CHECK(r == SG_DXL_RX_PACKET && st2.id == st.id && st2.error == st.error && st2.n_params == st.n_params);
      CHECK(memcmp(st2.params, st.params, st.n_params) == 0);
    }
  }
  /* the bus driver, fed the same bytes in chunks between ticks */
  static const sg_dxl_bus_cfg_t cfg = {.ids = {1, 2, 3}, .reply_timeout_ms = 1, .fault_count = 3};
  sg_dxl_bus_t bus;
  sg_dxl_bus_init(&bus);
  uint32_t now = 0;
  const uint16_t goal[3] = {0, 512, 2000}, lim[3] = {0, 100, 5000};
  for (size_t i = 0; i < n;) {
    const size_t chunk = 1u + (data[i] & 0x0F);
    const size_t k = chunk < n - i ? chunk : n - i;
    sg_dxl_bus_rx(&bus, &cfg, data + i, k);
    i += k;
    uint8_t tx[SG_DXL_TX_MAX];
    const size_t m = sg_dxl_bus_tick(&bus, &cfg, now++, true, goal, lim, tx, sizeof tx);
    if (m) CHECK(port_servo_send(0, tx, m));
    for (unsigned s = 0; s < SG_DXL_SERVOS; ++s) CHECK(!bus.servo[s].valid || bus.servo[s].position_units <= 1023);
  }
  return 0;
}

int sg_fuzz_slcan(const uint8_t *data, size_t n) {
  sg_slcan_parser_t p;
  sg_slcan_parser_reset(&p);
  sg_can_frame_t f;
  for (size_t i = 0; i < n; ++i) {
    if (sg_slcan_feed(&p, data[i], &f) == SG_SLCAN_FRAME) {
      CHECK(f.dlc <= 8 && f.id <= 0x7FF);
      char line[SG_SLCAN_MAX_LINE];
      const size_t m = sg_slcan_encode(&f, line, sizeof line);
      CHECK(m > 0);
      sg_can_frame_t g;
      CHECK(sg_slcan_decode(line, m - 1, &g));
      CHECK(g.id == f.id && g.dlc == f.dlc && memcmp(g.data, f.data, f.dlc) == 0);
    }
    CHECK(p.n <= SG_SLCAN_MAX_LINE);
  }
  sg_can_frame_t g;
  (void)sg_slcan_decode((const char *)data, n, &g);
  return 0;
}

static uint16_t host_frame_id(uint8_t sel, uint8_t low) {
  static const uint16_t ids[] = {SG_ID_COMMAND, SG_ID_HOST_HB, SG_ID_TLM_CFG, SG_ID_SP_POINT, SG_ID_SP_DIR,
                                 SG_ID_GAINS, SG_ID_SP_POINT + 2, SG_ID_SP_DIR + 1, SG_ID_GAINS + 2, 0x012, 0x7FF};
  if (sel & 0x80) return (uint16_t)(((sel & 0x7F) << 4) | (low & 0xF));
  return ids[(sel & 0x7F) % (sizeof ids / sizeof ids[0])];
}

int sg_fuzz_host(const uint8_t *data, size_t n) {
  static sg_hand_config_t cfg;
  static bool have_cfg;
  if (!have_cfg) { sg_hand_default_config(&cfg); have_cfg = true; }
  sg_hand_t h;
  uint32_t now = 0;
  sg_hand_init(&h, &cfg, now, data && n ? (data[0] & 1u) : 0u);
  h.sup.ready = 7; /* pretend the devices came up: reach the active modes */
  uint8_t ctl;
  sg_can_frame_t f;
  while (next_frame(&data, &n, &ctl, &f)) {
    f.id = host_frame_id(ctl, f.data[7]);
    sg_hand_can_rx(&h, &f, now);
    if (ctl & 0x40) {
      now += 1u + (ctl & 0x1F);
      sg_hand_tick(&h, now);
      h.sup.ready = 7;
      /* safety invariants after every tick */
      CHECK((unsigned)h.sup.mode < SG_MODE_COUNT_);
      if (h.sup.mode == SG_MODE_APPROACH || h.sup.mode == SG_MODE_GRASP || h.sup.mode == SG_MODE_HOLD)
        CHECK((h.sup.faults & SG_FAULTS_RELEASE) == 0);
      for (unsigned k = 0; k < SG_NUM_FINGERS; ++k)
        for (unsigned j = 0; j < SG_JOINTS_PER_FINGER; ++j) {
          CHECK(h.finger[k].limit[j] <= 1023 && h.finger[k].goal[j] <= 1023);
          if (h.sup.mode == SG_MODE_IDLE) CHECK(h.finger[k].limit[j] == 0);
        }
    }
  }
  return 0;
}
