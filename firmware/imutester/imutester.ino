// IMUTester firmware as an Arduino sketch (Arduino Uno or Nano, "Arduino AVR Boards").
//
// The firmware is plain C with its own UART, TWI and timer drivers (main.c and the files beside
// it, which the Arduino IDE compiles with this sketch). It defines main() itself, so the Arduino
// core's main(), setup()/loop(), Serial, Wire and millis() are not linked: nothing of the core
// runs, and Timer1, the TWI and USART0 belong to the firmware alone. This file is intentionally
// empty. See ../README.md for building with make and flashing with avrdude.
