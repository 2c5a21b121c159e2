/*
 * Bare ATmega2560 build of the car board (the same behaviour as the Arduino
 * sketch, without the Arduino core), for simavr and for flashing with avrdude.
 *
 * Steering servo on OC1A (PB5, Arduino pin 11), ESC on OC1B (PB6, pin 12):
 * Timer1 fast PWM with ICR1 as TOP, 0.5 us ticks, 20 ms period (50 Hz).
 * Timer0 gives a 1 ms clock for the failsafe (and, with its counter, a 4 us one for the encoder).
 * UART0 at 115200 baud.  The wheel encoder's output on INT4 (PE4, Arduino pin 2; pulled up, as a
 * hall sensor's open collector needs): every rising edge is counted by the core, stamped in us.
 *
 * The hardware watchdog (WATCHDOG_TIMEOUT, 120 ms) resets a loop that stops
 * running; start-up reads and clears the reset flags and disables the watchdog
 * before anything else (.init3), so a watchdog reset cannot loop, then enables
 * it again once the loop starts.  After any reset the core starts DISARMED
 * (see ftl_protocol.h: the board drives only after an explicit ARM) and READY
 * reports the reset's cause.
 */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/wdt.h>
#include <stdint.h>

#include "../ftl_car/ftl_protocol.h"

#ifndef F_CPU
#define F_CPU 16000000UL
#endif
#define BAUD 115200UL
#define TELEMETRY_PERIOD_MS 100u
#define WATCHDOG_TIMEOUT WDTO_120MS

/* MCUSR as it was at reset, read before anything can clear it. */
static uint8_t reset_flags __attribute__((section(".noinit")));

void read_reset_flags(void) __attribute__((naked, used, section(".init3")));
void read_reset_flags(void) {
    reset_flags = MCUSR;
    MCUSR = 0;
    wdt_disable();
}

static uint8_t reset_cause(uint8_t flags) {
    if (flags & _BV(WDRF)) return FTL_RESET_WATCHDOG;
    if (flags & _BV(BORF)) return FTL_RESET_BROWN_OUT;
    if (flags & _BV(EXTRF)) return FTL_RESET_EXTERNAL;
    if (flags & _BV(PORF)) return FTL_RESET_POWER_ON;
    return FTL_RESET_UNKNOWN;
}

static volatile uint32_t millis_count;
/* Shared with the encoder's interrupt, which writes only its odometry fields; the loop reads those (telemetry,
 * the standstill check) with interrupts off. */
static ftl_core core;
static volatile uint8_t rx_ring[64];
static volatile uint8_t rx_head, rx_tail;

ISR(TIMER0_COMPA_vect) { millis_count++; }

ISR(USART0_RX_vect) {
    uint8_t byte = UDR0;
    uint8_t next = (uint8_t)((rx_head + 1u) & 63u);
    if (next != rx_tail) {
        rx_ring[rx_head] = byte;
        rx_head = next;
    }
}

static uint32_t now_ms(void) {
    uint32_t t;
    uint8_t sreg = SREG;
    cli();
    t = millis_count;
    SREG = sreg;
    return t;
}

/* Microseconds on the millisecond clock's time line (millis * 1000 + Timer0's count, 4 us a count); called with
 * interrupts off. */
static uint32_t micros_locked(void) {
    uint32_t ms = millis_count;
    uint8_t count = TCNT0;
    if ((TIFR0 & _BV(OCF0A)) && count < 249u) {
        ms++; /* the counter wrapped, its interrupt not yet served */
    }
    return ms * 1000u + (uint32_t)count * 4u;
}

ISR(INT4_vect) { ftl_core_encoder_edge(&core, micros_locked()); }

static void uart_send(const uint8_t *data, size_t len) {
    for (size_t i = 0; i < len; ++i) {
        while (!(UCSR0A & _BV(UDRE0))) {
        }
        UDR0 = data[i];
    }
}

static void apply_pulses(void) {
    OCR1A = (uint16_t)(core.steering_us * 2u);
    OCR1B = (uint16_t)(core.throttle_us * 2u);
}

int main(void) {
    /* UART0, double speed */
    UCSR0A = _BV(U2X0);
    UBRR0 = (uint16_t)(F_CPU / (8UL * BAUD) - 1UL);
    UCSR0B = _BV(RXEN0) | _BV(TXEN0) | _BV(RXCIE0);
    UCSR0C = _BV(UCSZ01) | _BV(UCSZ00);
    /* Timer0: CTC at 1 kHz */
    TCCR0A = _BV(WGM01);
    TCCR0B = _BV(CS01) | _BV(CS00);
    OCR0A = (uint8_t)(F_CPU / 64UL / 1000UL - 1UL);
    TIMSK0 = _BV(OCIE0A);
    /* encoder: INT4 on PE4, input with pull-up, rising edges */
    DDRE &= (uint8_t)~_BV(PE4);
    PORTE |= _BV(PE4);
    EICRB = (uint8_t)((EICRB & (uint8_t)~(_BV(ISC41) | _BV(ISC40))) | _BV(ISC41) | _BV(ISC40));
    EIFR = _BV(INTF4);
    EIMSK |= _BV(INT4);
    /* Timer1: fast PWM, TOP = ICR1, clear on compare, prescaler 8 */
    DDRB |= _BV(PB5) | _BV(PB6);
    TCCR1A = _BV(COM1A1) | _BV(COM1B1) | _BV(WGM11);
    TCCR1B = _BV(WGM13) | _BV(WGM12) | _BV(CS11);
    ICR1 = (uint16_t)(F_CPU / 8UL / 50UL - 1UL);

    ftl_core_init(&core, 0, reset_cause(reset_flags));
    apply_pulses();
    sei();

    uint8_t out[FTL_TX_MAX];
    size_t length = ftl_core_ready(&core, out);
    uart_send(out, length);
    uint32_t last_telemetry = 0;
    wdt_enable(WATCHDOG_TIMEOUT);
    for (;;) {
        wdt_reset();
        uint32_t now = now_ms();
        int answered = 0;
        while (rx_tail != rx_head) {
            uint8_t byte = rx_ring[rx_tail];
            rx_tail = (uint8_t)((rx_tail + 1u) & 63u);
            if (ftl_core_rx(&core, byte, now)) {
                if (ftl_core_take_sync(&core)) {
                    length = ftl_core_ready(&core, out);
                    uart_send(out, length);
                }
                answered = 1;
            }
        }
#ifdef FTL_TEST_HOOKS
        while (core.test_hang) {
            /* a hung loop: only the watchdog gets the board out of here */
        }
#endif
        cli();
        ftl_core_tick(&core, now);
        sei();
        apply_pulses();
        if (answered || (uint32_t)(now - last_telemetry) >= TELEMETRY_PERIOD_MS) {
            cli();
            length = ftl_core_telemetry(&core, now, out);
            sei();
            uart_send(out, length);
            last_telemetry = now;
        }
    }
}
