/* The protocol core: framing, checks, failsafe (see ftl_protocol.h).
 *
 * Written to the MISRA C:2012 rules cppcheck's addon checks (.ci/run), but for
 * the deviations listed in firmware/misra-suppressions.txt with their reasons. */
#include "ftl_protocol.h"

#include <string.h>

_Static_assert((FTL_CMD_LEN + 2u + 2u) <= FTL_RX_MAX, "a CMD frame must fit the receive buffer");
_Static_assert((FTL_SYNC_LEN + 2u + 2u) <= FTL_RX_MAX, "a SYNC frame must fit the receive buffer");
_Static_assert((FTL_TELEM_LEN + 2u + 2u) <= FTL_TX_MAX, "a TELEM frame must fit the send buffer");
_Static_assert((FTL_READY_LEN + 2u + 2u) <= FTL_TX_MAX, "a READY frame must fit the send buffer");
_Static_assert(FTL_RX_MAX < 254u, "a frame is one COBS block: no 0xFF code to handle");
_Static_assert((FTL_SEQ_WINDOW > 0u) && (FTL_SEQ_WINDOW < 0x8000u), "the sequence window must be forward only");

uint16_t ftl_crc16(const uint8_t *data, size_t len) {
    uint16_t crc = 0xFFFFu;
    for (size_t i = 0u; i < len; ++i) {
        crc ^= (uint16_t)((uint16_t)data[i] << 8u);
        for (uint8_t bit = 0u; bit < 8u; ++bit) {
            if ((crc & 0x8000u) != 0u) {
                crc = (uint16_t)((uint16_t)(crc << 1u) ^ 0x1021u);
            } else {
                crc = (uint16_t)(crc << 1u);
            }
        }
    }
    return crc;
}

size_t ftl_cobs_encode(const uint8_t *in, size_t len, uint8_t *out) {
    size_t code_at = 0u;
    size_t n = 1u;
    uint8_t code = 1u;
    for (size_t i = 0u; i < len; ++i) {
        if (in[i] == 0u) {
            out[code_at] = code;
            code_at = n;
            n++;
            code = 1u;
        } else {
            out[n] = in[i];
            n++;
            code++;
            if (code == 0xFFu) {
                out[code_at] = code;
                code_at = n;
                n++;
                code = 1u;
            }
        }
    }
    out[code_at] = code;
    return n;
}

size_t ftl_cobs_decode(const uint8_t *in, size_t len, uint8_t *out, size_t cap) {
    size_t i = 0u;
    size_t n = 0u;
    int ok = 1;
    while ((ok != 0) && (i < len)) {
        uint8_t code = in[i];
        i++;
        if (code == 0u) {
            ok = 0;
        }
        for (uint8_t k = 1u; (ok != 0) && (k < code); ++k) {
            if ((i >= len) || (in[i] == 0u) || (n >= cap)) {
                ok = 0;
            } else {
                out[n] = in[i];
                n++;
                i++;
            }
        }
        if ((ok != 0) && (code != 0xFFu) && (i < len)) {
            if (n >= cap) {
                ok = 0;
            } else {
                out[n] = 0u;
                n++;
            }
        }
    }
    return (ok != 0) ? n : 0u;
}

static uint16_t get_u16(const uint8_t *p) { return (uint16_t)((uint16_t)p[0] | (uint16_t)((uint16_t)p[1] << 8u)); }

static void put_u16(uint8_t *p, uint16_t v) {
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)(v >> 8u);
}

static void put_u32(uint8_t *p, uint32_t v) {
    for (uint8_t i = 0u; i < 4u; ++i) {
        p[i] = (uint8_t)(v >> (8u * (uint32_t)i));
    }
}

static void go_neutral(ftl_core *core) {
    core->steering_us = FTL_STEER_NEUTRAL_US;
    core->throttle_us = FTL_THROTTLE_NEUTRAL_US;
}

static void apply_state(ftl_core *core, uint16_t steer, uint16_t throttle) {
    if ((core->state == FTL_STATE_RUNNING) || (core->state == FTL_STATE_CALIBRATE)) {
        core->steering_us = steer;
        core->throttle_us = throttle;
    } else if (core->state == FTL_STATE_ESTOP) {
        core->steering_us = FTL_STEER_NEUTRAL_US;
        core->throttle_us = FTL_THROTTLE_BRAKE_US;
    } else {
        go_neutral(core);
    }
}

void ftl_core_init(ftl_core *core, uint32_t now_ms, uint8_t reset_cause) {
    (void)memset(core, 0, sizeof(*core));
    core->state = FTL_STATE_DISARMED;
    core->reset_cause = reset_cause;
    core->last_valid_ms = now_ms;
    go_neutral(core);
}

