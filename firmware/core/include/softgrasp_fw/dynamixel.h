/* dynamixel.h - Dynamixel Protocol 1.0 (AX-12A) packets and the per-finger servo bus driver
 * (ROBOTIS Dynamixel Protocol 1.0, the AX-12A e-Manual's control table).
 *
 * Instruction: FF FF ID LEN INSTR PARAM... CHK    Status: FF FF ID LEN ERR PARAM... CHK
 * LEN = params + 2; CHK = ~(ID + LEN + INSTR|ERR + sum(PARAM)) & 0xFF.
 * Sync write (0x83, ID 0xFE, no reply): params addr, L, then [id, data(L)] per servo.
 * Bus driver, one bus (one UART) per finger, one transaction per tick when the bus is free:
 *   sync write of goal position (30), moving speed (32, cfg, 0 = no limit), torque limit (34) to the
 *   three servos, followed by a read of present position (36), speed (38), load (40) of one
 *   servo, round-robin, so each joint's position is refreshed every third transaction.
 * A reply not complete within cfg.reply_timeout_ms is a timeout; cfg.fault_count consecutive
 * timeouts of a servo raise SG_FAULT_SERVO_TIMEOUT; status error bits input voltage,
 * overheating and overload raise SG_FAULT_SERVO_ERROR; cfg.fault_count consecutive corrupted
 * replies on the bus (checksum, length, an ID not on this bus) or checksum/instruction error
 * bits raise SG_FAULT_SERVO_COMM. A reply of one of the bus's own servos that is not the one
 * awaited is late (its read timed out and was counted so): ignored, counted in n_late. Start-up per servo: write return delay 0 (addr 5), torque enable (24).
 */
#ifndef SOFTGRASP_FW_DYNAMIXEL_H
#define SOFTGRASP_FW_DYNAMIXEL_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define SG_DXL_HEADER 0xFFu
#define SG_DXL_BROADCAST_ID 0xFEu
#define SG_DXL_INST_PING 0x01u
#define SG_DXL_INST_READ 0x02u
#define SG_DXL_INST_WRITE 0x03u
#define SG_DXL_INST_REG_WRITE 0x04u
#define SG_DXL_INST_ACTION 0x05u
#define SG_DXL_INST_RESET 0x06u
#define SG_DXL_INST_SYNC_WRITE 0x83u

#define SG_DXL_ERR_VOLTAGE (1u << 0)
#define SG_DXL_ERR_ANGLE (1u << 1)
#define SG_DXL_ERR_OVERHEAT (1u << 2)
#define SG_DXL_ERR_RANGE (1u << 3)
#define SG_DXL_ERR_CHECKSUM (1u << 4)
#define SG_DXL_ERR_OVERLOAD (1u << 5)
#define SG_DXL_ERR_INSTRUCTION (1u << 6)
#define SG_DXL_ERR_HARDWARE (SG_DXL_ERR_VOLTAGE | SG_DXL_ERR_OVERHEAT | SG_DXL_ERR_OVERLOAD)
#define SG_DXL_ERR_COMM (SG_DXL_ERR_CHECKSUM | SG_DXL_ERR_INSTRUCTION)

/* AX-12A control table */
#define SG_AX_ADDR_ID 3u
#define SG_AX_ADDR_BAUD 4u
#define SG_AX_ADDR_RETURN_DELAY 5u
#define SG_AX_ADDR_TORQUE_ENABLE 24u
#define SG_AX_ADDR_GOAL_POSITION 30u
#define SG_AX_ADDR_MOVING_SPEED 32u
#define SG_AX_ADDR_TORQUE_LIMIT 34u
#define SG_AX_ADDR_PRESENT_POSITION 36u
#define SG_AX_ADDR_PRESENT_LOAD 40u
#define SG_AX_SYNC_LEN 6u  /* goal position, moving speed, torque limit */
#define SG_AX_READ_LEN 6u  /* present position, speed, load */

#define SG_DXL_MAX_PARAMS 32u
#define SG_DXL_MAX_PACKET (SG_DXL_MAX_PARAMS + 6u)

/** Checksum over bytes from ID to the last parameter. */
uint8_t sg_dxl_checksum(const uint8_t *from_id, size_t n);
/** Instruction packet. Returns its length, 0 if it does not fit in cap or n > SG_DXL_MAX_PARAMS. */
size_t sg_dxl_build(uint8_t *buf, size_t cap, uint8_t id, uint8_t instr, const uint8_t *params, size_t n);
/** Sync write of count x L bytes at addr: data holds count blocks of L bytes. 0 if no room. */
size_t sg_dxl_build_sync_write(uint8_t *buf, size_t cap, uint8_t addr, uint8_t L, const uint8_t *ids,
                               const uint8_t *data, size_t count);
