/*
 * Runs the ATmega2560 build in simavr, in real time, with UART0 bridged to a
 * pty (simavr's uart_pty part), and reports the PWM pulses the board puts on
 * PB5 (steering) and PB6 (ESC) as it generates them.
 *
 * Usage: ftl_simavr FIRMWARE.elf [METRES_PER_EDGE]
 * stdin (a pipe): lines "wheel <m/s>", the wheel's speed from then on: the runner drives the encoder
 * pin (PE4, INT4) with a square wave of one rising edge per METRES_PER_EDGE (default 0.02) travelled,
 * in emulated time; "wheel 0" stops it.
 * stdout: "pty <path>" once, then "pwm <t_ms> <channel> <width_us>" for every
 * completed pulse whose width differs from the previous one on that channel,
 * and "pwm <t_ms> <channel> <width_us>" at least every 100 ms per channel;
 * "rx <t_ms>" for every frame delimiter the board's UART receives.  Every
 * time is emulated time (the CPU's cycles), so tests measure the firmware, not
 * this machine's load.
 */
#include <sys/select.h>
#include <unistd.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "avr_ioport.h"
#include "avr_uart.h"
#include "sim_avr.h"
#include "sim_elf.h"
#include "uart_pty.h"

#define FREQ 16000000UL

static avr_t *avr;
static uart_pty_t uart_pty;
static avr_cycle_count_t rise[2];
static long last_width[2] = {-1, -1};
static avr_cycle_count_t last_print[2];

static void on_pin(struct avr_irq_t *irq, uint32_t value, void *param) {
    (void)irq;
    int ch = (int)(intptr_t)param;
    if (value) {
        rise[ch] = avr->cycle;
        return;
    }
    if (!rise[ch]) return;
    long width = (long)((avr->cycle - rise[ch]) * 1000000ULL / FREQ);
    if (width != last_width[ch] || avr->cycle - last_print[ch] > FREQ / 10) {
        printf("pwm %.3f %d %ld\n", (double)avr->cycle * 1000.0 / FREQ, ch, width);
        fflush(stdout);
        last_width[ch] = width;
        last_print[ch] = avr->cycle;
    }
}

static void on_rx(struct avr_irq_t *irq, uint32_t value, void *param) {
    (void)irq;
    (void)param;
    if ((value & 0xFFu) == 0u) {
        printf("rx %.3f\n", (double)avr->cycle * 1000.0 / FREQ);
        fflush(stdout);
    }
}

/* The encoder: a square wave on PE4 while the wheel turns. */
static avr_irq_t *encoder_pin;
static double metres_per_edge = 0.02;
static double wheel_mps;
static int encoder_level, encoder_running;

static avr_cycle_count_t half_period_cycles(void) {
    double cycles = metres_per_edge / wheel_mps * (double)FREQ / 2.0;
    return cycles < 1.0 ? 1u : (avr_cycle_count_t)cycles;
}

static avr_cycle_count_t on_encoder_timer(struct avr_t *sim, avr_cycle_count_t when, void *param) {
    (void)sim;
    (void)param;
    if (wheel_mps <= 0.0) {
        encoder_level = 0;
        avr_raise_irq(encoder_pin, 0);
        encoder_running = 0;
        return 0;
    }
    encoder_level = !encoder_level;
    avr_raise_irq(encoder_pin, (uint32_t)encoder_level);
    return when + half_period_cycles();
}

static void set_wheel(double mps) {
    wheel_mps = mps > 0.0 ? mps : 0.0;
    if (wheel_mps > 0.0 && !encoder_running) {
        encoder_running = 1;
        avr_cycle_timer_register(avr, half_period_cycles(), on_encoder_timer, NULL);
    }
}

/* Read what arrived on stdin, without waiting; act on each complete "wheel" line. */
static void poll_stdin(void) {
    static char line[128];
    static size_t used;
    static int closed;
    while (!closed) {
        fd_set fds;
        struct timeval none = {0, 0};
        FD_ZERO(&fds);
        FD_SET(0, &fds);
        if (select(1, &fds, NULL, NULL, &none) <= 0) return;
        char c;
        if (read(0, &c, 1) != 1) {
            closed = 1;
            return;
        }
        if (c != '\n') {
            if (used < sizeof line - 1) line[used++] = c;
            continue;
        }
        line[used] = '\0';
        used = 0;
        double mps;
        if (sscanf(line, "wheel %lf", &mps) == 1) set_wheel(mps);
    }
}

static double wall_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

int main(int argc, char **argv) {
    if (argc != 2 && argc != 3) {
        fprintf(stderr, "usage: %s FIRMWARE.elf [METRES_PER_EDGE]\n", argv[0]);
        return 2;
    }
    if (argc == 3) {
        metres_per_edge = atof(argv[2]);
        if (!(metres_per_edge > 0.0)) {
            fprintf(stderr, "METRES_PER_EDGE must be positive, got %s\n", argv[2]);
            return 2;
        }
    }
    elf_firmware_t fw;
    memset(&fw, 0, sizeof fw);
    if (elf_read_firmware(argv[1], &fw) != 0) {
        fprintf(stderr, "cannot read %s\n", argv[1]);
        return 2;
    }
    avr = avr_make_mcu_by_name("atmega2560");
    if (!avr) return 2;
    avr_init(avr);
    fw.frequency = FREQ;
    avr_load_firmware(avr, &fw);
    avr->frequency = FREQ;
    avr->log = 0;
    uart_pty_init(avr, &uart_pty);
    uart_pty_connect(&uart_pty, '0');
    printf("pty %s\n", uart_pty.pty.slavename);
    fflush(stdout);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ('B'), 5), on_pin, (void *)(intptr_t)0);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ('B'), 6), on_pin, (void *)(intptr_t)1);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT), on_rx, NULL);
    encoder_pin = avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ('E'), 4);
    double start = wall_s();
    avr_cycle_count_t next_sync = FREQ / 1000;
    for (;;) {
        int state = avr_run(avr);
        if (state == cpu_Done || state == cpu_Crashed) break;
        if (avr->cycle >= next_sync) {
            /* real time: never let emulated time run ahead of the wall clock */
            double ahead = (double)avr->cycle / FREQ - (wall_s() - start);
            if (ahead > 0.0005) {
                struct timespec ts = {0, (long)(ahead * 1e9)};
                nanosleep(&ts, NULL);
            }
            next_sync = avr->cycle + FREQ / 1000;
            poll_stdin();
        }
    }
    return 0;
}
