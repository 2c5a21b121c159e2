/* The protocol core: framing, checks, failsafe (see ftl_protocol.h). */
#include "ftl_protocol.h"

#include <string.h>

uint16_t ftl_crc16(const uint8_t *data, size_t len) {
    uint16_t crc = 0xFFFFu;
    for (size_t i = 0; i < len; ++i) {
        crc ^= (uint16_t)data[i] << 8;
        for (uint8_t bit = 0; bit < 8; ++bit) {
            crc = (crc & 0x8000u) ? (uint16_t)((crc << 1) ^ 0x1021u) : (uint16_t)(crc << 1);
        }
    }
    return crc;
}

size_t ftl_cobs_encode(const uint8_t *in, size_t len, uint8_t *out) {
    size_t code_at = 0, n = 1;
    uint8_t code = 1;
    for (size_t i = 0; i < len; ++i) {
        if (in[i] == 0) {
            out[code_at] = code;
            code_at = n++;
            code = 1;
        } else {
            out[n++] = in[i];
            if (++code == 0xFF) {
                out[code_at] = code;
                code_at = n++;
                code = 1;
            }
        }
    }
    out[code_at] = code;
    return n;
}

size_t ftl_cobs_decode(const uint8_t *in, size_t len, uint8_t *out, size_t cap) {
    size_t i = 0, n = 0;
    while (i < len) {
        uint8_t code = in[i++];
        if (code == 0) return 0;
        for (uint8_t k = 1; k < code; ++k) {
            if (i >= len || in[i] == 0 || n >= cap) return 0;
            out[n++] = in[i++];
        }
        if (code != 0xFF && i < len) {
            if (n >= cap) return 0;
            out[n++] = 0;
        }
    }
    return n;
}

static uint16_t get_u16(const uint8_t *p) { return (uint16_t)(p[0] | ((uint16_t)p[1] << 8)); }

static void put_u16(uint8_t *p, uint16_t v) {
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)(v >> 8);
}

static void put_u32(uint8_t *p, uint32_t v) {
    for (uint8_t i = 0; i < 4; ++i) p[i] = (uint8_t)(v >> (8 * i));
}

static void go_neutral(ftl_core *core) {
    core->steering_us = FTL_STEER_NEUTRAL_US;
    core->throttle_us = FTL_THROTTLE_NEUTRAL_US;
}

void ftl_core_init(ftl_core *core, uint32_t now_ms) {
    memset(core, 0, sizeof(*core));
    core->state = FTL_STATE_FAILSAFE;
    core->last_valid_ms = now_ms;
    go_neutral(core);
}

static int pulse_ok(uint16_t us) { return us >= FTL_PULSE_MIN_US && us <= FTL_PULSE_MAX_US; }

/* 1 if the frame was valid, 0 if it is to be rejected. */
static int handle_body(ftl_core *core, const uint8_t *body, size_t len, uint32_t now_ms) {
    if (len == FTL_SYNC_LEN && body[0] == FTL_MSG_SYNC) {
        core->have_seq = 0;
        core->sync_requested = 1;
        return 1;
    }
    if (len != FTL_CMD_LEN || body[0] != FTL_MSG_CMD) return 0;
    uint16_t seq = get_u16(body + 1), steer = get_u16(body + 3), throttle = get_u16(body + 5);
    uint8_t flags = body[7];
    if (!pulse_ok(steer) || !pulse_ok(throttle)) return 0;
    if (core->have_seq) {
        uint16_t ahead = (uint16_t)(seq - core->last_seq);
        if (ahead == 0 || ahead >= 0x8000u) return 0; /* replayed or older */
    }
    core->have_seq = 1;
    core->last_seq = seq;
    core->last_valid_ms = now_ms;
    core->ever_valid = 1;
    if (flags & FTL_FLAG_ESTOP) {
        core->state = FTL_STATE_ESTOP;
    } else if (core->state == FTL_STATE_ESTOP && !(flags & FTL_FLAG_ARM)) {
        /* latched: stays braking until re-armed */
    } else {
        core->state = FTL_STATE_RUNNING;
    }
    if (core->state == FTL_STATE_ESTOP) {
        core->steering_us = FTL_STEER_NEUTRAL_US;
        core->throttle_us = FTL_THROTTLE_BRAKE_US;
    } else {
        core->steering_us = steer;
        core->throttle_us = throttle;
    }
    return 1;
}