static int pulse_ok(uint16_t us) { return ((us >= FTL_PULSE_MIN_US) && (us <= FTL_PULSE_MAX_US)) ? 1 : 0; }

static int calibration_pulses_ok(uint16_t steer, uint16_t throttle) {
    return ((steer >= FTL_CAL_PULSE_MIN_US) && (steer <= FTL_CAL_PULSE_MAX_US) && (throttle >= FTL_CAL_PULSE_MIN_US)
            && (throttle <= FTL_CAL_PULSE_MAX_US) && (throttle <= FTL_CAL_THROTTLE_MAX_US)) ? 1 : 0;
}

/* The state a valid CMD with these flags leaves the board in. */
static uint8_t next_state(uint8_t state, uint8_t flags) {
    uint8_t calibrating = ((flags & FTL_FLAG_CALIBRATE) != 0u) ? 1u : 0u;
    uint8_t next = state;
    if ((flags & FTL_FLAG_ESTOP) != 0u) {
        next = FTL_STATE_ESTOP;
    } else if ((flags & FTL_FLAG_ARM) != 0u) {
        next = (calibrating != 0u) ? FTL_STATE_CALIBRATE : FTL_STATE_RUNNING;
    } else if (((state == FTL_STATE_CALIBRATE) && (calibrating == 0u))
               || ((state == FTL_STATE_RUNNING) && (calibrating != 0u))) {
        next = FTL_STATE_DISARMED; /* never from calibration into driving, or back, without a new ARM */
    } else {
        /* the state stays: DISARMED, FAILSAFE and ESTOP are latched until ARM */
    }
    return next;
}

/* 1 if the SYNC was valid. */
static int handle_sync(ftl_core *core, const uint8_t *body) {
    uint16_t session = get_u16(&body[1]);
    int valid = 0;
    if (session != 0u) {
        if (session != core->session) { /* a new host: nothing it sent before counts, and it must arm */
            core->session = session;
            core->state = FTL_STATE_DISARMED;
            core->applied_seq = 0u;
            go_neutral(core);
        }
        core->last_seq = get_u16(&body[3]);
        core->sync_requested = 1u;
        valid = 1;
    }
    return valid;
}

/* 1 if the CMD was valid (then it is applied as the state allows). */
static int handle_command(ftl_core *core, const uint8_t *body, uint32_t now_ms) {
    uint16_t session = get_u16(&body[1]);
    uint16_t seq = get_u16(&body[3]);
    uint16_t steer = get_u16(&body[5]);
    uint16_t throttle = get_u16(&body[7]);
    uint8_t flags = body[9];
    uint16_t ahead = (uint16_t)(seq - core->last_seq);
    int valid = 0;
    int pulses_ok = ((flags & FTL_FLAG_CALIBRATE) != 0u) ? calibration_pulses_ok(steer, throttle)
                                                         : (((pulse_ok(steer) != 0) && (pulse_ok(throttle) != 0)) ? 1 : 0);
    /* another session's frame, a bad pulse (a calibration frame's stricter ones), or replayed, older or too far
     * ahead: rejected */
    if ((core->session != 0u) && (session == core->session) && (pulses_ok != 0) && (ahead != 0u)
        && (ahead <= FTL_SEQ_WINDOW)) {
        core->last_seq = seq;
        core->applied_seq = seq;
        core->last_valid_ms = now_ms;
        core->ever_valid = 1u;
        core->state = next_state(core->state, flags);
        apply_state(core, steer, throttle);
        valid = 1;
    }
    return valid;
}

/* 1 if the frame was valid, 0 if it is to be rejected. */
static int handle_body(ftl_core *core, const uint8_t *body, size_t len, uint32_t now_ms) {
    int valid = 0;
    if ((len == FTL_SYNC_LEN) && (body[0] == FTL_MSG_SYNC)) {
        valid = handle_sync(core, body);
#ifdef FTL_TEST_HOOKS
    } else if ((len == 1u) && (body[0] == FTL_MSG_TEST_HANG)) { /* test builds only: the caller hangs its loop */
        core->test_hang = 1u;
        valid = 1;
#endif
    } else if ((len == FTL_CMD_LEN) && (body[0] == FTL_MSG_CMD)) {
        valid = handle_command(core, body, now_ms);
    } else {
        valid = 0;
    }
    return valid;
}

