#include "server/request_log.h"

#include <atomic>
#include <cstdio>
#include <memory>

#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

namespace circumplex::server {
namespace {

std::atomic<LogFormat> g_format{LogFormat::kText};

// Text values: numbers and simple words bare, anything else JSON-quoted.
std::string TextValue(const nlohmann::ordered_json& v) {
  if (!v.is_string()) return v.dump();
  const std::string& s = v.get_ref<const std::string&>();
  bool bare = !s.empty();
  for (const char c : s) {
    if (c == ' ' || c == '"' || c == '=' || c == '\\' || static_cast<unsigned char>(c) < 0x20) {
      bare = false;
      break;
    }
  }
  return bare ? s : v.dump();
}

}  // namespace

bool ParseLogFormat(std::string_view name, LogFormat* format) {
  if (name == "text") {
    *format = LogFormat::kText;
  } else if (name == "json") {
    *format = LogFormat::kJson;
  } else {
    return false;
  }
  return true;
}

Status ConfigureLogging(LogFormat format, std::string_view level) {
  const spdlog::level::level_enum lvl = spdlog::level::from_str(std::string(level));
  // from_str maps unknown names to "off"; only "off" itself may mean that.
  if (lvl == spdlog::level::off && level != "off") {
    return InvalidArgumentError(
        "log level must be trace, debug, info, warn, error, critical "
        "or off, got '" +
        std::string(level) + "'");
  }
  auto logger = std::make_shared<spdlog::logger>("circumplex",
                                                 std::make_shared<spdlog::sinks::stderr_sink_mt>());
  // JSON lines carry time and level as fields; the event's fields follow.
  logger->set_pattern(format == LogFormat::kJson
                          ? R"({"time":"%Y-%m-%dT%H:%M:%S.%e%z","level":"%l",%v})"
                          : "%Y-%m-%dT%H:%M:%S.%e%z %l %v");
  logger->set_level(lvl);
  logger->flush_on(spdlog::level::info);
  spdlog::set_default_logger(logger);
  g_format = format;
  return Status::Ok();
}

std::string FormatEvent(LogFormat format, std::string_view event,
                        const nlohmann::ordered_json& fields) {
  if (format == LogFormat::kJson) {
    nlohmann::ordered_json j;
    j["event"] = std::string(event);
    for (const auto& [k, v] : fields.items()) j[k] = v;
    const std::string object = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    return object.substr(1, object.size() - 2);  // the pattern supplies the braces
  }
  std::string line(event);
  for (const auto& [k, v] : fields.items()) {
    line += ' ';
    line += k;
    line += '=';
    line += TextValue(v);
  }
  return line;
}

void LogEvent(spdlog::level::level_enum level, std::string_view event,
              const nlohmann::ordered_json& fields) {
  spdlog::log(level, "{}", FormatEvent(g_format, event, fields));
}

nlohmann::ordered_json RequestFields(const RequestRecord& r) {
  nlohmann::ordered_json j;
  j["id"] = r.id;
  j["method"] = r.method;
  j["peer"] = r.peer;
  j["clip"] = r.clip_id;
  j["frames_in"] = r.frames_in;
  if (r.method == "Stylize") j["frames_out"] = r.frames_out;
  j["status"] = GrpcCodeName(r.code);
  char ms[32];
  std::snprintf(ms, sizeof(ms), "%.3f", r.queue_ms);
  j["queue_ms"] = nlohmann::ordered_json::parse(ms);
  std::snprintf(ms, sizeof(ms), "%.3f", r.duration_ms);
  j["duration_ms"] = nlohmann::ordered_json::parse(ms);
  if (r.code != grpc::StatusCode::OK) {
    if (!r.reason.empty()) j["reason"] = r.reason;
    j["message"] = r.message;
  }
  return j;
}

void LogRequest(const RequestRecord& record) {
  spdlog::level::level_enum level = spdlog::level::info;
  switch (record.code) {
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
    case grpc::StatusCode::INTERNAL:
    case grpc::StatusCode::UNAVAILABLE:
    case grpc::StatusCode::UNKNOWN:
    case grpc::StatusCode::DATA_LOSS: level = spdlog::level::warn; break;
    default: break;
  }
  LogEvent(level, "request", RequestFields(record));
}

}  // namespace circumplex::server
