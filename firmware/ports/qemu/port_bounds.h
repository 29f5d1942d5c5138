/* port_bounds.h - the failsafe bounds of the QEMU port that the HIL's QEMU target judges by
 * (port_qemu.c applies them; why they are wider than the hand's, there). Plain macros, no
 * includes: read by C11 and C++17. */
#ifndef SOFTGRASP_FW_QEMU_PORT_BOUNDS_H
#define SOFTGRASP_FW_QEMU_PORT_BOUNDS_H

#define SG_QEMU_FT_SILENT_MS 300u           /* a sensor without a sample this long is silent (core: 20 ms) */
#define SG_QEMU_SERVO_REPLY_TIMEOUT_MS 20u  /* a servo's status packet is late after this (core: 1 ms) */

#endif