size_t sg_dxl_build_read(uint8_t *buf, size_t cap, uint8_t id, uint8_t addr, uint8_t len);

typedef struct sg_dxl_status {
  uint8_t id, error, n_params;
  uint8_t params[SG_DXL_MAX_PARAMS];
} sg_dxl_status_t;

typedef enum sg_dxl_rx {
  SG_DXL_RX_NONE = 0,       /**< need more bytes */
  SG_DXL_RX_PACKET,         /**< *out holds a status packet with a valid checksum */
  SG_DXL_RX_BAD_CHECKSUM,   /**< a complete packet whose checksum failed (dropped) */
  SG_DXL_RX_BAD_LENGTH      /**< LEN < 2 or too long for SG_DXL_MAX_PARAMS (dropped, resync) */
} sg_dxl_rx_t;

/** Streaming status-packet parser: resynchronises on FF FF after garbage. */
typedef struct sg_dxl_parser {
  uint8_t state, id, len, err, n, sum;
  uint8_t params[SG_DXL_MAX_PARAMS];
} sg_dxl_parser_t;

void sg_dxl_parser_reset(sg_dxl_parser_t *p);
sg_dxl_rx_t sg_dxl_parse_byte(sg_dxl_parser_t *p, uint8_t byte, sg_dxl_status_t *out);

/* ---------------------------------------------------------------------------------------- */
/* Finger bus driver                                                                        */
/* ---------------------------------------------------------------------------------------- */
#define SG_DXL_SERVOS 3u

typedef struct sg_dxl_bus_cfg {
  uint8_t ids[SG_DXL_SERVOS];
  uint8_t reply_timeout_ms; /**< >= 1: a reply is due before the tick this many ms later */
  uint8_t fault_count;      /**< consecutive timeouts / corrupted replies that raise a fault */
  /** Moving speed (addr 32) sync-written with every goal: 0 = the servo's maximum, no speed
   *  control (the 1 kHz loop damps the fingertip itself); 1..1023 caps each joint at
   *  units x 0.111 rpm, a physical bound on the closing speed for a loop too slow to damp the
   *  impact (the QEMU port). */
  uint16_t moving_speed_units;
} sg_dxl_bus_cfg_t;

typedef enum sg_dxl_await { SG_DXL_AWAIT_NONE = 0, SG_DXL_AWAIT_WRITE, SG_DXL_AWAIT_READ } sg_dxl_await_t;

typedef struct sg_dxl_servo_state {
  uint16_t position_units;   /**< present position 0..1023 */
  uint16_t speed_raw, load_raw; /**< present speed, present load (bit 10 direction) */
  bool valid;                /**< a position was read */
  uint8_t timeouts_in_row, last_error;
} sg_dxl_servo_state_t;

typedef struct sg_dxl_bus {
  bool running;              /**< start-up done */
  uint8_t init_servo, init_step;
  sg_dxl_parser_t parser;
  sg_dxl_await_t await;
  uint8_t await_servo;
  uint32_t sent_ms;
  uint8_t read_next;
  uint8_t comm_in_row;        /**< corrupted replies in a row on this bus */
  sg_dxl_servo_state_t servo[SG_DXL_SERVOS];
  uint32_t faults;           /**< SG_FAULT_SERVO_* raised (the supervisor latches) */
  uint32_t n_tx, n_replies, n_timeouts, n_bad_checksum, n_bad_length, n_unexpected, n_error_bits;
  uint32_t n_late;           /**< replies of our servos after their read timed out (ignored) */
} sg_dxl_bus_t;

void sg_dxl_bus_init(sg_dxl_bus_t *bus);
/** Feeds received bytes (the port never passes our own echo). */
void sg_dxl_bus_rx(sg_dxl_bus_t *bus, const sg_dxl_bus_cfg_t *cfg, const uint8_t *bytes, size_t n);
/** One tick: checks the reply deadline, then builds the next transaction into buf (cap >=
 *  SG_DXL_TX_MAX). goal/limit: per servo goal position and torque limit units, used only when
 *  `command` is true and every position is valid. Returns bytes to send (0: bus busy). */
#define SG_DXL_TX_MAX 48u
size_t sg_dxl_bus_tick(sg_dxl_bus_t *bus, const sg_dxl_bus_cfg_t *cfg, uint32_t now_ms, bool command,
                       const uint16_t goal[SG_DXL_SERVOS], const uint16_t limit[SG_DXL_SERVOS],
                       uint8_t *buf, size_t cap);
static inline bool sg_dxl_bus_positions_valid(const sg_dxl_bus_t *b) {
  return b->running && b->servo[0].valid && b->servo[1].valid && b->servo[2].valid;
}

#endif
