// follow-the-leader car board, Arduino Mega 2560 (Arduino IDE or arduino-cli, board "Arduino Mega or Mega 2560").
//
// The same behaviour as the bare-metal build in ../avr/main.c (which is what the tests run in simavr),
// on the Arduino core: Serial at 115200 baud, millis() for the failsafe clock, and Timer1 driving the
// steering servo on pin 11 (OC1A) and the ESC on pin 12 (OC1B) with 50 Hz hardware PWM (no Servo
// library: its interrupt-driven pulses jitter while Serial is busy).  The protocol and the failsafe are
// ftl_protocol.c, shared by every build.  The hardware watchdog (120 ms) resets a hung loop; the Mega's
// bootloader clears the reset flags, so READY reports FTL_RESET_UNKNOWN here (the bare build reports the
// cause), and after any reset the board stays DISARMED until the host's ARM.  The wheel encoder's output
// goes to pin 2 (INT4, pulled up): each rising edge is counted by the core, stamped with micros().
#include <avr/wdt.h>

#include "ftl_protocol.h"

static ftl_core core;
static uint8_t out[FTL_TX_MAX];
static unsigned long last_telemetry = 0;
static const unsigned long TELEMETRY_PERIOD_MS = 100;

static const uint8_t ENCODER_PIN = 2;

static void on_encoder_edge() { ftl_core_encoder_edge(&core, (uint32_t)micros()); }

static void apply_pulses() {
  OCR1A = (uint16_t)(core.steering_us * 2u);  // 0.5 us per timer tick
  OCR1B = (uint16_t)(core.throttle_us * 2u);
}

void setup() {
  pinMode(11, OUTPUT);
  pinMode(12, OUTPUT);
  // Timer1: fast PWM with ICR1 as TOP, clear on compare match, prescaler 8 -> 20 ms period
  TCCR1A = _BV(COM1A1) | _BV(COM1B1) | _BV(WGM11);
  TCCR1B = _BV(WGM13) | _BV(WGM12) | _BV(CS11);
  ICR1 = (uint16_t)(F_CPU / 8UL / 50UL - 1UL);
  ftl_core_init(&core, millis(), FTL_RESET_UNKNOWN);
  apply_pulses();
  pinMode(ENCODER_PIN, INPUT_PULLUP);
  attachInterrupt(digitalPinToInterrupt(ENCODER_PIN), on_encoder_edge, RISING);
  Serial.begin(115200);
  Serial.write(out, ftl_core_ready(&core, out));
  wdt_enable(WDTO_120MS);
}

void loop() {
  wdt_reset();
  unsigned long now = millis();
  bool answered = false;
  while (Serial.available() > 0) {
    if (ftl_core_rx(&core, (uint8_t)Serial.read(), now)) {
      if (ftl_core_take_sync(&core)) {
        Serial.write(out, ftl_core_ready(&core, out));
      }
      answered = true;
    }
  }
  noInterrupts();  // the encoder's interrupt writes the odometry fields these read
  ftl_core_tick(&core, now);
  interrupts();
  apply_pulses();
  if (answered || now - last_telemetry >= TELEMETRY_PERIOD_MS) {
    noInterrupts();
    size_t length = ftl_core_telemetry(&core, now, out);
    interrupts();
    Serial.write(out, length);
    last_telemetry = now;
  }
}
