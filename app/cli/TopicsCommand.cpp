// imutester-cli topics: what a log (PX4 ULog, ROS 1 bag, MCAP, rosbag2 SQLite, timestamped CSV)
// holds: its topics with message count, rate and span, and the IMU topic the app proposes.
#include "CliSupport.h"
#include "Command.h"

#include "io/InputError.h"
#include "io/JsonWriter.h"
#include "logs/LogReader.h"

#include <cstdio>
#include <ostream>

namespace imutester::cli {
namespace {

constexpr const char* kSynopsis = "topics FILE [--format text|json] [--output PATH]";

std::string formatJson(const logs::LogContents& c) {
    io::JsonWriter json;
    const auto proposed = c.proposedImuTopic();
    json.beginObject().field("file", c.source).field("format", logs::formatName(c.format));
    json.key("proposed_imu_topic");
    if (proposed) {
        json.value(c.topics[*proposed].name);
    } else {
        json.null();
    }
    json.key("topics").beginArray();
    for (const logs::TopicInfo& t : c.topics) {
        json.beginObject()
            .field("name", t.name)
            .field("type", t.type)
            .field("messages", static_cast<std::size_t>(t.messages))
            .field("undecoded", static_cast<std::size_t>(t.undecoded))
            .field("rate_hz", t.rateHz())
            .field("span_s", t.spanS())
            .field("imu", t.isImu());
        json.key("axes").beginArray();
        for (const std::string& a : t.axes) {
            json.value(a);
        }
        json.endArray().key("fields").beginArray();
        for (const std::string& f : t.fields) {
            json.value(f);
        }
        json.endArray().endObject();
    }
    json.endArray().key("warnings").beginArray();
    for (const std::string& w : c.warnings) {
        json.value(w);
    }
    json.endArray().endObject();
    return json.str() + '\n';
}

std::string formatText(const logs::LogContents& c) {
    std::string text = c.source + ": " + std::string(logs::formatName(c.format)) + ", " +
                       std::to_string(c.topics.size()) + " topics\n";
    char line[512];
    for (const logs::TopicInfo& t : c.topics) {
        std::string axes;
        for (const std::string& a : t.axes) {
            axes += (axes.empty() ? "" : " ") + a;
        }
        std::snprintf(line, sizeof line, "  %-28s %-32s %9llu msgs %10.3f Hz %10.3f s%s%s\n",
                      t.name.c_str(), t.type.c_str(), static_cast<unsigned long long>(t.messages),
                      t.rateHz(), t.spanS(), axes.empty() ? "" : "  axes: ", axes.c_str());
        text += line;
    }
    const auto proposed = c.proposedImuTopic();
    text += proposed ? "IMU topic: " + c.topics[*proposed].name + "\n"
                     : std::string("no IMU topic (gyro, accelerometer or magnetometer) in the "
                                   "log\n");
    return text;
}

int run(CommandContext& context) {
    ArgParser args("topics", {{"format", true, "text|json", "output format (default text)"},
                              {"output", true, "PATH", "write to PATH instead of standard output"},
                              {"help", false, "", "show this help"}});
    args.parse(context.args);
    if (printHelpIfAsked(args, kSynopsis, context.out)) {
        return kExitOk;
    }
    if (args.positional().size() != 1) {
        throw io::InputError("topics needs exactly one FILE (see --help)");
    }
    const std::string format = args.choiceOr("format", {"text", "json"}, "text");
    const logs::LogContents c = logs::listTopics(args.positional()[0]);
    for (const std::string& w : c.warnings) {
        context.err << "warning: " << w << '\n';
    }
    emit(args, context.out, format == "json" ? formatJson(c) : formatText(c));
    return kExitOk;
}

const bool registered = registerCommand(
    {"topics", kSynopsis, "topics of a ULog, ROS bag, MCAP, rosbag2 or CSV log", &run});

} // namespace
} // namespace imutester::cli
