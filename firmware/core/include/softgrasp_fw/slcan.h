/* slcan.h - SLCAN (Lawicel ASCII) lines for CAN frames (the Lawicel CANUSB/CAN232 command set):
 * standard data frame "tIIILDD..\r" (3 hex digits ID, 1 hex digit length, 2 hex digits per
 * byte). Used where CAN travels over a byte stream: the QEMU port's USART and the POSIX port's
 * socket. Extended (T), remote (r/R) and adapter commands are recognised and rejected.
 */
#ifndef SOFTGRASP_FW_SLCAN_H
#define SOFTGRASP_FW_SLCAN_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "softgrasp_fw/hand_protocol.h"

#ifdef __cplusplus
extern "C" { /* the host's CAN library compiles this codec too (host/softgrasp/can) */
#endif

#define SG_SLCAN_MAX_LINE 22u /* t + 3 + 1 + 16 + CR = 21, plus one spare */

typedef enum sg_slcan_rx {
  SG_SLCAN_NONE = 0,   /**< need more bytes */
  SG_SLCAN_FRAME,      /**< *out holds a frame */
  SG_SLCAN_ERROR       /**< a malformed / unsupported / overlong line was dropped */
} sg_slcan_rx_t;

typedef struct sg_slcan_parser {
  uint8_t n;
  bool overflow;
  char line[SG_SLCAN_MAX_LINE];
} sg_slcan_parser_t;

/** Encodes f (standard ID, dlc <= 8) into buf; returns the length including CR, 0 if invalid. */
size_t sg_slcan_encode(const sg_can_frame_t *f, char *buf, size_t cap);
/** Decodes one complete line without its CR. */
bool sg_slcan_decode(const char *line, size_t n, sg_can_frame_t *out);
void sg_slcan_parser_reset(sg_slcan_parser_t *p);
/** Streaming: feed bytes one at a time; CR (or LF) ends a line; empty lines are ignored. */
sg_slcan_rx_t sg_slcan_feed(sg_slcan_parser_t *p, uint8_t byte, sg_can_frame_t *out);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif
