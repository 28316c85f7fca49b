// imutester-cli ports: the serial ports the system knows.
#include "BoardLink.h"
#include "Command.h"

#include "cli/ArgParser.h"
#include "io/JsonWriter.h"
#include "serial/Ports.h"

#include <ostream>

namespace imutester::cli {
namespace {

int runPorts(CommandContext& context) {
    ArgParser args("ports", {{"format", true, "text|json", "output format (default text)"},
                             {"help", false, "", "show this help"}});
    args.parse(context.args);
    if (args.has("help")) {
        context.out
            << "Usage: imutester-cli ports [--format json]\n\n"
               "Lists the serial ports with their description and USB VID:PID.\n"
               "Pseudo-terminals (imutester-sim, socat) are not listed: pass their path.\n\n"
            << args.usage();
        return kExitOk;
    }
    rejectPositional(args);
    const std::string format = args.choiceOr("format", {"text", "json"}, "text");
    const std::vector<serial::PortInfo> ports = serial::listPorts();
    if (format == "json") {
        io::JsonWriter json;
        json.beginArray();
        for (const serial::PortInfo& p : ports) {
            json.beginObject();
            json.field("name", p.name).field("description", p.description);
            json.field("transport", p.transport);
            const std::string id = serial::usbId(p);
            json.key("usb_id");
            if (id.empty()) {
                json.null();
            } else {
                json.value(id);
            }
            json.field("manufacturer", p.manufacturer).field("product", p.product);
            json.field("serial_number", p.serialNumber);
            json.endObject();
        }
        json.endArray();
        context.out << json.str() << '\n';
        return kExitOk;
    }
    if (ports.empty()) {
        context.out << "no serial ports found (a board over USB appears as /dev/ttyUSB* or "
                       "/dev/ttyACM*)\n";
        return kExitOk;
    }
    for (const serial::PortInfo& p : ports) {
        context.out << p.name;
        if (const std::string id = serial::usbId(p); !id.empty()) {
            context.out << "  [" << id << "]";
        }
        if (!p.description.empty()) {
            context.out << "  " << p.description;
        }
        context.out << '\n';
    }
    return kExitOk;
}

const bool registered =
    registerCommand({"ports", "ports [--format json]",
                     "list serial ports (name, description, USB VID:PID)", runPorts});

} // namespace
} // namespace imutester::cli
