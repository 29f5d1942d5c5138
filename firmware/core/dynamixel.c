/* dynamixel.c - Dynamixel 1.0 packets and the finger bus driver (see dynamixel.h). */
#include "softgrasp_fw/dynamixel.h"

#include <string.h>

#include "softgrasp_fw/hand_protocol.h"

uint8_t sg_dxl_checksum(const uint8_t *from_id, size_t n) {
  unsigned sum = 0;
  for (size_t i = 0; i < n; ++i) sum += from_id[i];
  return (uint8_t)(~sum & 0xFFu);
}

size_t sg_dxl_build(uint8_t *buf, size_t cap, uint8_t id, uint8_t instr, const uint8_t *params, size_t n) {
  if (n > SG_DXL_MAX_PARAMS || cap < n + 6u) return 0;
  buf[0] = SG_DXL_HEADER; buf[1] = SG_DXL_HEADER; buf[2] = id; buf[3] = (uint8_t)(n + 2u); buf[4] = instr;
  if (n) memcpy(&buf[5], params, n);
  buf[5 + n] = sg_dxl_checksum(&buf[2], n + 3u);
  return n + 6u;
}

size_t sg_dxl_build_sync_write(uint8_t *buf, size_t cap, uint8_t addr, uint8_t L, const uint8_t *ids,
                               const uint8_t *data, size_t count) {
  uint8_t p[SG_DXL_MAX_PARAMS];
  const size_t n = 2u + count * (1u + L);
  if (n > sizeof p) return 0;
  p[0] = addr; p[1] = L;
  for (size_t i = 0; i < count; ++i) {
    p[2 + i * (1u + L)] = ids[i];
    memcpy(&p[3 + i * (1u + L)], &data[i * L], L);
  }
  return sg_dxl_build(buf, cap, SG_DXL_BROADCAST_ID, SG_DXL_INST_SYNC_WRITE, p, n);
}

size_t sg_dxl_build_read(uint8_t *buf, size_t cap, uint8_t id, uint8_t addr, uint8_t len) {
  const uint8_t p[2] = {addr, len};
  return sg_dxl_build(buf, cap, id, SG_DXL_INST_READ, p, 2);
}

enum { P_H1 = 0, P_H2, P_ID, P_LEN, P_ERR, P_PARAM, P_CHK };

void sg_dxl_parser_reset(sg_dxl_parser_t *p) { memset(p, 0, sizeof *p); }

sg_dxl_rx_t sg_dxl_parse_byte(sg_dxl_parser_t *p, uint8_t b, sg_dxl_status_t *out) {
  switch (p->state) {
    case P_H1: if (b == SG_DXL_HEADER) p->state = P_H2; return SG_DXL_RX_NONE;
    case P_H2: p->state = (b == SG_DXL_HEADER) ? P_ID : P_H1; return SG_DXL_RX_NONE;
    case P_ID:
      if (b == SG_DXL_HEADER) return SG_DXL_RX_NONE; /* FF FF FF: still in the header */
      p->id = b; p->sum = b; p->state = P_LEN; return SG_DXL_RX_NONE;
    case P_LEN:
      if (b < 2u || b > SG_DXL_MAX_PARAMS + 2u) { p->state = P_H1; return SG_DXL_RX_BAD_LENGTH; }
      p->len = b; p->sum = (uint8_t)(p->sum + b); p->state = P_ERR; return SG_DXL_RX_NONE;
    case P_ERR:
      p->err = b; p->sum = (uint8_t)(p->sum + b); p->n = 0;
      p->state = (p->len == 2u) ? P_CHK : P_PARAM; return SG_DXL_RX_NONE;
    case P_PARAM:
      p->params[p->n++] = b; p->sum = (uint8_t)(p->sum + b);
      if (p->n + 2u >= p->len) p->state = P_CHK;
      return SG_DXL_RX_NONE;
    case P_CHK:
    default:
      p->state = P_H1;
      const uint8_t chk = (uint8_t)(0xFFu - p->sum); /* = ~sum & 0xFF */
      if (chk != b) return SG_DXL_RX_BAD_CHECKSUM;
      out->id = p->id; out->error = p->err; out->n_params = p->n;
      memcpy(out->params, p->params, p->n);
      return SG_DXL_RX_PACKET;
  }
}

void sg_dxl_bus_init(sg_dxl_bus_t *bus) { memset(bus, 0, sizeof *bus); }

static void comm_error(sg_dxl_bus_t *bus, const sg_dxl_bus_cfg_t *cfg, uint8_t s) {
  (void)s;
  if (++bus->comm_in_row >= cfg->fault_count) bus->faults |= SG_FAULT_SERVO_COMM;
}

