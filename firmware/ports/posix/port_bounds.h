/* port_bounds.h - the failsafe bounds the POSIX port widens from the core's (hand_config.c), in
 * one place: main_posix.c applies them, and the HIL's POSIX target (host/softgrasp/hil) judges
 * the fault scenarios by them (how soon FT_SILENT and SERVO_ERROR must release). Why they are
 * wider than the hand's: main_posix.c. Plain macros, no includes: read by C11 and C++17. */
#ifndef SOFTGRASP_FW_POSIX_PORT_BOUNDS_H
#define SOFTGRASP_FW_POSIX_PORT_BOUNDS_H

#define SG_POSIX_OVERRUN_MS 100u            /* a tick later than this is LOOP_OVERRUN (core: 2 ms) */
#define SG_POSIX_FT_SILENT_MS 100u          /* a sensor without a sample this long is silent (core: 20 ms) */
#define SG_POSIX_SERVO_REPLY_TIMEOUT_MS 3u  /* a servo's status packet is late after this (core: 1 ms) */
#define SG_POSIX_SERVO_FAULT_COUNT 20u      /* timeouts in a row that make SERVO_TIMEOUT (core: 5) */

#endif
