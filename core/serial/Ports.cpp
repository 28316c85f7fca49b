#include "serial/Ports.h"

#include "serial/LibSerialPortTransport.h"
#include "serial/SerialError.h"
#include "serial/TermiosTransport.h"

#include <libserialport.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>

#include <sys/stat.h>
#include <sys/sysmacros.h>

namespace imutester::serial {
namespace {

std::string text(const char* s) {
    return s == nullptr ? std::string() : std::string(s);
}

} // namespace

std::vector<PortInfo> listPorts() {
    sp_port** ports = nullptr;
    if (sp_list_ports(&ports) != SP_OK) {
        return {};
    }
    std::vector<PortInfo> out;
    for (sp_port** p = ports; *p != nullptr; ++p) {
        PortInfo info;
        info.name = text(sp_get_port_name(*p));
        info.description = text(sp_get_port_description(*p));
        switch (sp_get_port_transport(*p)) {
        case SP_TRANSPORT_USB:
            info.transport = "usb";
            if (sp_get_port_usb_vid_pid(*p, &info.usbVid, &info.usbPid) != SP_OK) {
                info.usbVid = info.usbPid = -1;
            }
            info.manufacturer = text(sp_get_port_usb_manufacturer(*p));
            info.product = text(sp_get_port_usb_product(*p));
            info.serialNumber = text(sp_get_port_usb_serial(*p));
            break;
        case SP_TRANSPORT_BLUETOOTH:
            info.transport = "bluetooth";
            break;
        default:
            info.transport = "native";
            break;
        }
        out.push_back(std::move(info));
    }
    sp_free_port_list(ports);
    return out;
}

std::string usbSerialNumber(const std::string& path) {
    if (path.empty() || isPseudoTerminal(path)) {
        return {};
    }
    // A link (/dev/serial/by-id/...) is asked about the device it points to.
    char* real = ::realpath(path.c_str(), nullptr);
    const std::string device = real != nullptr ? std::string(real) : path;
    std::free(real);
    sp_port* port = nullptr;
    if (sp_get_port_by_name(device.c_str(), &port) != SP_OK) {
        return {};
    }
    std::string serial;
    if (sp_get_port_transport(port) == SP_TRANSPORT_USB) {
        serial = text(sp_get_port_usb_serial(port));
    }
    sp_free_port(port);
    return serial;
}

bool isPseudoTerminal(const std::string& path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0 || !S_ISCHR(st.st_mode)) {
        return false;
    }
    // Unix98 pseudo-terminal slaves have majors 136 to 143 (Linux devices.txt).
    const unsigned int m = major(st.st_rdev);
    return m >= 136 && m <= 143;
}

std::unique_ptr<Transport> openTransport(const PortSettings& settings) {
    if (settings.port.empty()) {
        throw SerialError(SerialErrorKind::NotFound, "no port given");
    }
    if (isPseudoTerminal(settings.port)) {
        return std::make_unique<TermiosTransport>(settings);
    }
    return std::make_unique<LibSerialPortTransport>(settings);
}

std::string usbId(const PortInfo& port) {
    if (port.usbVid < 0 || port.usbPid < 0) {
        return {};
    }
    char buffer[16];
    std::snprintf(buffer, sizeof buffer, "%04x:%04x", port.usbVid & 0xffff, port.usbPid & 0xffff);
    return buffer;
}

} // namespace imutester::serial
