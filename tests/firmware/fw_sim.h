/* fw_sim.h - simulated devices for the firmware suites: an F/T sensor that answers the
 * ATI NETCANOEM-style requests (ft_sensor.h) and AX-12A servos that answer Dynamixel 1.0
 * instruction packets. Written from the protocol text, independently of the drivers. */
#ifndef SG_FW_SIM_H
#define SG_FW_SIM_H
#include <stdbool.h>
#include <stdint.h>
#include <string.h>

#include "softgrasp_fw/hand_protocol.h"

/* ---- F/T sensor ----------------------------------------------------------------------- */
typedef struct sim_ft {
  uint8_t base;
  float M[6][6];
  uint32_t cpf, cpt;
  uint8_t unit_f, unit_t;
  uint16_t status;
  int16_t sg[6];
  bool silent;
  int resets;
} sim_ft_t;

static inline void sim_put_be16(uint8_t *p, uint16_t v) { p[0] = (uint8_t)(v >> 8); p[1] = (uint8_t)v; }
static inline void sim_put_be32(uint8_t *p, uint32_t v) {
  p[0] = (uint8_t)(v >> 24); p[1] = (uint8_t)(v >> 16); p[2] = (uint8_t)(v >> 8); p[3] = (uint8_t)v;
}
static inline void sim_put_bef(uint8_t *p, float f) { uint32_t u; memcpy(&u, &f, 4); sim_put_be32(p, u); }

/* Fixture sensor: M = identity * 1000 plus a small cross-talk, cpf = 1e6, cpt = 1e6 / 4. */
static inline void sim_ft_default(sim_ft_t *s, uint8_t base) {
  memset(s, 0, sizeof *s);
  s->base = base;
  for (int i = 0; i < 6; ++i) {
    s->M[i][i] = 1000.0f;
    s->M[i][(i + 1) % 6] = 50.0f;
  }
  s->cpf = 1000000u;
  s->cpt = 250000u;
  s->unit_f = 2; s->unit_t = 3;
}

/* Answers one request frame; returns the number of response frames written to out[]. */
static inline int sim_ft_answer(sim_ft_t *s, const sg_can_frame_t *rq, sg_can_frame_t out[3]) {
  if ((rq->id >> 4) != s->base || s->silent) return 0;
  const unsigned op = rq->id & 0xF, id = (unsigned)s->base << 4;
  memset(out, 0, 3 * sizeof *out);
  switch (op) {
    case 0x0:
      if (rq->dlc != 0) return 0;
      out[0].id = (uint16_t)(id | 0x0); out[0].dlc = 8;
      sim_put_be16(&out[0].data[0], s->status);
      sim_put_be16(&out[0].data[2], (uint16_t)s->sg[0]);
      sim_put_be16(&out[0].data[4], (uint16_t)s->sg[2]);
      sim_put_be16(&out[0].data[6], (uint16_t)s->sg[4]);
      out[1].id = (uint16_t)(id | 0x1); out[1].dlc = 6;
      sim_put_be16(&out[1].data[0], (uint16_t)s->sg[1]);
      sim_put_be16(&out[1].data[2], (uint16_t)s->sg[3]);
      sim_put_be16(&out[1].data[4], (uint16_t)s->sg[5]);
      return 2;
    case 0x2: {
      if (rq->dlc != 1 || rq->data[0] > 5) return 0;
      const unsigned r = rq->data[0];
      for (int k = 0; k < 3; ++k) {
        out[k].id = (uint16_t)(id | (0x2 + k)); out[k].dlc = 8;
        sim_put_bef(&out[k].data[0], s->M[r][2 * k]);
        sim_put_bef(&out[k].data[4], s->M[r][2 * k + 1]);
      }
      return 3;
    }
    case 0x7:
      out[0].id = (uint16_t)(id | 0x7); out[0].dlc = 8;
      sim_put_be32(&out[0].data[0], s->cpf); sim_put_be32(&out[0].data[4], s->cpt);
      return 1;
    case 0x8:
      out[0].id = (uint16_t)(id | 0x8); out[0].dlc = 2;
      out[0].data[0] = s->unit_f; out[0].data[1] = s->unit_t;
      return 1;
    case 0xC:
      s->resets++;
      s->status = 0;
      return 0;
    default:
      return 0;
  }
}

