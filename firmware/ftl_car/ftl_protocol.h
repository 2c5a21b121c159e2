/*
 * follow-the-leader car link: the protocol core shared by the Arduino sketch,
 * the bare ATmega2560 build (run in simavr) and the host build (driven from
 * Python through ctypes; the simulated car runs it too).
 *
 * Wire format (both directions): a frame is COBS(body || crc16) followed by one
 * 0x00 delimiter.  crc16 is CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no
 * reflection; Python's binascii.crc_hqx(body, 0xFFFF)), sent big-endian.
 * Multi-byte body fields are little-endian.
 *
 *   host -> board
 *     CMD   0x01  seq u16, steering_us u16, throttle_us u16, flags u8     (8 bytes)
 *     SYNC  0x02                                                         (1 byte)
 *   board -> host
 *     READY 0x80  version u8, steer_neutral_us u16, throttle_neutral_us u16,
 *                 throttle_brake_us u16, pulse_min_us u16, pulse_max_us u16  (12 bytes)
 *     TELEM 0x81  seq u16 (last applied), steering_us u16, throttle_us u16,
 *                 frames_ok u32, frames_rejected u32, ms_since_valid u16,
 *                 state u8                                                (18 bytes)
 *
 * A CMD is applied only if its CRC, length and pulse widths are valid and its
 * sequence number is newer than the last applied one (a replayed or reordered
 * frame is rejected).  SYNC starts a new session (the host restarted): the
 * sequence window is forgotten and READY is sent again.
 *
 * Failsafe: FTL_FAILSAFE_MS without a valid CMD -> neutral steering and
 * neutral throttle (the ESC brakes at neutral).  A CMD with FTL_FLAG_ESTOP ->
 * the ESC's brake pulse, latched until a CMD carries FTL_FLAG_ARM without
 * FTL_FLAG_ESTOP.
 */
#ifndef FTL_PROTOCOL_H
#define FTL_PROTOCOL_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define FTL_PROTOCOL_VERSION 1u

#define FTL_MSG_CMD 0x01u
#define FTL_MSG_SYNC 0x02u
#define FTL_MSG_READY 0x80u
#define FTL_MSG_TELEM 0x81u

#define FTL_CMD_LEN 8u
#define FTL_SYNC_LEN 1u
#define FTL_READY_LEN 12u
#define FTL_TELEM_LEN 18u

#define FTL_FLAG_ESTOP 0x01u
#define FTL_FLAG_ARM 0x02u

/* Board states reported in TELEM. */
#define FTL_STATE_FAILSAFE 0u
#define FTL_STATE_RUNNING 1u
#define FTL_STATE_ESTOP 2u

/* The board's own safe outputs: they must not depend on the host. */
#ifndef FTL_STEER_NEUTRAL_US
#define FTL_STEER_NEUTRAL_US 1500u
#endif
#ifndef FTL_THROTTLE_NEUTRAL_US
#define FTL_THROTTLE_NEUTRAL_US 1500u
#endif
#ifndef FTL_THROTTLE_BRAKE_US
#define FTL_THROTTLE_BRAKE_US 1000u
#endif
#ifndef FTL_PULSE_MIN_US
#define FTL_PULSE_MIN_US 900u
#endif
#ifndef FTL_PULSE_MAX_US
#define FTL_PULSE_MAX_US 2100u
#endif
#ifndef FTL_FAILSAFE_MS
#define FTL_FAILSAFE_MS 250u
#endif

/* Longest encoded frame accepted (delimiter excluded); longer -> rejected. */
#define FTL_RX_MAX 32u
/* Largest encoded frame the board sends, delimiter included. */
#define FTL_TX_MAX 24u

typedef struct {
    uint8_t rx[FTL_RX_MAX];
    uint8_t rx_len;
    uint8_t rx_overflow;
    uint8_t have_seq;
    uint8_t state;
    uint8_t sync_requested;  /* a SYNC arrived: the caller sends READY */
    uint16_t last_seq;
    uint16_t steering_us;    /* pulse widths being applied */
    uint16_t throttle_us;
    uint32_t frames_ok;
    uint32_t frames_rejected;
    uint32_t last_valid_ms;
    uint8_t ever_valid;
} ftl_core;

uint16_t ftl_crc16(const uint8_t *data, size_t len);
/* COBS: out must hold len + len / 254 + 1 bytes; returns the encoded length. */
size_t ftl_cobs_encode(const uint8_t *in, size_t len, uint8_t *out);
/* Returns the decoded length, or 0 for malformed input. */
size_t ftl_cobs_decode(const uint8_t *in, size_t len, uint8_t *out, size_t cap);

void ftl_core_init(ftl_core *core, uint32_t now_ms);
/* Feed one received byte; returns 1 when it completed a frame (valid or not). */
int ftl_core_rx(ftl_core *core, uint8_t byte, uint32_t now_ms);
/* Apply the failsafe timeout; call every loop. */
void ftl_core_tick(ftl_core *core, uint32_t now_ms);
/* Frames to send, delimiter included; out holds FTL_TX_MAX bytes. */
size_t ftl_core_ready(uint8_t *out);
size_t ftl_core_telemetry(const ftl_core *core, uint32_t now_ms, uint8_t *out);
/* 1 once after a SYNC arrived (the caller then sends READY). */
int ftl_core_take_sync(ftl_core *core);
/* sizeof(ftl_core), for hosts that hold the state as opaque memory. */
size_t ftl_core_size(void);

#ifdef __cplusplus
}
#endif

#endif