int ftl_core_rx(ftl_core *core, uint8_t byte, uint32_t now_ms) {
    int completed = 0;
    if (byte != 0u) {
        if (core->rx_len < FTL_RX_MAX) {
            core->rx[core->rx_len] = byte;
            core->rx_len++;
        } else {
            core->rx_overflow = 1u;
        }
    } else if ((core->rx_len != 0u) || (core->rx_overflow != 0u)) { /* a delimiter after nothing is idle */
        int valid = 0;
        if (core->rx_overflow == 0u) {
            uint8_t body[FTL_RX_MAX];
            size_t n = ftl_cobs_decode(core->rx, core->rx_len, body, sizeof body);
            if (n >= 3u) {
                uint16_t crc = (uint16_t)((uint16_t)((uint16_t)body[n - 2u] << 8u) | (uint16_t)body[n - 1u]);
                if (crc == ftl_crc16(body, n - 2u)) {
                    valid = handle_body(core, body, n - 2u, now_ms);
                }
            }
        }
        if (valid != 0) {
            core->frames_ok++;
            core->rejected_in_row = 0u;
        } else {
            core->frames_rejected++;
            if (core->rejected_in_row < 0xFFu) {
                core->rejected_in_row++;
            }
        }
        core->rx_len = 0u;
        core->rx_overflow = 0u;
        completed = 1;
    } else {
        /* an idle delimiter */
    }
    return completed;
}

void ftl_core_encoder_edge(ftl_core *core, uint32_t now_us) {
    if (core->odo_started != 0u) {
        core->odo_period_us = now_us - core->odo_last_edge_us;
    }
    core->odo_started = 1u;
    core->odo_edges++;
    core->odo_last_edge_us = now_us;
}

void ftl_core_tick(ftl_core *core, uint32_t now_ms) {
    /* the wheel stood still for FTL_ODO_STALE_MS: speed 0 (checked every loop, long before the us clock wraps;
     * an edge stamped after now_ms, as the us clock runs ahead of the ms one within a ms, is not old) */
    uint32_t since_us = (uint32_t)(now_ms * 1000u) - core->odo_last_edge_us;
    if ((since_us < 0x80000000u) && (since_us > (FTL_ODO_STALE_MS * 1000u))) {
        core->odo_period_us = 0u;
    }
    if (((core->state == FTL_STATE_RUNNING) || (core->state == FTL_STATE_CALIBRATE))
        && ((uint32_t)(now_ms - core->last_valid_ms) > FTL_FAILSAFE_MS)) {
        core->state = FTL_STATE_FAILSAFE;
        go_neutral(core);
    }
}

static size_t frame(const uint8_t *body, size_t len, uint8_t *out) {
    uint8_t raw[FTL_TELEM_LEN + 2u];
    (void)memcpy(raw, body, len);
    uint16_t crc = ftl_crc16(body, len);
    raw[len] = (uint8_t)(crc >> 8u);
    raw[len + 1u] = (uint8_t)(crc & 0xFFu);
    size_t n = ftl_cobs_encode(raw, len + 2u, out);
    out[n] = 0u;
    return n + 1u;
}

size_t ftl_core_ready(const ftl_core *core, uint8_t *out) {
    uint8_t body[FTL_READY_LEN];
    body[0] = FTL_MSG_READY;
    body[1] = FTL_PROTOCOL_VERSION;
    put_u16(&body[2], FTL_STEER_NEUTRAL_US);
    put_u16(&body[4], FTL_THROTTLE_NEUTRAL_US);
    put_u16(&body[6], FTL_THROTTLE_BRAKE_US);
    put_u16(&body[8], FTL_PULSE_MIN_US);
    put_u16(&body[10], FTL_PULSE_MAX_US);
    body[12] = core->reset_cause;
    put_u16(&body[13], core->session);
    return frame(body, sizeof body, out);
}

size_t ftl_core_telemetry(const ftl_core *core, uint32_t now_ms, uint8_t *out) {
    uint8_t body[FTL_TELEM_LEN];
    uint32_t since = (core->ever_valid != 0u) ? (uint32_t)(now_ms - core->last_valid_ms) : 0xFFFFu;
    body[0] = FTL_MSG_TELEM;
    put_u16(&body[1], core->applied_seq);
    put_u16(&body[3], core->steering_us);
    put_u16(&body[5], core->throttle_us);
    put_u32(&body[7], core->frames_ok);
    put_u32(&body[11], core->frames_rejected);
    put_u16(&body[15], (since > 0xFFFFu) ? 0xFFFFu : (uint16_t)since);
    body[17] = core->state;
    put_u16(&body[18], core->session);
    body[20] = core->rejected_in_row;
    put_u32(&body[21], core->odo_edges);
    put_u32(&body[25], core->odo_period_us);
    return frame(body, sizeof body, out);
}

int ftl_core_take_sync(ftl_core *core) {
    int requested = 0;
    if (core->sync_requested != 0u) {
        requested = 1;
    }
    core->sync_requested = 0u;
    return requested;
}

size_t ftl_core_size(void) { return sizeof(ftl_core); }