/* ---- AX-12A servos --------------------------------------------------------------------- */
typedef struct sim_servo {
  uint8_t id;
  uint8_t ram[50];
  uint8_t error;   /* error byte of the next replies */
  bool silent;
} sim_servo_t;

typedef struct sim_bus {
  sim_servo_t s[3];
  uint8_t in[256];
  size_t n_in;
  int sync_writes, reads, writes, bad_packets;
} sim_bus_t;

static inline void sim_bus_init(sim_bus_t *b, uint8_t first_id) {
  memset(b, 0, sizeof *b);
  for (int i = 0; i < 3; ++i) {
    b->s[i].id = (uint8_t)(first_id + i);
    b->s[i].ram[36] = 0x00; b->s[i].ram[37] = 0x02; /* present position 512 */
  }
}

static inline uint8_t sim_chk(const uint8_t *p, size_t n) {
  unsigned s = 0;
  for (size_t i = 0; i < n; ++i) s += p[i];
  return (uint8_t)(~s & 0xFF);
}

static inline size_t sim_status(uint8_t *out, uint8_t id, uint8_t err, const uint8_t *params, size_t n) {
  out[0] = 0xFF; out[1] = 0xFF; out[2] = id; out[3] = (uint8_t)(n + 2); out[4] = err;
  if (n) memcpy(&out[5], params, n);  /* params may be NULL when n == 0 */
  out[5 + n] = sim_chk(&out[2], n + 3);
  return n + 6;
}

static inline sim_servo_t * sim_find(sim_bus_t *b, uint8_t id) {
  for (int i = 0; i < 3; ++i) if (b->s[i].id == id) return &b->s[i];
  return NULL;
}

/* Consumes instruction packets from bytes; writes status replies to out (cap >= 64);
   returns reply length. Goal position writes move present position there at once. */
static inline size_t sim_bus_feed(sim_bus_t *b, const uint8_t *bytes, size_t n, uint8_t *out) {
  size_t o = 0;
  for (size_t i = 0; i < n && b->n_in < sizeof b->in; ++i) b->in[b->n_in++] = bytes[i];
  for (;;) {
    size_t k = 0;
    while (k + 1 < b->n_in && !(b->in[k] == 0xFF && b->in[k + 1] == 0xFF)) k++;
    if (k) { memmove(b->in, b->in + k, b->n_in - k); b->n_in -= k; }
    if (b->n_in < 4) break;
    const uint8_t id = b->in[2], len = b->in[3];
    if (b->n_in < (size_t)len + 4) break;
    const uint8_t *pk = b->in;
    const size_t total = (size_t)len + 4;
    if (sim_chk(&pk[2], len + 1u) != pk[len + 3]) { b->bad_packets++; }
    else {
      const uint8_t ins = pk[4];
      const uint8_t *p = &pk[5];
      const size_t np = len - 2u;
      if (ins == 0x83 && id == 0xFE && np >= 2) {
        b->sync_writes++;
        const uint8_t addr = p[0], L = p[1];
        for (size_t q = 2; q + 1 + L <= np; q += 1u + L) {
          sim_servo_t *s = sim_find(b, p[q]);
          if (s && addr + L <= sizeof s->ram) {
            memcpy(&s->ram[addr], &p[q + 1], L);
            s->ram[36] = s->ram[30]; s->ram[37] = s->ram[31];
          }
        }
      } else {
        sim_servo_t *s = sim_find(b, id);
        if (s && !s->silent) {
          if (ins == 0x02 && np == 2 && p[0] + p[1] <= (int)sizeof s->ram) {
            b->reads++;
            o += sim_status(out + o, id, s->error, &s->ram[p[0]], p[1]);
          } else if (ins == 0x03 && np >= 2 && p[0] + np - 1 <= sizeof s->ram) {
            b->writes++;
            memcpy(&s->ram[p[0]], &p[1], np - 1);
            o += sim_status(out + o, id, s->error, NULL, 0);
          } else if (ins == 0x01) {
            o += sim_status(out + o, id, s->error, NULL, 0);
          }
        }
      }
    }
    memmove(b->in, b->in + total, b->n_in - total);
    b->n_in -= total;
  }
  return o;
}
#endif