int ftl_core_rx(ftl_core *core, uint8_t byte, uint32_t now_ms) {
    if (byte != 0) {
        if (core->rx_len < FTL_RX_MAX) {
            core->rx[core->rx_len++] = byte;
        } else {
            core->rx_overflow = 1;
        }
        return 0;
    }
    if (core->rx_len == 0 && !core->rx_overflow) return 0; /* idle delimiter */
    uint8_t body[FTL_RX_MAX];
    int valid = 0;
    if (!core->rx_overflow) {
        size_t n = ftl_cobs_decode(core->rx, core->rx_len, body, sizeof body);
        if (n >= 3) {
            uint16_t crc = (uint16_t)(((uint16_t)body[n - 2] << 8) | body[n - 1]);
            if (crc == ftl_crc16(body, n - 2)) valid = handle_body(core, body, n - 2, now_ms);
        }
    }
    if (valid) {
        core->frames_ok++;
    } else {
        core->frames_rejected++;
    }
    core->rx_len = 0;
    core->rx_overflow = 0;
    return 1;
}

void ftl_core_tick(ftl_core *core, uint32_t now_ms) {
    if (core->state == FTL_STATE_RUNNING && (uint32_t)(now_ms - core->last_valid_ms) > FTL_FAILSAFE_MS) {
        core->state = FTL_STATE_FAILSAFE;
        go_neutral(core);
    }
}

static size_t frame(const uint8_t *body, size_t len, uint8_t *out) {
    uint8_t raw[FTL_TELEM_LEN + 2];
    memcpy(raw, body, len);
    uint16_t crc = ftl_crc16(body, len);
    raw[len] = (uint8_t)(crc >> 8);
    raw[len + 1] = (uint8_t)(crc & 0xFFu);
    size_t n = ftl_cobs_encode(raw, len + 2, out);
    out[n++] = 0;
    return n;
}

size_t ftl_core_ready(uint8_t *out) {
    uint8_t body[FTL_READY_LEN];
    body[0] = FTL_MSG_READY;
    body[1] = FTL_PROTOCOL_VERSION;
    put_u16(body + 2, FTL_STEER_NEUTRAL_US);
    put_u16(body + 4, FTL_THROTTLE_NEUTRAL_US);
    put_u16(body + 6, FTL_THROTTLE_BRAKE_US);
    put_u16(body + 8, FTL_PULSE_MIN_US);
    put_u16(body + 10, FTL_PULSE_MAX_US);
    return frame(body, sizeof body, out);
}

size_t ftl_core_telemetry(const ftl_core *core, uint32_t now_ms, uint8_t *out) {
    uint8_t body[FTL_TELEM_LEN];
    uint32_t since = core->ever_valid ? (uint32_t)(now_ms - core->last_valid_ms) : 0xFFFFu;
    body[0] = FTL_MSG_TELEM;
    put_u16(body + 1, core->last_seq);
    put_u16(body + 3, core->steering_us);
    put_u16(body + 5, core->throttle_us);
    put_u32(body + 7, core->frames_ok);
    put_u32(body + 11, core->frames_rejected);
    put_u16(body + 15, since > 0xFFFFu ? 0xFFFFu : (uint16_t)since);
    body[17] = core->state;
    return frame(body, sizeof body, out);
}

int ftl_core_take_sync(ftl_core *core) {
    int requested = core->sync_requested;
    core->sync_requested = 0;
    return requested;
}

size_t ftl_core_size(void) { return sizeof(ftl_core); }
