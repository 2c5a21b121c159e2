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
 *     CMD   0x01  session u16, seq u16, steering_us u16, throttle_us u16, flags u8   (10 bytes)
 *     SYNC  0x02  session u16, seq u16 (the last seq the host sent)                  (5 bytes)
 *   board -> host
 *     READY 0x80  version u8, steer_neutral_us u16, throttle_neutral_us u16,
 *                 throttle_brake_us u16, pulse_min_us u16, pulse_max_us u16,
 *                 reset_cause u8, session u16                                      (15 bytes)
 *     TELEM 0x81  seq u16 (of the last CMD applied), steering_us u16, throttle_us u16,
 *                 frames_ok u32, frames_rejected u32, ms_since_valid u16,
 *                 state u8, session u16, rejected_in_row u8,
 *                 odo_edges u32, odo_period_us u32                                 (29 bytes)
 *
 * Odometry.  A wheel encoder (a hall sensor or an optical encoder's one channel) raises an
 * interrupt per edge; ftl_core_encoder_edge counts it.  TELEM reports the edges since the board
 * started (odo_edges, wrapping at 2^32: the distance, in edges) and the microseconds between the
 * last two (odo_period_us: the speed; 0 before the second edge, and once the last edge is older
 * than FTL_ODO_STALE_MS: the wheel stopped).  The host turns them into metres and m/s with the
 * calibration's metres per edge.  One channel has no direction: the car drives forward only.
 *
 * Sessions and sequence numbers.  The host draws a session number (not 0) at
 * start and sends SYNC with it; every CMD carries it, and a CMD of another
 * session is rejected, so frames a restarted host left buffered (or any other
 * session's) never drive.  A CMD is applied only if its CRC, length, session
 * and pulse widths are valid and its sequence number is 1 to FTL_SEQ_WINDOW
 * ahead of the last one (a replayed, reordered or far-ahead frame is rejected:
 * a corrupted or forged number can lock the host out for at most
 * FTL_SEQ_WINDOW frames).  SYNC anchors the window at its seq (older frames
 * stay rejected) and is answered with READY; the host sends it again after
 * FTL_RESYNC_AFTER rejections in a row (TELEM's rejected_in_row).  Without a
 * key the link does not resist a deliberate attacker on the wire: the CRC and
 * the session only keep faults and stale frames out.
 *
 * The rule: the board drives only after an explicit ARM.  At power-on, after
 * a watchdog reset, after a SYNC of a new session and on every failsafe the
 * board holds neutral steering and neutral throttle (the ESC brakes at
 * neutral) in state DISARMED or FAILSAFE, latched: valid CMDs are counted but
 * not applied until one carries FTL_FLAG_ARM (without FTL_FLAG_ESTOP).
 * Failsafe: FTL_FAILSAFE_MS without a valid CMD.
 *
 * Calibration (ftl calibrate, wheels up): a valid CMD carrying FTL_FLAG_ARM and FTL_FLAG_CALIBRATE
 * puts the board in CALIBRATE, where it applies CMDs that carry FTL_FLAG_CALIBRATE with pulses of
 * FTL_CAL_PULSE_MIN_US..FTL_CAL_PULSE_MAX_US and a throttle of at most FTL_CAL_THROTTLE_MAX_US (a
 * slow turn of the wheels); any other pulse in such a CMD is rejected, as a bad frame is.  A CMD
 * without the flag ends calibration (DISARMED: the host must ARM again), as does one carrying it
 * without ARM while RUNNING: the board never slips from driving into calibration or back.  The
 * failsafe and the e-stop work in CALIBRATE as they do in RUNNING.  A CMD with FTL_FLAG_ESTOP
 * -> the ESC's brake pulse, latched the same way.  The AVR builds also run the
 * hardware watchdog, which resets a hung loop (the pins are silent during the
 * reset: the ESC must brake on signal loss) into DISARMED, and report the
 * reset's cause in READY.
 */
#ifndef FTL_PROTOCOL_H
#define FTL_PROTOCOL_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define FTL_PROTOCOL_VERSION 3u

#define FTL_MSG_CMD 0x01u
#define FTL_MSG_SYNC 0x02u
#define FTL_MSG_READY 0x80u
#define FTL_MSG_TELEM 0x81u
/* Test builds only (-DFTL_TEST_HOOKS): a 1-byte frame that makes the loop hang (the watchdog test). */
#define FTL_MSG_TEST_HANG 0x7Fu

#define FTL_CMD_LEN 10u
#define FTL_SYNC_LEN 5u
#define FTL_READY_LEN 15u
#define FTL_TELEM_LEN 29u

#define FTL_FLAG_ESTOP 0x01u
#define FTL_FLAG_ARM 0x02u
#define FTL_FLAG_CALIBRATE 0x04u

/* Board states reported in TELEM. */
#define FTL_STATE_FAILSAFE 0u /* no valid CMD for FTL_FAILSAFE_MS: neutral, latched until ARM */
#define FTL_STATE_RUNNING 1u
#define FTL_STATE_ESTOP 2u    /* brake, latched until ARM without ESTOP */
#define FTL_STATE_DISARMED 3u /* power-on, reset, new session: neutral until ARM */
#define FTL_STATE_CALIBRATE 4u /* ARM + CALIBRATE: calibration pulses only (see above) */

/* Causes of the last reset reported in READY. */
#define FTL_RESET_POWER_ON 0u
#define FTL_RESET_WATCHDOG 1u
#define FTL_RESET_EXTERNAL 2u
#define FTL_RESET_BROWN_OUT 3u
#define FTL_RESET_UNKNOWN 0xFFu

/* How far ahead of the last applied sequence number a CMD may be. */
#define FTL_SEQ_WINDOW 8u
/* Rejections in a row after which the host sends SYNC again. */
#define FTL_RESYNC_AFTER 3u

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
/* Pulses the calibration mode accepts, us; its throttle is capped (the wheels are up). */
#define FTL_CAL_PULSE_MIN_US 1000u
#define FTL_CAL_PULSE_MAX_US 2000u
#ifndef FTL_CAL_THROTTLE_MAX_US
#define FTL_CAL_THROTTLE_MAX_US (FTL_THROTTLE_NEUTRAL_US + 150u)
#endif
/* An encoder edge older than this means the wheel stands still (TELEM's odo_period_us is 0), ms. */
#ifndef FTL_ODO_STALE_MS
#define FTL_ODO_STALE_MS 250u
#endif

/* Longest encoded frame accepted (delimiter excluded); longer -> rejected. */
#define FTL_RX_MAX 32u
/* Largest encoded frame the board sends, delimiter included: body, CRC, one COBS byte, the delimiter. */
#define FTL_TX_MAX 33u

typedef struct {
    uint8_t rx[FTL_RX_MAX];
    uint8_t rx_len;
    uint8_t rx_overflow;
    uint8_t state;
    uint8_t sync_requested;  /* a SYNC arrived: the caller sends READY */
    uint8_t reset_cause;     /* FTL_RESET_*: what READY reports */
    uint8_t rejected_in_row; /* frames rejected since the last valid one (saturates at 255) */
    uint16_t session;        /* 0: none yet (every CMD is rejected until a SYNC) */
    uint16_t last_seq;       /* the window's anchor: the last valid CMD's seq, or a SYNC's */
    uint16_t applied_seq;    /* the seq of the CMD whose pulses are out (what TELEM reports) */
    uint16_t steering_us;    /* pulse widths being applied */
    uint16_t throttle_us;
    uint32_t frames_ok;
    uint32_t frames_rejected;
    uint32_t last_valid_ms;
    uint8_t ever_valid;
    uint32_t odo_edges;       /* encoder edges since init (wraps) */
    uint32_t odo_last_edge_us; /* the last edge's time, us */
    uint32_t odo_period_us;   /* between the last two edges, us (0: fewer than two, or stood still) */
    uint8_t odo_started;      /* an edge has come */
#ifdef FTL_TEST_HOOKS
    uint8_t test_hang;
#endif
} ftl_core;

uint16_t ftl_crc16(const uint8_t *data, size_t len);
/* COBS: out must hold len + len / 254 + 1 bytes; returns the encoded length. */
size_t ftl_cobs_encode(const uint8_t *in, size_t len, uint8_t *out);
/* Returns the decoded length, or 0 for malformed input. */
size_t ftl_cobs_decode(const uint8_t *in, size_t len, uint8_t *out, size_t cap);

/* reset_cause: FTL_RESET_* (what the caller read from the MCU's reset flags). */
void ftl_core_init(ftl_core *core, uint32_t now_ms, uint8_t reset_cause);
/* Feed one received byte; returns 1 when it completed a frame (valid or not). */
int ftl_core_rx(ftl_core *core, uint8_t byte, uint32_t now_ms);
/* One encoder edge at now_us (the clock of now_ms, in us: now_ms * 1000 mod 2^32 must be the same time).
 * On the AVR builds an interrupt calls it; the caller keeps telemetry from running at the same time. */
void ftl_core_encoder_edge(ftl_core *core, uint32_t now_us);
/* Apply the failsafe timeout and the encoder's standstill; call every loop. */
void ftl_core_tick(ftl_core *core, uint32_t now_ms);
/* Frames to send, delimiter included; out holds FTL_TX_MAX bytes. */
size_t ftl_core_ready(const ftl_core *core, uint8_t *out);
size_t ftl_core_telemetry(const ftl_core *core, uint32_t now_ms, uint8_t *out);
/* 1 once after a SYNC arrived (the caller then sends READY). */
int ftl_core_take_sync(ftl_core *core);
/* sizeof(ftl_core), for hosts that hold the state as opaque memory. */
size_t ftl_core_size(void);

#ifdef __cplusplus
}
#endif

#endif