static void on_status(sg_dxl_bus_t *bus, const sg_dxl_bus_cfg_t *cfg, const sg_dxl_status_t *st) {
  if (bus->await == SG_DXL_AWAIT_NONE || st->id != cfg->ids[bus->await_servo]) {
    /* One of our servos answering after its read timed out: the timeout already counted it
     * (SERVO_TIMEOUT); as a comm error it would count twice, and a late scheduler tick would
     * turn into SERVO_COMM on every bus at once. Another ID is a wiring / ID conflict. */
    for (unsigned i = 0; i < SG_DXL_SERVOS; ++i)
      if (st->id == cfg->ids[i]) { bus->n_late++; return; }
    bus->n_unexpected++;
    if (bus->await != SG_DXL_AWAIT_NONE) comm_error(bus, cfg, bus->await_servo);
    return;
  }
  const uint8_t s = bus->await_servo;
  sg_dxl_servo_state_t *sv = &bus->servo[s];
  const sg_dxl_await_t kind = bus->await;
  bus->await = SG_DXL_AWAIT_NONE;
  bus->n_replies++;
  sv->timeouts_in_row = 0;
  sv->last_error = st->error;
  if (st->error) bus->n_error_bits++;
  if (st->error & SG_DXL_ERR_HARDWARE) bus->faults |= SG_FAULT_SERVO_ERROR;
  if (st->error & SG_DXL_ERR_COMM) { comm_error(bus, cfg, s); return; }
  if (kind == SG_DXL_AWAIT_READ) {
    if (st->n_params != SG_AX_READ_LEN) { comm_error(bus, cfg, s); return; }
    sv->position_units = (uint16_t)(st->params[0] | (st->params[1] << 8));
    sv->speed_raw = (uint16_t)(st->params[2] | (st->params[3] << 8));
    sv->load_raw = (uint16_t)(st->params[4] | (st->params[5] << 8));
    sv->valid = sv->position_units <= 1023u;
  } else if (st->n_params != 0) {
    comm_error(bus, cfg, s);
    return;
  } else if (!bus->running) {
    if (++bus->init_step >= 2u) {
      bus->init_step = 0;
      if (++bus->init_servo >= SG_DXL_SERVOS) bus->running = true;
    }
  }
  bus->comm_in_row = 0;
}

void sg_dxl_bus_rx(sg_dxl_bus_t *bus, const sg_dxl_bus_cfg_t *cfg, const uint8_t *bytes, size_t n) {
  sg_dxl_status_t st;
  for (size_t i = 0; i < n; ++i) {
    switch (sg_dxl_parse_byte(&bus->parser, bytes[i], &st)) {
      case SG_DXL_RX_PACKET: on_status(bus, cfg, &st); break;
      case SG_DXL_RX_BAD_CHECKSUM:
        bus->n_bad_checksum++;
        if (bus->await != SG_DXL_AWAIT_NONE) { comm_error(bus, cfg, bus->await_servo); bus->await = SG_DXL_AWAIT_NONE; }
        break;
      case SG_DXL_RX_BAD_LENGTH:
        bus->n_bad_length++;
        if (bus->await != SG_DXL_AWAIT_NONE) { comm_error(bus, cfg, bus->await_servo); bus->await = SG_DXL_AWAIT_NONE; }
        break;
      case SG_DXL_RX_NONE: break;
    }
  }
}

size_t sg_dxl_bus_tick(sg_dxl_bus_t *bus, const sg_dxl_bus_cfg_t *cfg, uint32_t now_ms, bool command,
                       const uint16_t goal[SG_DXL_SERVOS], const uint16_t limit[SG_DXL_SERVOS],
                       uint8_t *buf, size_t cap) {
  if (bus->await != SG_DXL_AWAIT_NONE) {
    const uint8_t tmo = cfg->reply_timeout_ms ? cfg->reply_timeout_ms : 1u;
    if ((uint32_t)(now_ms - bus->sent_ms) < tmo) return 0; /* half duplex: wait for the reply */
    sg_dxl_servo_state_t *sv = &bus->servo[bus->await_servo];
    bus->n_timeouts++;
    if (++sv->timeouts_in_row >= cfg->fault_count) bus->faults |= SG_FAULT_SERVO_TIMEOUT;
    bus->await = SG_DXL_AWAIT_NONE;
    sg_dxl_parser_reset(&bus->parser); /* drop a partial reply */
  }
  size_t n = 0;
  if (!bus->running) {
    const uint8_t s = bus->init_servo;
    const uint8_t p[2] = {bus->init_step == 0 ? SG_AX_ADDR_RETURN_DELAY : SG_AX_ADDR_TORQUE_ENABLE,
                          bus->init_step == 0 ? 0u : 1u}; /* return delay 0 us; torque on */
    n = sg_dxl_build(buf, cap, cfg->ids[s], SG_DXL_INST_WRITE, p, 2);
    bus->await = SG_DXL_AWAIT_WRITE;
    bus->await_servo = s;
  } else {
    if (command && sg_dxl_bus_positions_valid(bus)) {
      uint8_t data[SG_DXL_SERVOS * SG_AX_SYNC_LEN];
      for (unsigned i = 0; i < SG_DXL_SERVOS; ++i) {
        const uint16_t g = goal[i] > 1023u ? 1023u : goal[i], l = limit[i] > 1023u ? 1023u : limit[i];
        uint8_t *d = &data[i * SG_AX_SYNC_LEN];
        d[0] = (uint8_t)g; d[1] = (uint8_t)(g >> 8);
        const uint16_t v = cfg->moving_speed_units > 1023u ? 1023u : cfg->moving_speed_units;
        d[2] = (uint8_t)v; d[3] = (uint8_t)(v >> 8); /* 0: the servo's maximum, no speed control */
        d[4] = (uint8_t)l; d[5] = (uint8_t)(l >> 8);
      }
      n = sg_dxl_build_sync_write(buf, cap, SG_AX_ADDR_GOAL_POSITION, SG_AX_SYNC_LEN, cfg->ids, data, SG_DXL_SERVOS);
    }
    const uint8_t s = bus->read_next;
    bus->read_next = (uint8_t)((s + 1u) % SG_DXL_SERVOS);
    const size_t m = sg_dxl_build_read(buf + n, cap - n, cfg->ids[s], SG_AX_ADDR_PRESENT_POSITION, SG_AX_READ_LEN);
    if (m == 0) return n;
    n += m;
    bus->await = SG_DXL_AWAIT_READ;
    bus->await_servo = s;
  }
  if (n) { bus->sent_ms = now_ms; bus->n_tx++; }
  return n;
}
