// georover — Arduino Uno firmware of the four-wheeled skid-steer exploration rover.
//
// Board: Arduino Uno (ATmega328P, 16 MHz). All robot logic is core::Controller (core/controller.h), the
// same code the host simulator tests; this sketch is only the board layer: pins, interrupts, I2C sensor
// drivers, the fixed-rate loop (firmware/rover.h). Pin map, build and flashing: docs/firmware.md.
//
// In the repository this file is built by CMake (firmware/CMakeLists.txt). For the Arduino IDE or
// arduino-cli, run scripts/export-arduino-sketch DIR and open DIR/georover/georover.ino: the export copies
// the board layer and core/ into the sketch folder and rewrites the #include paths below.
#include <Arduino.h>

#include "firmware/rover.h"

void setup() { fw::rover_setup(); }

void loop() { fw::rover_loop(); }
