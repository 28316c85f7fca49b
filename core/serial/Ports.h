#pragma once

#include "serial/Transport.h"

#include <memory>
#include <string>
#include <vector>

namespace imutester::serial {

// A serial port the system knows.
struct PortInfo {
    std::string name;        // /dev/ttyUSB0
    std::string description; // "CP2102 USB to UART Bridge Controller"
    std::string transport;   // "usb", "native", "bluetooth"
    int usbVid = -1;         // -1 when not a USB device
    int usbPid = -1;
    std::string manufacturer;
    std::string product;
    std::string serialNumber;
};

// The ports libserialport finds (pseudo-terminals are not listed: give their path).
[[nodiscard]] std::vector<PortInfo> listPorts();

// The USB serial number of the adapter behind path (libserialport's sp_get_port_usb_serial),
// or empty: not USB, none given, a pseudo-terminal, or no such port.
[[nodiscard]] std::string usbSerialNumber(const std::string& path);

// True when path (or the file a link points to) is a pseudo-terminal slave (/dev/pts/N).
[[nodiscard]] bool isPseudoTerminal(const std::string& path);

// Opens the port with the transport that fits it: termios for pseudo-terminals, libserialport
// for everything else. Throws SerialError.
[[nodiscard]] std::unique_ptr<Transport> openTransport(const PortSettings& settings);

// "10c4:ea60", or empty when not USB.
[[nodiscard]] std::string usbId(const PortInfo& port);

} // namespace imutester::serial
